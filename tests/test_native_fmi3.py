"""The native FMI 3.0 co-simulation FMUs (``hookload build --native --fmi 3``): valid in fmpy's
validation, every FMI 3.0 function exported (and none of the FMI 2.0 layer's), traces and
bad-parameter messages equal to the FMI 2.0 builds', FMU state restored and deserialised, the
functions of the other interfaces answering fmi3Error with a log message, and the x86_64-windows
and aarch64-linux binaries run under Wine and qemu-user from the FMI 3.0 C host
(tests/c_host/hookload_host3.c) bit for bit as x86_64-linux's."""
from __future__ import annotations

import ctypes
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave, fmi3LogMessageCallback
from fmpy.validation import validate_fmu

from hookload import cli
from hookload.fmus import binary_formats
from hookload.fmus.native_build import NATIVE_FOLDERS, build_native_fmus, cosimulation_functions, fmu_platforms
from hookload.fmus.platforms import PLATFORMS, binary_problems
from test_native_fmus import freed_twice
from test_native_platforms import BUILDABLE, STEPS, STRINGS, build_hosts, needs, run_host, runner, trace

ROOT = Path(__file__).resolve().parents[1]
MODELS = ("HookLoad", "Pump", "BlockMotion")
ERROR = 3
# Each model's run: HookLoad in a deviated well with friction fluctuation (the survey, the
# random stream and the string's state all in play), BlockMotion replaying a table.
START_VALUES = {"HookLoad": {"block_velocity": 0.1, "survey": "0, 80; 3, 84, 5; 6, 88, 12",
                             "friction_noise_amplitude": 0.05},
                "Pump": {}, "BlockMotion": {"position_table": "0,0; 0.4,0.1; 1.25,0.3; 2,0.5"}}


@pytest.fixture(scope="module")
def fmi3_fmus(tmp_path_factory) -> dict[str, Path]:
    """The FMI 3.0 FMUs, built for every platform whose compiler is here."""
    folder = tmp_path_factory.mktemp("fmi3_build") / NATIVE_FOLDERS[3]
    names = tuple(name for name, reason in BUILDABLE.items() if reason is None)
    return {path.stem: path for path in build_native_fmus(folder, fmi_version=3, platform_names=names)}


@pytest.fixture(scope="module")
def fmi3_unzipped(fmi3_fmus, tmp_path_factory):
    root = tmp_path_factory.mktemp("fmi3_unzipped")
    folders = {name: (Path(extract(str(path), unzipdir=str(root / name))), read_model_description(str(path)))
               for name, path in fmi3_fmus.items()}
    yield folders
    shutil.rmtree(root, ignore_errors=True)


class Fmi3Instance:
    """One FMI 3.0 co-simulation instance through fmpy, its log messages in ``messages``."""

    def __init__(self, folder: Path, description, name: str):
        self.variables = {v.name: v for v in description.modelVariables}
        self.messages: list[tuple[int, str]] = []
        self.slave = FMU3Slave(guid=description.guid, unzipDirectory=str(folder),
                               modelIdentifier=description.coSimulation.modelIdentifier, instanceName=name)
        self.slave.instantiate(logMessage=self._log)

    def _log(self, environment, status, category, message):
        self.messages.append((status, message.decode()))

    def errors(self) -> str:
        return "\n".join(message for status, message in self.messages if status >= ERROR)

    def initialize(self, **parameters) -> None:
        self.slave.enterInitializationMode(startTime=0.0)
        for name, value in parameters.items():
            variable = self.variables[name]
            setter = {"Float64": self.slave.setFloat64, "Int32": self.slave.setInt32,
                      "Boolean": self.slave.setBoolean, "String": self.slave.setString}[variable.type]
            setter([variable.valueReference], [value])
        self.slave.exitInitializationMode()


@pytest.fixture
def instantiate3(fmi3_unzipped):
    instances = []

    def make(model: str, name: str) -> Fmi3Instance:
        instances.append(Fmi3Instance(*fmi3_unzipped[model], name))
        return instances[-1]

    yield make
    for instance in instances:
        instance.slave.freeInstance()


def test_fmi3_build_reads_a_start_value_file_from_its_resource_path(fmi3_unzipped, tmp_path):
    """FMI 3.0 gives the resources as a path (not a URI): read as it is, '%' and all."""
    folder, description = fmi3_unzipped["HookLoad"]
    copy = tmp_path / "a b%20c"
    shutil.copytree(folder, copy)
    (copy / "resources" / "start_values").mkdir(parents=True)
    (copy / "resources" / "start_values" / "restrictions.txt").write_text("0.2, 0.3, 20, 15, pipe")
    (copy / "resources" / "start_values" / "survey.txt").write_text("0, 0; x")
    instance = Fmi3Instance(copy, description, "files")
    try:
        (value,) = instance.slave.getString([instance.variables["restrictions"].valueReference])
        assert value == "0.2, 0.3, 20, 15, pipe"
        with pytest.raises(Exception, match="fmi3ExitInitializationMode"):
            instance.initialize()
        assert f"(the value of 'survey' is the start-value file {copy}/resources/start_values/survey.txt)" in \
            instance.errors()
    finally:
        instance.slave.freeInstance()


@pytest.mark.parametrize("model", MODELS)
def test_fmi3_fmu_validates_exports_every_fmi3_function_and_keeps_the_fmi2_variables(fmi3_fmus, native_fmus,
                                                                                     fmi3_unzipped, model):
    assert validate_fmu(str(fmi3_fmus[model])) == []
    functions = cosimulation_functions(3)
    assert len(functions) == 75 and "fmi3InstantiateModelExchange" in functions and "fmi3DoStep" in functions
    folder, description = fmi3_unzipped[model]
    (library,) = binary_formats.read_libraries(folder / "binaries" / "x86_64-linux" / f"{model}.so")
    assert set(functions) <= library.exports
    assert not [name for name in library.exports if name.startswith("fmi2")]
    fmi2 = read_model_description(str(native_fmus[model]))
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
    assert [(v.name, v.valueReference, types[v.type], v.causality, v.start, v.unit)
            for v in fmi2.modelVariables] == [(v.name, v.valueReference, v.type, v.causality, v.start, v.unit)
                                              for v in description.modelVariables if v.name != "time"]
    assert description.fmiVersion == "3.0" and description.coSimulation.canGetAndSetFMUstate
    with zipfile.ZipFile(fmi3_fmus[model]) as archive:
        assert b"<SourceFile name=\"cosimulation3.c\"" in archive.read("sources/buildDescription.xml")


@pytest.mark.parametrize("model", MODELS)
def test_fmi3_trace_equals_the_fmi2_build_s(fmi3_fmus, native_fmus, model):
    settings = dict(stop_time=2.0, step_size=0.001, output_interval=0.001, start_values=START_VALUES[model])
    fmi3, fmi2 = simulate_fmu(str(fmi3_fmus[model]), **settings), simulate_fmu(str(native_fmus[model]), **settings)
    assert fmi3.dtype.names == fmi2.dtype.names and len(fmi3) == 2001
    for name in fmi2.dtype.names:
        assert np.array_equal(fmi3[name], fmi2[name]), name
    assert np.ptp(fmi2[fmi2.dtype.names[1]]) > 0.0


@pytest.mark.parametrize("model, parameters", [
    ("BlockMotion", {"position_table": "0,0;%s%n"}), ("BlockMotion", {"pull_distance": 0.0}),
    ("HookLoad", {"survey": "0, 80; 0, 81"}), ("HookLoad", {"element_count": 5001}),
    ("HookLoad", {"bha_element_count": 10}), ("Pump", {"ramp_time": -1.0}),
])
def test_bad_parameter_gives_the_fmi2_build_s_message(instantiate3, instantiate_native, model, parameters):
    fmi2 = instantiate_native(model, "the instance")
    with pytest.raises(FMICallException):
        fmi2.initialize(**parameters)
    fmi3 = instantiate3(model, "the instance")
    with pytest.raises(FMICallException) as failure:
        fmi3.initialize(**parameters)
    assert failure.value.status == ERROR
    assert fmi3.errors() == fmi2.errors()
    assert f"'{next(iter(parameters))}'" in fmi3.errors()


def _steps(instance: Fmi3Instance, first: int, count: int) -> list[tuple[float, ...]]:
    outputs = [v.valueReference for v in instance.variables.values() if v.causality == "output" and v.type == "Float64"]
    rows = []
    for k in range(first, first + count):
        instance.slave.setFloat64([instance.variables["block_velocity"].valueReference], [0.1])
        instance.slave.doStep(k * 0.001, 0.001)
        rows.append(tuple(instance.slave.getFloat64(outputs)))
    return rows


def test_fmi3_state_restored_and_deserialised_repeats_the_steps_bit_identically(instantiate3):
    hook = instantiate3("HookLoad", "the hook")
    hook.initialize(**START_VALUES["HookLoad"])
    _steps(hook, 0, 800)
    state = hook.slave.getFMUState()
    serialised = hook.slave.serializeFMUState(state)
    first = _steps(hook, 800, 700)
    hook.slave.setFMUState(state)
    again = _steps(hook, 800, 700)
    hook.slave.freeFMUState(state)
    other = instantiate3("HookLoad", "another hook")
    other.initialize(**START_VALUES["HookLoad"])
    restored = other.slave.deserializeFMUState(serialised)
    other.slave.setFMUState(restored)
    other.slave.freeFMUState(restored)
    assert again == first and _steps(other, 800, 700) == first
    assert len(set(row[0] for row in first)) > 100


def test_functions_of_the_other_interfaces_answer_error_with_a_log_message(instantiate3, fmi3_unzipped):
    hook = instantiate3("HookLoad", "the hook")
    dll = hook.slave.dll
    assert dll.fmi3EnterEventMode(hook.slave.component) == ERROR
    assert dll.fmi3SetTime(hook.slave.component, ctypes.c_double(1.0)) == ERROR
    assert hook.messages[-2:] == [(ERROR, "fmi3EnterEventMode: HookLoad 'the hook' has no event mode"),
                                  (ERROR, "fmi3SetTime: HookLoad 'the hook' is a co-simulation FMU only")]
    messages = []
    logger = fmi3LogMessageCallback(lambda environment, status, category, message:
                                    messages.append((status, message.decode())))
    dll.fmi3InstantiateModelExchange.restype = ctypes.c_void_p
    folder, description = fmi3_unzipped["HookLoad"]
    assert dll.fmi3InstantiateModelExchange(b"exchange", description.guid.encode(), str(folder).encode(), 0, 0,
                                            None, logger) is None
    assert messages == [(ERROR, "HookLoad 'exchange': fmi3InstantiateModelExchange refused: HookLoad is a "
                                "co-simulation FMU only")]
    hook.initialize()
    assert hook.slave.doStep(0.0, 0.001) == (False, False, False, 0.001)


@pytest.mark.parametrize("model", MODELS)
def test_time_is_read_through_fmi3_get_float64_as_fmusim_and_omsimulator_read_it(instantiate3, model):
    """The independent variable: the experiment's start in and after initialisation, then the end
    of each step on the 1 ns grid (a step below it, such as OMSimulator's last, leaves it), read
    alone or with outputs; setting it is refused with a message."""
    instance = instantiate3(model, "the instance")
    time = instance.variables["time"].valueReference
    output = next(v.valueReference for v in instance.variables.values()
                  if v.causality == "output" and v.type == "Float64")
    instance.slave.enterInitializationMode(startTime=0.25)
    assert instance.slave.getFloat64([time]) == [0.25]
    instance.slave.exitInitializationMode()
    assert instance.slave.getFloat64([time]) == [0.25]
    point = 0.25
    for step in (0.001, 0.001, 0.01, 1.4e-11, 0.0, 0.0015):
        instance.slave.doStep(point, step)
        point += step
        ends = round(point / 1e-9) * 1e-9
        assert instance.slave.getFloat64([time]) == [ends]
        assert instance.slave.getFloat64([output, time, output]) == [instance.slave.getFloat64([output])[0], ends,
                                                                     instance.slave.getFloat64([output])[0]]
    assert instance.errors() == ""
    with pytest.raises(FMICallException) as refused:
        instance.slave.setFloat64([time], [1.0])
    assert refused.value.status == ERROR
    assert instance.errors() == f"fmi3SetFloat64: 'time' is the independent variable of {model} and cannot be set"
    assert instance.slave.getFloat64([time]) == [ends]


def test_messages_of_the_fmi3_build_name_fmi3_functions_and_types(instantiate3):
    hook = instantiate3("HookLoad", "the hook")
    survey = hook.variables["survey"].valueReference
    for call in (lambda: hook.slave.doStep(0.0, 0.001), lambda: hook.slave.getFloat64([survey]),
                 lambda: hook.slave.setFloat64([hook.variables["hook_load"].valueReference], [1.0])):
        with pytest.raises(FMICallException):
            call()
    hook.initialize()
    hook.slave.terminate()
    with pytest.raises(FMICallException):
        hook.slave.doStep(0.0, 0.001)
    assert hook.errors().splitlines() == [
        "fmi3DoStep: HookLoad 'the hook' is not initialised (call fmi3ExitInitializationMode first)",
        f"fmi3GetFloat64: value reference {survey} is not a Float64 variable of HookLoad",
        "fmi3SetFloat64: 'hook_load' is an output of HookLoad and cannot be set",
        "fmi3DoStep: HookLoad 'the hook' is terminated (fmi3Terminate was called)"]


@pytest.mark.parametrize("platform", list(PLATFORMS))
def test_each_platform_s_fmi3_binaries_are_in_their_platform_tuple_folders(fmi3_fmus, fmi3_unzipped, platform):
    """One binary per architecture (FMI 3.0 has no universal dylib: darwin64 is x86_64-darwin and
    aarch64-darwin), each of its format and exporting the FMI 3.0 functions."""
    needs(platform)
    expected = PLATFORMS[platform]
    for model, (folder, _) in fmi3_unzipped.items():
        assert platform in fmu_platforms(fmi3_fmus[model])
        for tuple_folder, architecture in zip(expected.fmi3_folders, expected.architectures):
            binary = folder / "binaries" / tuple_folder / f"{model}{expected.suffix}"
            assert binary_problems(expected, binary, cosimulation_functions(3), (architecture,)) == []
            assert binary_problems(expected, binary, cosimulation_functions(2), (architecture,)) == [
                f"{architecture}: does not export {', '.join(cosimulation_functions(2))}"]


@pytest.mark.parametrize("options", [["--fmi", "3"], ["--platforms", "win64"]])
def test_cli_fmi3_and_platforms_are_for_the_native_fmus(tmp_path, capsys, options):
    assert cli.main(["build", *options, "--out", str(tmp_path)]) == 2
    assert "--platforms and --fmi are for the native FMUs: add --native" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_run_and_batch_with_fmi3_trace_as_with_the_fmi2_native_fmus(fmi3_fmus, native_fmu_dir, tmp_path, capsys):
    scenario = str(ROOT / "scenarios" / "test04_20Hz_circ.toml")
    fmi3_dir = next(iter(fmi3_fmus.values())).parent.parent
    for fmi, folder in ((2, native_fmu_dir), (3, fmi3_dir)):
        out = tmp_path / f"fmi{fmi}"
        common = ["--stop-time", "2", "--fmu-dir", str(folder), "--native", "--fmi", str(fmi), "--no-progress"]
        cli.main(["run", scenario, *common, "--out", str(out)])
        cli.main(["batch", scenario, *common, "--out", str(out / "batch"), "--jobs", "1"])
    capsys.readouterr()
    assert f"{NATIVE_FOLDERS[3]}/HookLoad.fmu" in (tmp_path / "fmi3" / "test04_20Hz_circ" / "summary.json").read_text()
    for trace in ("test04_20Hz_circ/trace.csv", "batch/test04_20Hz_circ/trace.csv"):
        fmi3 = (tmp_path / "fmi3" / trace).read_text()
        assert fmi3 == (tmp_path / "fmi2" / trace).read_text()
        assert len(fmi3.splitlines()) > 50


def test_run_with_fmi3_fmus_not_built_says_how_to_build_them(tmp_path, capsys):
    scenario = str(ROOT / "scenarios" / "test01_20Hz.toml")
    assert cli.main(["run", scenario, "--fmi", "3", "--fmu-dir", str(tmp_path), "--out", str(tmp_path / "out")]) == 1
    assert f"run `hookload build --native --fmi 3 --out {tmp_path}` first" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def hosts3(tmp_path_factory) -> dict[str, str]:
    return build_hosts(Path(__file__).resolve().parent / "c_host" / "hookload_host3.c",
                       tmp_path_factory.mktemp("hosts3"))


@pytest.mark.parametrize("platform", ["win64", "aarch64-linux"])
def test_fmi3_binary_runs_under_emulation_bit_for_bit_as_x86_64_linux(fmi3_unzipped, hosts3, request, platform):
    """HookLoad in its straight well (see test_native_platforms): each platform's FMI 3.0 binary
    in the FMI 3.0 host built for it steps as the x86_64-linux binary in the x86_64-linux host."""
    command, environment = runner(platform, hosts3, request)
    expected = trace(run_host([hosts3["linux64"]], {"PATH": "/usr/bin:/bin"}, fmi3_unzipped, "HookLoad",
                              STRINGS["HookLoad"]))
    got = trace(run_host(command, environment, fmi3_unzipped, "HookLoad", STRINGS["HookLoad"]))
    assert got.shape == expected.shape == (STEPS, 15)
    assert np.array_equal(got, expected)
    assert np.ptp(expected[:, 1]) > 1.0


@pytest.mark.parametrize("model", MODELS)
def test_an_instance_freed_twice_leaves_its_host_running(fmi3_unzipped, model):
    done = freed_twice(fmi3_unzipped[model][0], 3)
    assert done.returncode == 0 and done.stdout == "freed twice\n", (done.returncode, done.stderr[-2000:])
