"""The FMUs in a plain C host (tests/c_host/hookload_host.c) through the FMI 2.0 C API.

A pythonfmu FMU does not bundle Python: a host that is not itself Python has to preload
libpython and tell the embedded interpreter where its standard library (PYTHONHOME) and its
packages (PYTHONPATH: numpy) are.  The host's hook load must equal the one fmpy computes with
the same calls, and the process must exit cleanly after fmi2FreeInstance.  The native FMUs
(``hookload build --native``) run in the same host with nothing but PATH in its environment,
and their SSP packages in libcosim's C library (tests/c_host/libcosim_host.c) in the same way.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import fmpy
import numpy as np
import pytest

from hookload.cosim import master
from hookload.cosim.c_coupling import embedded_python_environment, read_trace, write_coupling
from hookload.fmus.build import python_library_text
from hookload.fmus.native_build import NATIVE_FOLDER
from hookload.scenarios.loading import parse
from hookload.scenarios.resolving import resolve
from test_ssp import SCENARIOS, STOP_S, _compare, _step, native_packages, ours_native  # noqa: F401  (fixtures)

HOST_SOURCE = Path(__file__).resolve().parent / "c_host" / "hookload_host.c"
FMPY_HEADERS = Path(fmpy.__file__).resolve().parent / "c-code"   # fmpy's copy of the FMI 2.0 headers
BLOCK_VELOCITY = 0.1   # m/s
STEP_S = 0.001
STEPS = 1000           # 1 s


def python_environment() -> dict[str, str]:
    """The environment the FMU's embedded Python needs in a C process."""
    environment = embedded_python_environment()
    if environment is None:
        pytest.skip("this Python has no shared libpython")
    return environment


def compile_host(tmp_path_factory, source: Path, *flags: str) -> Path:
    """The C program of ``source`` compiled with warnings as errors and ``flags`` (libraries
    last); skipped without a C compiler on Linux."""
    compiler = shutil.which(os.environ.get("CC", "cc"))
    if compiler is None or not sys.platform.startswith("linux"):
        pytest.skip(f"needs a C compiler 'cc' on Linux to build tests/c_host/{source.name}")
    program = tmp_path_factory.mktemp(source.stem) / source.stem
    built = subprocess.run([compiler, "-std=c11", "-D_POSIX_C_SOURCE=200809L", "-Wall", "-Wextra", "-Werror",
                            "-O1", "-o", str(program), str(source), *flags], capture_output=True, text=True)
    assert built.returncode == 0, built.stderr
    return program


@pytest.fixture(scope="module")
def host(tmp_path_factory) -> Path:
    return compile_host(tmp_path_factory, HOST_SOURCE, "-I", str(FMPY_HEADERS), "-ldl")


def run_host(host: Path, unzipped, environment: dict[str, str] | None, model: str = "HookLoad",
             input_name: str | None = "block_velocity", output_name: str = "hook_load", steps: int = STEPS,
             strings: dict[str, bytes] | None = None) -> subprocess.CompletedProcess:
    """Run the C host on an unzipped FMU; ``strings`` are String parameters set as raw bytes."""
    folder, description = unzipped[model]
    references = {v.name: v.valueReference for v in description.modelVariables}
    command = [str(host), str(folder.resolve()), model, description.guid,
               str(references[input_name]) if input_name else "-", str(references[output_name]),
               repr(BLOCK_VELOCITY), repr(STEP_S), str(steps),
               *(f"{references[name]}={value.hex()}" for name, value in (strings or {}).items())]
    return subprocess.run(command, capture_output=True, env=environment, timeout=120)


def test_c_host_steps_hookload_like_fmpy_and_exits_cleanly(host, unzipped, instantiate):
    result = run_host(host, unzipped, python_environment())
    assert result.returncode == 0, f"exit status {result.returncode}; stderr:\n{result.stderr.decode()}"
    (line,) = [line for line in result.stdout.decode().splitlines() if line.startswith("output")]
    _, time_s, hook_load = line.split()
    assert float(time_s) == pytest.approx(STEPS * STEP_S)

    reference = instantiate("HookLoad")
    reference.initialize(block_velocity=BLOCK_VELOCITY)
    for k in range(STEPS):
        reference.slave.doStep(k * STEP_S, STEP_S)
    (expected,) = reference.get("hook_load")
    print(f"C host hook load after 1 s: {float(hook_load)!r} N; fmpy: {expected!r} N")
    assert float(hook_load) == pytest.approx(expected, rel=1e-12, abs=1e-9)


def test_c_host_without_libpython_preloaded_runs_the_pythonfmu_fmu_like_fmpy(host, unzipped, instantiate):
    """Nothing but PATH: the FMU's front library loads the libpython of the Python that built it
    (resources/python_library.txt) and names its executable, whose packages (numpy) it finds."""
    if python_library_text() == "":
        pytest.skip("this Python has no shared libpython")
    result = run_host(host, unzipped, {"PATH": os.defpath})
    assert result.returncode == 0, f"exit status {result.returncode}; stderr:\n{result.stderr.decode()}"
    (line,) = [line for line in result.stdout.decode().splitlines() if line.startswith("output")]
    reference = instantiate("HookLoad")
    reference.initialize(block_velocity=BLOCK_VELOCITY)
    for k in range(STEPS):
        reference.slave.doStep(k * STEP_S, STEP_S)
    assert float(line.split()[2]) == pytest.approx(reference.get("hook_load")[0], rel=1e-12, abs=1e-9)


def test_c_host_where_no_libpython_loads_is_told_what_was_tried_and_gets_no_instance(host, unzipped, tmp_path):
    folder, description = unzipped["HookLoad"]
    moved = tmp_path / "HookLoad"
    shutil.copytree(folder, moved)
    (moved / "resources" / "python_library.txt").write_text(f"{sys.executable}\n/nowhere/libpython3.so\n")
    result = run_host(host, {"HookLoad": (moved, description)}, {"PATH": os.defpath})
    assert result.returncode == 1
    assert b"_Py_NoneStruct" in result.stderr and b"fmi2Instantiate returned NULL" in result.stderr
    assert b"would not load from /nowhere/libpython3.so; preload it, e.g. LD_PRELOAD=" in result.stderr


@pytest.mark.parametrize("model, input_name, output, strings", [
    ("Pump", None, "pump_flow_rate", {}),
    ("BlockMotion", None, "block_position", {}),
    ("BlockMotion", None, "block_velocity", {"position_table": b"0,0; 0.4,0.1; 1.25,0.3; 2,0.5"}),
    ("HookLoad", "block_velocity", "hook_load", {}),
    ("HookLoad", "block_velocity", "string_travel", {"restrictions": b"0.2, 0.3, 2.0, 1.5, pipe",
                                                     "survey": b"0, 80; 3, 84, 5; 6, 88, 12"}),
])
def test_c_host_runs_the_native_fmus_with_a_clean_environment_like_fmpy(host, native_unzipped, instantiate_native,
                                                                     model, input_name, output, strings):
    """No Python in the process: no LD_PRELOAD, PYTHONHOME or PYTHONPATH, nothing but PATH."""
    result = run_host(host, native_unzipped, {"PATH": os.defpath}, model=model, input_name=input_name,
                      output_name=output, steps=1500, strings=strings)
    assert result.returncode == 0, f"exit status {result.returncode}; stderr:\n{result.stderr.decode()}"
    *_, line = [line for line in result.stdout.decode().splitlines() if line.startswith("output")]
    reference = instantiate_native(model)
    reference.initialize(**{name: value.decode() for name, value in strings.items()})
    for k in range(1500):
        if input_name:
            reference.set(**{input_name: BLOCK_VELOCITY})
        reference.slave.doStep(k * STEP_S, STEP_S)
    (expected,) = reference.get(output)
    assert float(line.split()[2]) == expected
    assert expected != 0.0


def test_c_host_gets_an_error_naming_a_bad_parameter_of_a_native_fmu(host, native_unzipped):
    result = run_host(host, native_unzipped, {"PATH": os.defpath}, model="BlockMotion", input_name=None,
                      output_name="block_position", steps=10, strings={"position_table": b"0,0;%s%n"})
    assert result.returncode == 1
    assert ("[error] BlockMotion: BlockMotion 'BlockMotion': parameter 'position_table' = '0,0;%s%n' is malformed: "
            "row 2 '%s%n' does not have the form 'time,position'") in result.stderr.decode()
    assert b"fmi2ExitInitializationMode returned error" in result.stderr


# -- the laboratory system coupled in C (tests/c_host/coupled_host.c) -------------------------

COUPLED_SOURCE = HOST_SOURCE.parent / "coupled_host.c"
LAB = Path(__file__).resolve().parents[1] / "scenarios" / "test01_20Hz.toml"


@pytest.fixture(scope="module")
def coupled_host(tmp_path_factory) -> Path:
    return compile_host(tmp_path_factory, COUPLED_SOURCE, "-I", str(FMPY_HEADERS), "-ldl")


def lab_scenario(fmu_paths: dict[str, Path], overrides: list[str]):
    parsed = parse(LAB, overrides)
    return resolve(parsed, {name: fmu_paths[name] for name in parsed.project_models})


def run_coupled(coupled_host: Path, scenario, unzipped, tmp_path: Path, environment: dict[str, str]):
    folders = {name: unzipped[component.model_identifier][0] for name, component in scenario.components.items()}
    coupling = write_coupling(scenario, folders, tmp_path / "coupling.txt")
    return subprocess.run([str(coupled_host), str(coupling), str(tmp_path / "trace.txt")], capture_output=True,
                          env=environment, timeout=300)


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_coupled_c_host_traces_the_lab_system_as_the_runner_native(coupled_host, native_fmus, native_unzipped,
                                                                   tmp_path, scheme):
    """The three native FMUs of test 1 coupled in C, with nothing but PATH in the environment,
    give every recorded signal of the runner's master bit for bit (the trace of `hookload run
    --native`, before it is rounded into trace.csv)."""
    scenario = lab_scenario(native_fmus, ["simulation.stop_time_s=2.5", f'simulation.scheme="{scheme}"'])
    result = run_coupled(coupled_host, scenario, native_unzipped, tmp_path, {"PATH": os.defpath})
    assert result.returncode == 0, f"exit status {result.returncode}; stderr:\n{result.stderr.decode()}"
    assert result.stdout.decode().startswith("steps 2500 loop_s ")
    time_s, signals = read_trace(scenario, tmp_path / "trace.txt")
    run = master.simulate(scenario)
    assert run.failure is None
    assert np.array_equal(time_s, run.time)
    for signal in scenario.recorded:
        assert np.array_equal(signals[signal], run.signals[signal]), signal
    assert np.ptp(signals["hookload.hook_load"]) > 1.0


def test_coupled_c_host_runs_the_pythonfmu_lab_system_as_the_runner(coupled_host, built_fmus, unzipped, tmp_path):
    scenario = lab_scenario(built_fmus, ["simulation.stop_time_s=1.2"])
    result = run_coupled(coupled_host, scenario, unzipped, tmp_path, python_environment())
    assert result.returncode == 0, f"exit status {result.returncode}; stderr:\n{result.stderr.decode()}"
    _, signals = read_trace(scenario, tmp_path / "trace.txt")
    run = master.simulate(scenario)
    assert np.array_equal(signals["hookload.hook_load"], run.signals["hookload.hook_load"])


def test_coupled_c_host_reports_a_bad_parameter_and_a_bad_coupling_file(coupled_host, native_fmus,
                                                                         native_unzipped, tmp_path):
    scenario = lab_scenario(native_fmus, ["simulation.stop_time_s=0.1"])
    scenario.components["block"].parameters["position_table"] = "0,0;%s%n"
    result = run_coupled(coupled_host, scenario, native_unzipped, tmp_path, {"PATH": os.defpath})
    assert result.returncode == 1
    assert "parameter 'position_table' = '0,0;%s%n' is malformed" in result.stderr.decode()
    assert "error: component 'block': fmi2ExitInitializationMode failed with status error" in result.stderr.decode()

    broken = tmp_path / "broken.txt"
    broken.write_text("hookload-coupling 1\ntime 0 1 0.001 10\nscheme jacobi\ncomponent zz 00 00 00\n")
    result = subprocess.run([str(coupled_host), str(broken), "-"], capture_output=True, env={"PATH": os.defpath})
    assert result.returncode == 2
    assert (b"error: coupling file, line 4: a component's name, folder, model identifier and GUID are "
            b"hexadecimal bytes") in result.stderr


# -- an SSP package in libcosim's C library (tests/c_host/libcosim_host.c) -------------------

LIBCOSIM_SOURCE = HOST_SOURCE.parent / "libcosim_host.c"


@pytest.fixture(scope="module")
def libcosim_host(tmp_path_factory) -> Path:
    """The C program linked against the libcosimc.so shipped in the libcosimpy wheel."""
    libcosimpy = pytest.importorskip("libcosimpy",
                                     reason="libcosimpy (the Open Simulation Platform's libcosim) is not installed")
    library = Path(libcosimpy.__file__).resolve().parent / "libcosimc"
    return compile_host(tmp_path_factory, LIBCOSIM_SOURCE, "-L", str(library), "-l:libcosimc.so",
                        f"-Wl,-rpath,{library}")


def run_libcosim(libcosim_host: Path, package: Path, steps: int, reference: int) -> subprocess.CompletedProcess:
    """The hook load of component 'hookload' after each step, with nothing but PATH in the environment."""
    return subprocess.run([str(libcosim_host), str(package), str(steps), "hookload", str(reference)],
                          capture_output=True, env={"PATH": os.environ["PATH"]}, timeout=300)


@pytest.mark.parametrize("case", list(SCENARIOS))
def test_libcosim_c_library_runs_the_native_package_like_our_jacobi_master(
        libcosim_host, native_fmu_dir, native_packages, ours_native, case):  # noqa: F811  (fixtures of test_ssp)
    description = fmpy.read_model_description(str(native_fmu_dir / NATIVE_FOLDER / "HookLoad.fmu"))
    (reference,) = [v.valueReference for v in description.modelVariables if v.name == "hook_load"]
    steps = round(STOP_S / _step(native_packages[case]))
    result = run_libcosim(libcosim_host, native_packages[case], steps, reference)
    assert result.returncode == 0, f"exit status {result.returncode}; stderr:\n{result.stderr.decode()}"
    hook_load = np.array([float(line) for line in result.stdout.decode().splitlines()])
    assert len(hook_load) == steps
    difference, _ = _compare(f"libcosim C library native {case}", hook_load, ours_native[case])
    assert difference == 0.0


def test_libcosim_c_library_fails_cleanly_on_a_missing_package(libcosim_host, tmp_path):
    result = run_libcosim(libcosim_host, tmp_path / "missing.ssp", 10, 0)
    assert result.returncode == 1
    assert result.stdout == b""
    assert b"error: cosim_ssp_execution_create failed: " in result.stderr
    assert b"missing.ssp" in result.stderr
