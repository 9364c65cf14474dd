"""The native HookLoad.fmu, Pump.fmu and BlockMotion.fmu (``hookload build --native``): valid,
with the pythonfmu build's model description, bit-identical outputs and messages, FMU state and
serialisation, independent instances."""
from __future__ import annotations

import copy
import ctypes
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.build import build_platform_binary
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from conftest import FmuInstance

from hookload import cli
from hookload.fmus.build import FMU_SOURCES, slave_class
from hookload.scenarios.loading import parse
from hookload_physics.drive import cruise_velocity, pull_kinematics, pull_profile, pump_flow_rate

ROOT = Path(__file__).resolve().parents[1]
ERROR = 3
MODELS = ("HookLoad", "Pump", "BlockMotion")
SOURCE_FILES = {"HookLoad": {"cosimulation.c", "start_values.c", "hook_load.c", "kernel.c", "model.c", "well.c",
                             "random_stream.c", "parameter_check.c", "text.c"},
                "Pump": {"cosimulation.c", "start_values.c", "closed_form.c", "drive.c", "parameter_check.c", "text.c",
                         "pump.c"},
                "BlockMotion": {"cosimulation.c", "start_values.c", "closed_form.c", "drive.c", "parameter_check.c",
                                "text.c", "block_motion.c"}}
OUTPUTS = {"Pump": ("pump_flow_rate",), "BlockMotion": ("block_position", "block_velocity", "block_acceleration")}
HOOK_INPUTS = ("block_velocity", "block_position", "block_acceleration", "pump_flow_rate")
HOOK_REALS = ("hook_load", "deadline_tension", "string_top_force", "hook_position", "string_travel",
              "string_top_velocity", "bit_depth", "bit_velocity", "top_spring_stretch", "top_spring_length",
              "friction_force", "fluid_drag_force", "flow_pressure_force", "weight_component")
TRACE_SECONDS = 4.0      # of each shipped scenario, from its start: rest, break-away and the pull's start
COMPONENTS = {"pump": "Pump", "block": "BlockMotion"}
TABLE = "0,0; 1,0.5; 2.5,2.0; 4,2.0;"


def scenario_drives() -> dict[tuple, tuple[str, float, float]]:
    """Every distinct (model, parameters) of the shipped scenarios' pump and block, with the
    scenario of the finest step that uses it: (scenario, step s, stop time s)."""
    drives = {}
    for path in sorted(ROOT.glob("scenarios/*.toml")):
        data = parse(path).document.data
        for component, model in COMPONENTS.items():
            if component in data["components"]:
                key = (model, tuple(sorted(data["components"][component].get("parameters", {}).items())))
                run = (path.name, data["simulation"]["step_s"], data["simulation"]["stop_time_s"])
                if key not in drives or run[1] < drives[key][1]:
                    drives[key] = run
    return drives


DRIVES = scenario_drives()


def fast_trace(instance, names: tuple[str, ...], step: float, steps: int) -> list[tuple[float, ...]]:
    """(outputs...) after each step, calling the FMU's binary directly (k * h as the time, as our
    master does): fmpy's wrappers would cost most of the time here."""
    slave = instance.slave
    references = (ctypes.c_uint * len(names))(*(instance.variables[name].valueReference for name in names))
    values = (ctypes.c_double * len(names))()
    do_step, get_real = slave.dll.fmi2DoStep, slave.dll.fmi2GetReal
    rows = []
    for k in range(steps):
        assert do_step(slave.component, k * step, step, 1) == 0
        assert get_real(slave.component, references, len(names), values) == 0
        rows.append(tuple(values))
    return rows


@pytest.mark.parametrize("model", MODELS)
def test_native_fmu_validates_and_declares_what_it_does(native_fmus, model):
    assert validate_fmu(str(native_fmus[model])) == []
    description = read_model_description(str(native_fmus[model]))
    co_simulation = description.coSimulation
    assert not co_simulation.needsExecutionTool
    assert co_simulation.canGetAndSetFMUstate and co_simulation.canSerializeFMUstate
    assert set(description.buildConfigurations[0].sourceFileSets[0].sourceFiles) == SOURCE_FILES[model]


@pytest.mark.parametrize("model", MODELS)
def test_native_model_description_is_the_pythonfmu_one(native_fmus, built_fmus, model):
    def interface(path):
        with zipfile.ZipFile(path) as fmu:
            root = ET.fromstring(fmu.read("modelDescription.xml"))
        parts = [ET.tostring(root.find(tag)) for tag in
                 ("UnitDefinitions", "LogCategories", "DefaultExperiment", "ModelVariables", "ModelStructure")]
        return root.get("modelName"), root.get("description"), parts

    assert interface(native_fmus[model]) == interface(built_fmus[model])


@pytest.mark.parametrize("key", list(DRIVES), ids=[f"{model}-{run[0]}" for (model, _), run in DRIVES.items()])
def test_shipped_scenario_drives_are_bit_identical_to_the_pythonfmu_build(instantiate, instantiate_native, key):
    model, parameters = key
    _, step, stop_time = DRIVES[key]
    steps = round(stop_time / step)
    traces = []
    for make in (instantiate, instantiate_native):
        instance = make(model)
        instance.initialize(**dict(parameters))
        traces.append(fast_trace(instance, OUTPUTS[model], step, steps))
    assert traces[0] == traces[1]
    values = dict(parameters)
    at_rest = (values["flow_rate_setpoint"],) if model == "Pump" else (values["pull_distance"], 0.0, 0.0)
    assert traces[1][-1] == at_rest


def drive_defaults(model: str) -> dict[str, float]:
    """The parameters' start values of a drive FMU, from its slave's own variable table."""
    source = next(s for s in FMU_SOURCES if s.model_name == model)
    return {v.name: v.start for v in slave_class(source).VARIABLES if v.causality == "parameter"}


def scenario_hook_loads() -> dict[str, tuple[dict, float, list[tuple[float, ...]]]]:
    """Every distinct HookLoad parameter set of the shipped scenarios, by the first scenario
    that uses it: (parameters, step s, the inputs of each step: block velocity, position,
    acceleration and pump flow rate at the step's start, from the scenario's block and pump)."""
    found, seen = {}, set()
    for path in sorted(ROOT.glob("scenarios/*.toml")):
        data = parse(path).document.data
        components = data["components"]
        parameters = dict(components["hookload"].get("parameters", {}))
        key = tuple(sorted(parameters.items()))
        if key in seen:
            continue
        seen.add(key)
        block = {**drive_defaults("BlockMotion"), **components["block"].get("parameters", {})}
        profile = pull_profile(block["start_time"], cruise_velocity(block["motor_frequency"], block["velocity_per_hz"]),
                               block["acceleration"], block["pull_distance"])
        pump = components.get("pump", {}).get("parameters")
        pump = None if pump is None else {**drive_defaults("Pump"), **pump}
        step = data["simulation"]["step_s"]
        inputs = []
        for k in range(round(TRACE_SECONDS / step)):
            motion = pull_kinematics(profile, k * step)
            flow = pump_flow_rate(pump["flow_rate_setpoint"], pump["start_time"], pump["ramp_time"],
                                  k * step) if pump is not None else 0.0
            inputs.append((motion.velocity, motion.position, motion.acceleration, flow))
        found[path.name] = (parameters, step, inputs)
    return found


HOOK_LOADS = scenario_hook_loads()


def hook_trace(instance, step: float, inputs, first: int = 0) -> list[tuple]:
    """Every output after each step, the inputs set before it, through the FMU's binary directly;
    the steps numbered from ``first`` on (step k starts at k * step)."""
    slave = instance.slave
    references = {kind: [instance.variables[name].valueReference for name in names] for kind, names in
                  (("in", HOOK_INPUTS), ("real", HOOK_REALS), ("integer", ("stuck_element_count",)),
                   ("boolean", ("string_stuck",)))}
    arrays = {kind: (ctypes.c_uint * len(refs))(*refs) for kind, refs in references.items()}
    values_in, reals = (ctypes.c_double * 4)(), (ctypes.c_double * len(HOOK_REALS))()
    integer, boolean = ctypes.c_int(), ctypes.c_int()
    dll, component = slave.dll, slave.component
    rows = []
    for k, row in enumerate(inputs, start=first):
        values_in[:] = row
        assert dll.fmi2SetReal(component, arrays["in"], 4, values_in) == 0
        assert dll.fmi2DoStep(component, k * step, step, 1) == 0
        assert dll.fmi2GetReal(component, arrays["real"], len(HOOK_REALS), reals) == 0
        assert dll.fmi2GetInteger(component, arrays["integer"], 1, ctypes.byref(integer)) == 0
        assert dll.fmi2GetBoolean(component, arrays["boolean"], 1, ctypes.byref(boolean)) == 0
        rows.append((*reals, integer.value, boolean.value))
    return rows


@pytest.mark.parametrize("scenario", list(HOOK_LOADS))
def test_shipped_scenario_hook_loads_are_bit_identical_to_the_pythonfmu_build(instantiate, instantiate_native,
                                                                               scenario):
    parameters, step, inputs = HOOK_LOADS[scenario]
    traces = []
    for make in (instantiate, instantiate_native):
        instance = make("HookLoad")
        instance.initialize(**parameters)
        traces.append(hook_trace(instance, step, inputs))
    assert traces[0] == traces[1]
    hook_loads = [row[0] for row in traces[1]]
    assert len(set(hook_loads)) > 100 and max(hook_loads) > 0.0      # the string is loaded and moves


NOISY = {"friction_noise_amplitude": 0.05, "friction_noise_interval": 0.01, "seed": 31,
         "restrictions": "3.3, 0.05, 1.5, 1.0, shoulder", "block_drive": 2}


@pytest.mark.parametrize("parameters, parameter", [
    ({"mu_static_pipe": 0.1}, "mu_static_pipe"), ({"mu_kinetic_outside": 0.5}, "mu_static_outside"),
    ({"friction_noise_amplitude": 0.1, "friction_noise_interval": 1e-4}, "friction_noise_interval"),
    ({"bha_element_count": 10}, "bha_element_count"), ({"pipe_id": 0.01}, "pipe_id"),
    ({"element_count": 5001}, "element_count"), ({"theta": 0.4}, "theta"),
    ({"hole_length": 5.0, "annulus_sections": ""}, "hole_length"), ({"hole_diameter": 0.04}, "hole_diameter"),
    ({"survey": "0, 80; 0, 81"}, "survey"), ({"survey": "1, 2, 3, 4"}, "survey"), ({"survey": "0, 1e400"}, "survey"),
    ({"annulus_sections": "1, 2, 0.06; 1.5, 3, 0.06"}, "annulus_sections"),
    ({"annulus_sections": "3.21, 4.12, 0.052, -1"}, "annulus_sections"),
    ({"restrictions": "1, 1, 1, 1, top"}, "restrictions"), ({"restrictions": "1, 1, 1, 2"}, "restrictions"),
    ({"restrictions": "100%s, %n"}, "restrictions"), ({"number_of_lines": 0}, "number_of_lines"),
])
def test_bad_hook_load_parameter_gives_the_pythonfmu_build_s_error(instantiate, instantiate_native, parameters,
                                                                   parameter):
    messages = []
    for make in (instantiate, instantiate_native):
        instance = make("HookLoad", "the hook")
        with pytest.raises(FMICallException) as failure:
            instance.initialize(**parameters)
        assert failure.value.status == ERROR
        with pytest.raises(FMICallException):
            instance.get("hook_load")
        messages.append(instance.errors())
    assert f"'{parameter}'" in messages[1]
    assert messages[0] == messages[1]


def test_hook_load_state_restored_and_deserialised_repeats_the_steps_bit_identically(instantiate_native):
    inputs = [(0.1, 0.1 * k * 0.001, 0.0, 0.0) for k in range(3000)]
    hook = instantiate_native("HookLoad")
    hook.initialize(**NOISY)
    hook_trace(hook, 0.001, inputs[:1500])
    state = hook.slave.getFMUstate()
    serialised = hook.slave.serializeFMUstate(state)

    def continuation(instance):
        return hook_trace(instance, 0.001, inputs[1500:], first=1500)

    first = continuation(hook)
    hook.slave.setFMUstate(state)
    again = continuation(hook)
    hook.slave.freeFMUstate(state)
    other = instantiate_native("HookLoad")
    other.initialize(**NOISY)
    hook_trace(other, 0.001, inputs[:7])
    restored = other.slave.deSerializeFMUstate(serialised)
    other.slave.setFMUstate(restored)
    other.slave.freeFMUstate(restored)
    assert first == again == continuation(other)
    assert len({row[0] for row in first}) > 100


def test_hook_load_instances_are_independent(instantiate_native):
    inputs = [(0.1, 0.1 * k * 0.001, 0.0, 0.0) for k in range(1500)]
    seeds = (1, 2, 3)
    alone = []
    for seed in seeds:
        hook = instantiate_native("HookLoad")
        hook.initialize(**{**NOISY, "seed": seed})
        alone.append(hook_trace(hook, 0.001, inputs))
    together = []
    for seed in seeds:
        hook = instantiate_native("HookLoad")
        hook.initialize(**{**NOISY, "seed": seed})
        together.append(hook)
    interleaved = [[] for _ in seeds]
    for k, row in enumerate(inputs):
        for rows, hook in zip(interleaved, together):
            rows.extend(hook_trace(hook, 0.001, [row], first=k))
    assert interleaved == alone
    assert alone[0] != alone[1]


@pytest.mark.parametrize("table, step", [(TABLE, 0.25), (TABLE, 0.001), ("0,1;0.3,1.5;0.7,-2;1e1,3.25", 0.0137)])
def test_position_table_replay_is_bit_identical_to_the_pythonfmu_build(instantiate, instantiate_native, table, step):
    traces = []
    for make in (instantiate, instantiate_native):
        block = make("BlockMotion")
        block.initialize(position_table=table)
        traces.append(block.trace(OUTPUTS["BlockMotion"], step, round(12.0 / step)))
    assert traces[0] == traces[1]


@pytest.mark.parametrize("model, parameter, value", [
    ("Pump", "flow_rate_setpoint", -0.001),
    ("Pump", "ramp_time", -1e-300), ("Pump", "flow_rate_setpoint", 0.125),
    ("BlockMotion", "acceleration", -1.0),
    ("BlockMotion", "pull_distance", 0.0), ("BlockMotion", "motor_frequency", 1e300),
    ("BlockMotion", "velocity_per_hz", 1.0000000000000002),
    ("BlockMotion", "position_table", "0,0"), ("BlockMotion", "position_table", "0,0;0,1"),
    ("BlockMotion", "position_table", "0,0;1,abc"), ("BlockMotion", "position_table", "0,0;1,nan"),
    ("BlockMotion", "position_table", "0,0;1"), ("BlockMotion", "position_table", "0, 0; 2.5,1; 2.25, 3"),
    ("BlockMotion", "position_table", "100%s,%n"),
])
def test_bad_parameter_gives_the_pythonfmu_build_s_error(instantiate, instantiate_native, model, parameter, value):
    messages = []
    for make in (instantiate, instantiate_native):
        instance = make(model, "the instance")
        with pytest.raises(FMICallException) as failure:
            instance.initialize(**{parameter: value})
        assert failure.value.status == ERROR
        with pytest.raises(FMICallException):
            instance.get(OUTPUTS[model][0])
        messages.append(instance.errors())
    print(messages[1])
    assert f"'{parameter}'" in messages[1] and "accepted" in messages[1]
    assert messages[0] == messages[1]


@pytest.mark.parametrize("step", [-0.01, -1e-12, float("nan")])
def test_bad_step_gives_the_pythonfmu_build_s_error(instantiate, instantiate_native, step):
    messages = []
    for make in (instantiate, instantiate_native):
        pump = make("Pump", "pump")
        pump.initialize()
        with pytest.raises(FMICallException) as failure:
            pump.step(step)
        assert failure.value.status == ERROR
        messages.append(pump.errors())
    assert "step at t = 0 s failed" in messages[1]
    assert messages[0] == messages[1]


@pytest.mark.parametrize("model", MODELS)
def test_a_step_below_the_time_resolution_is_taken_alike_in_both_builds_as_no_step(instantiate, instantiate_native,
                                                                                  model):
    """A step of 0 s or below 1 ns (the remainder an importer that sums its steps takes last, as
    OMSimulator does: 1e-13 to 1.4e-11 s) is accepted without a message and leaves the outputs as
    they were; the steps after it are those of an instance that never took it."""
    moving = {"HookLoad": {"block_velocity": 0.1}, "Pump": {"start_time": 0.0}, "BlockMotion": {"start_time": 0.0}}
    traces = []
    for make in (instantiate, instantiate_native):
        instance = make(model, "the instance")
        instance.initialize(**moving[model])
        rows = instance.trace((AN_OUTPUT[model],), 0.01, 30)
        for tiny in (1.4175327578413999e-11, 0.0, 1e-10, 2e-10):   # 0.314 ns in all: no grid point passed
            instance.slave.doStep(instance.time, tiny)
            instance.time += tiny
            assert instance.get(AN_OUTPUT[model]) == rows[-1][1:]
        assert instance.errors() == ""
        traces.append(instance.trace((AN_OUTPUT[model],), 0.01, 30))
    reference = instantiate_native(model, "untouched")
    reference.initialize(**moving[model])
    reference.trace((AN_OUTPUT[model],), 0.01, 30)
    expected = [row[1:] for row in reference.trace((AN_OUTPUT[model],), 0.01, 30)]
    assert [row[1:] for row in traces[0]] == [row[1:] for row in traces[1]] == expected
    assert len(set(expected)) > 1


def test_time_counted_by_adding_steps_or_multiplying_them_gives_identical_outputs(instantiate_native):
    added = instantiate_native("BlockMotion")
    added.initialize()
    rows = [row[1:] for row in added.trace(OUTPUTS["BlockMotion"], 0.001, 3000)]
    multiplied = instantiate_native("BlockMotion")
    multiplied.initialize()
    assert fast_trace(multiplied, OUTPUTS["BlockMotion"], 0.001, 3000) == rows
    added_times = np.cumsum(np.full(3000, 0.001))
    assert np.any(added_times != 0.001 * np.arange(1, 3001))      # the two clocks do differ


@pytest.mark.parametrize("model, parameters", [("BlockMotion", {"position_table": TABLE}),
                                               ("BlockMotion", {"motor_frequency": 35.0}),
                                               ("Pump", {"start_time": 0.5, "ramp_time": 3.0})])
def test_state_restored_and_deserialised_repeats_the_steps_bit_identically(instantiate_native, model, parameters):
    names = OUTPUTS[model]
    instance = instantiate_native(model)
    instance.initialize(**parameters)
    instance.trace(names, 0.01, 150)
    state, time = instance.slave.getFMUstate(), instance.time
    serialised = instance.slave.serializeFMUstate(state)
    first = instance.trace(names, 0.01, 400)
    instance.slave.setFMUstate(state)
    instance.time = time
    again = instance.trace(names, 0.01, 400)
    instance.slave.freeFMUstate(state)

    other = instantiate_native(model)
    other.initialize()
    other.trace(names, 0.01, 7)
    restored = other.slave.deSerializeFMUstate(serialised)
    other.slave.setFMUstate(restored)
    other.slave.freeFMUstate(restored)
    other.time = time
    assert first == again == other.trace(names, 0.01, 400)


def test_a_foreign_serialised_state_is_refused_and_the_instance_stays_usable(instantiate_native):
    block = instantiate_native("BlockMotion")
    block.initialize()
    state = block.slave.getFMUstate()
    serialised = block.slave.serializeFMUstate(state)
    block.slave.freeFMUstate(state)
    pump = instantiate_native("Pump")       # the last instance made receives the log (fmpy's logger proxy)
    pump.initialize()
    with pytest.raises(FMICallException) as failure:
        pump.slave.deSerializeFMUstate(serialised)
    assert failure.value.status == ERROR
    assert "not a serialised state of this Pump FMU" in pump.errors()
    assert pump.trace(OUTPUTS["Pump"], 1.0, 6)[-1][1] == 0.000617


def test_instances_are_independent(instantiate_native):
    frequencies = (10.0, 20.0, 40.0)
    alone = []
    for frequency in frequencies:
        block = instantiate_native("BlockMotion")
        block.initialize(motor_frequency=frequency)
        alone.append(block.trace(OUTPUTS["BlockMotion"], 0.05, 400))
    together = []
    for frequency in frequencies:
        block = instantiate_native("BlockMotion")
        block.initialize(motor_frequency=frequency)
        together.append(block)
    interleaved = [[] for _ in frequencies]
    for _ in range(400):
        for rows, block in zip(interleaved, together):
            rows.extend(block.trace(OUTPUTS["BlockMotion"], 0.05, 1))
    assert interleaved == alone
    assert alone[0] != alone[1]


def test_cli_builds_the_native_fmus_into_the_native_folder_and_keeps_current_ones(tmp_path, capsys):
    assert cli.main(["build", "--native", "--out", str(tmp_path)]) == 0
    paths = capsys.readouterr().out.split()
    assert paths == [str(tmp_path / "native" / f"{model}.fmu") for model in MODELS]
    built = [Path(path).stat().st_mtime_ns for path in paths]
    assert cli.main(["build", "--native", "--out", str(tmp_path)]) == 0
    assert "up to date" in capsys.readouterr().err
    assert [Path(path).stat().st_mtime_ns for path in paths] == built


def test_run_and_batch_with_native_use_the_native_fmus_and_trace_bit_identically(tmp_path, fmu_dir, built_fmus,
                                                                                 capsys):
    scenario = str(ROOT / "scenarios" / "test04_20Hz_circ.toml")
    assert cli.main(["build", "--native", "--out", str(tmp_path)]) == 0
    for native in (False, True):
        out = tmp_path / ("native_results" if native else "results")
        folder = str(tmp_path if native else fmu_dir)
        cli.main(["run", scenario, "--stop-time", "2", "--fmu-dir", folder, "--out", str(out), "--no-progress",
                  *(["--native"] if native else [])])
        cli.main(["batch", scenario, "--stop-time", "2", "--fmu-dir", folder, "--out", str(out / "batch"),
                  "--no-progress", "--jobs", "1", *(["--native"] if native else [])])
    capsys.readouterr()
    for trace in ("test04_20Hz_circ/trace.csv", "batch/test04_20Hz_circ/trace.csv"):
        native = (tmp_path / "native_results" / trace).read_text()
        assert native == (tmp_path / "results" / trace).read_text()
        assert len(native.splitlines()) > 50


@pytest.mark.parametrize("command", [["run"], ["batch"], ["sweep", "--grid", "mu_kinetic_bha=0.6,0.8"]])
def test_commands_with_native_fmus_not_built_say_how_to_build_them(tmp_path, capsys, command):
    scenario = str(ROOT / "scenarios" / "test01_20Hz.toml")
    assert cli.main([command[0], scenario, *command[1:], "--native", "--fmu-dir", str(tmp_path),
                     "--out", str(tmp_path / "out")]) == 1
    assert f"run `hookload build --native --out {tmp_path}` first" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_hook_load_sources_build_with_fmpy_and_trace_like_the_shipped_binary(native_unzipped, tmp_path):
    """The sources/ of the native HookLoad.fmu compiled by fmpy's CMake project (as on another
    platform) step exactly as the shipped linux64 binary (in this Python host, which holds libm)."""
    if shutil.which("cmake") is None:
        pytest.skip("needs cmake for fmpy.build.build_platform_binary")
    folder, _ = native_unzipped["HookLoad"]
    copy = tmp_path / "HookLoad"
    shutil.copytree(folder, copy, ignore=shutil.ignore_patterns("binaries"))
    build_platform_binary(str(copy.resolve()))
    settings = dict(stop_time=2.0, step_size=0.001, output_interval=0.001, output=["hook_load"],
                    start_values={"block_velocity": 0.1, "friction_noise_amplitude": 0.05})
    rebuilt, shipped = simulate_fmu(str(copy), **settings), simulate_fmu(str(folder), **settings)
    assert np.array_equal(rebuilt["hook_load"], shipped["hook_load"])
    assert len(set(shipped["hook_load"])) > 100


# -- the FMI call order, the same in both builds ---------------------------------------------------

SET_AFTER_INITIALISATION = {"Pump": ("flow_rate_setpoint", 0.001), "BlockMotion": ("motor_frequency", 35.0),
                            "HookLoad": ("mu_kinetic_bha", 0.5)}
AN_OUTPUT = {"Pump": "pump_flow_rate", "BlockMotion": "block_velocity", "HookLoad": "hook_load"}


def a_parameter_after_initialisation(instance, model):
    instance.initialize()
    name, value = SET_AFTER_INITIALISATION[model]
    before = instance.get(name)
    yield lambda: instance.set(**{name: value})
    assert instance.get(name) == before       # refused, not taken and reported


def an_output(instance, model):
    instance.initialize()
    yield lambda: instance.set(**{AN_OUTPUT[model]: 1.0})


def an_output_before_initialisation(instance, model):
    yield lambda: instance.set(**{AN_OUTPUT[model]: 1.0})
    instance.initialize()


def a_step_before_initialisation(instance, model):
    yield lambda: instance.slave.doStep(0.0, 0.01)
    instance.initialize()


def a_step_after_terminate(instance, model):
    instance.initialize()
    instance.step(0.01)
    instance.slave.terminate()
    yield lambda: instance.slave.doStep(0.01, 0.01)


def a_communication_point_going_back(instance, model):
    instance.initialize()
    instance.step(0.01)
    instance.step(0.01)
    yield lambda: instance.slave.doStep(0.015, 0.01)
    yield lambda: instance.slave.doStep(0.0, 0.01)


CALL_ORDER = (a_parameter_after_initialisation, an_output, an_output_before_initialisation,
              a_step_before_initialisation, a_step_after_terminate, a_communication_point_going_back)


@pytest.mark.parametrize("logging", [True, False], ids=["logging on", "logging off"])
@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("calls", CALL_ORDER, ids=[calls.__name__ for calls in CALL_ORDER])
def test_a_call_out_of_order_is_refused_alike_in_both_builds_and_the_instance_goes_on(instantiate,
                                                                                      instantiate_native, model,
                                                                                      calls, logging):
    """fmi2Error with one message, the same in both builds, whether the host turned logging on
    or not (fmpy's default is off); afterwards the instance still steps (unless it was
    terminated) and its outputs are those of an instance that never saw the call."""
    messages, outputs = [], []
    for make in (instantiate, instantiate_native):
        instance = make(model, "the instance", logging)
        steps = calls(instance, model)
        for call in steps:
            before = len(instance.messages)
            with pytest.raises(FMICallException) as refused:
                call()
            assert refused.value.status == ERROR
            assert [status for status, _ in instance.messages[before:]] == [ERROR]
        if calls is not a_step_after_terminate:
            outputs.append(instance.trace((AN_OUTPUT[model],), 0.01, 20))
        messages.append(instance.errors())
    assert messages[0] == messages[1] and messages[0].startswith(("fmi2SetReal: ", "fmi2DoStep: "))
    if outputs:
        reference = instantiate_native(model, "untouched")
        reference.initialize()
        if calls is a_communication_point_going_back:
            reference.step(0.01)
            reference.step(0.01)
        assert outputs[0] == outputs[1] == reference.trace((AN_OUTPUT[model],), 0.01, 20)


@pytest.mark.parametrize("model", MODELS)
def test_a_wrong_guid_is_refused_alike_in_both_builds(unzipped, native_unzipped, model):
    for folders in (unzipped, native_unzipped):
        folder, description = folders[model]
        wrong = copy.copy(description)
        wrong.guid = "{00000000-0000-0000-0000-000000000000}"
        instance = FmuInstance.__new__(FmuInstance)
        with pytest.raises(Exception, match="instantiate"):
            instance.__init__(folder, wrong, "the instance")
        assert instance.messages == [(ERROR, f"{model} 'the instance': fmi2Instantiate refused: the GUID "
                                             f"'{wrong.guid}' is not this FMU's {description.guid}")]


def flipped(data: bytes, index: int) -> bytes:
    return data[:index] + bytes([data[index] ^ 0xFF]) + data[index + 1:]


@pytest.mark.parametrize("model", MODELS)
def test_a_corrupted_serialised_state_is_refused_and_the_instance_stays_usable(instantiate_native, model):
    instance = instantiate_native(model)
    instance.initialize()
    instance.trace((AN_OUTPUT[model],), 0.01, 30)
    state = instance.slave.getFMUstate()
    serialised = instance.slave.serializeFMUstate(state)
    instance.slave.freeFMUstate(state)
    time = instance.time
    expected = instance.trace((AN_OUTPUT[model],), 0.01, 10)
    # Every byte of the header and the variables, and 400 spread over the model's own state
    # (HookLoad's is large), the checksum's last.
    size = len(serialised)
    places = sorted({*range(min(size, 2048)), *np.linspace(0, size - 1, 400).astype(int).tolist()})
    changed = [flipped(serialised, index) for index in places]
    changed += [serialised[:-1], serialised + b"\0", serialised[:7] + b"2" + serialised[8:], b""]
    for data in changed:
        before = len(instance.messages)
        with pytest.raises(FMICallException) as refused:
            instance.slave.deSerializeFMUstate(data)
        assert refused.value.status == ERROR
        (status, message), = instance.messages[before:]
        assert status == ERROR and message.startswith(f"fmi2DeSerializeFMUstate: the {len(data)} bytes are not a "
                                                      f"serialised state of this {model} FMU")
    assert "their checksum does not match" in instance.errors() and "another format or version" in instance.errors()
    restored = instance.slave.deSerializeFMUstate(serialised)
    instance.slave.setFMUstate(restored)
    instance.slave.freeFMUstate(restored)
    instance.time = time
    assert instance.trace((AN_OUTPUT[model],), 0.01, 10) == expected


# A host that frees one instance twice, in a process of its own (before, the second free crashed
# it): the FMU in the folder argv[1], FMI version argv[2]; prints "freed twice" if it lives on.
FREED_TWICE = """
import ctypes, sys
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
folder, version = sys.argv[1], sys.argv[2]
description = read_model_description(folder)
slave = (FMU2Slave if version == "2" else FMU3Slave)(
    guid=description.guid, unzipDirectory=folder, modelIdentifier=description.coSimulation.modelIdentifier,
    instanceName="freed twice")
slave.instantiate()
if version == "2":
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
else:
    slave.enterInitializationMode(startTime=0.0)
slave.exitInitializationMode()
slave.doStep(0.0, 0.01)
free = slave.dll.fmi2FreeInstance if version == "2" else slave.dll.fmi3FreeInstance
free.argtypes, free.restype = [ctypes.c_void_p], None
free(slave.component)
free(slave.component)
print("freed twice", flush=True)
"""


def freed_twice(folder: Path, version: int) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", FREED_TWICE, str(folder), str(version)], capture_output=True,
                          text=True, timeout=120)


@pytest.mark.parametrize("model", MODELS)
def test_an_instance_freed_twice_leaves_its_host_running_in_both_builds(unzipped, native_unzipped, model):
    for folders in (unzipped, native_unzipped):
        done = freed_twice(folders[model][0], 2)
        assert done.returncode == 0 and done.stdout == "freed twice\n", (done.returncode, done.stderr[-2000:])


@pytest.mark.parametrize("value", [1e308, -1e308])
@pytest.mark.parametrize("name", HOOK_INPUTS)
def test_an_input_beyond_what_the_model_computes_never_gives_nan_with_ok(instantiate, instantiate_native, name,
                                                                        value):
    """Each output after a step is a finite number read with fmi2OK, or the step or the read is
    fmi2Error with a message (before, a block velocity of 1e308 m/s gave NaN hook loads with fmi2OK)."""
    refused = 0
    for make in (instantiate, instantiate_native):
        instance = make("HookLoad", "beyond")
        instance.initialize()
        instance.set(**{name: value})
        try:
            for _ in range(3):
                instance.step(0.01)
                assert all(np.isfinite(instance.get(*HOOK_REALS)))
        except FMICallException as error:
            assert error.status == ERROR
            assert "beyond what the model computes" in instance.errors(), instance.errors()
            refused += 1
    assert (name, value) != ("block_velocity", 1e308) or refused == 2   # the case that gave NaN


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
@pytest.mark.parametrize("model, parameter", [("HookLoad", "hole_length"), ("HookLoad", "youngs_modulus"),
                                              ("Pump", "flow_rate_setpoint"), ("Pump", "start_time"),
                                              ("BlockMotion", "acceleration"), ("BlockMotion", "start_time")])
def test_a_non_finite_parameter_is_refused_alike_at_the_call_that_sets_it(instantiate, instantiate_native, model,
                                                                         parameter, value):
    """fmi2Error from fmi2SetReal with one message, the same in both builds, and the instance
    initialises with the parameter it had (before, the value was taken and refused at the end of
    initialisation, or in the pythonfmu build not at all for a parameter without a range)."""
    messages = []
    for make in (instantiate, instantiate_native):
        instance = make(model, "the instance")
        instance.slave.setupExperiment(startTime=0.0)
        instance.slave.enterInitializationMode()
        with pytest.raises(FMICallException) as refused:
            instance.set(**{parameter: value})
        assert refused.value.status == ERROR
        instance.slave.exitInitializationMode()
        messages.append(instance.errors())
    unit = instance.variables[parameter].unit
    assert messages[0] == messages[1] == (f"fmi2SetReal: parameter '{parameter}' = {value!r} refused: not a finite "
                                          f"number; accepted: a finite number{' in ' + unit if unit else ''}")


CURVED = {"survey": "0, 0; 2, 30, 10; 4, 60, 60; 6, 80, 90", "block_drive": 2}


def test_kept_geometry_traces_alike_in_both_builds_and_repeats_from_a_restored_state(instantiate,
                                                                                   instantiate_native):
    inputs = [(0.1, 0.1 * k * 0.001, 0.0, 0.0) for k in range(2000)]
    kept = {**CURVED, "geometry_refresh_distance": 0.1}
    traces = []
    for make, parameters in ((instantiate, kept), (instantiate_native, kept), (instantiate_native, CURVED)):
        instance = make("HookLoad")
        instance.initialize(**parameters)
        traces.append(hook_trace(instance, 0.001, inputs))
    assert traces[0] == traces[1] and traces[1] != traces[2]   # the same in both builds; the geometry kept
    hook = instantiate_native("HookLoad")
    hook.initialize(**kept)
    hook_trace(hook, 0.001, inputs[:1000])
    state = hook.slave.getFMUstate()
    first = hook_trace(hook, 0.001, inputs[1000:], first=1000)
    hook.slave.setFMUstate(state)
    again = hook_trace(hook, 0.001, inputs[1000:], first=1000)   # its cache now filled by the later steps
    hook.slave.freeFMUstate(state)
    assert first == again == traces[1][1000:]
