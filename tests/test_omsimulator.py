"""OMSimulator, where it is installed: ``$HOOKLOAD_OMSIMULATOR`` (the path of its ``OMSimulator``
program) or ``OMSimulator`` on ``PATH``; the tests skip, saying so, where it is not (CI does not
build it: its sources and their third-party libraries take far longer to build than the suite
may run).

Test 1 over 12 s at its 1 ms step, the native FMUs, its result written as a .mat file (every
number in full; its CSV file keeps 12 significant digits), compared at the same communication
points with our master's run recorded at every step.  OMSimulator's master steps every component
from the outputs of the last communication point, as ``scheme = "jacobi"`` does; ``hookload run``
steps Gauss-Seidel by default, which on test 1 is up to 0.3885 N different (at 11.026 s): the
comparison is with the Jacobi run.  Measured with OMSimulator b3cd458 of 2025-11-03, the 3.0
line: the container FMU (``hookload export-fmu``) and the SSP (``hookload export-ssp``) from
OMSimulator's command line, and the SSP from its Python API, equal that run bit for bit at all
12 001 communication points and at the one OMSimulator adds after its last step (1.21e-12 s: it
sums its steps), with no error.
OMSimulator reads no String value of a parameter set (its issue #1518); the package's copy of
HookLoad carries its tables as start-value files (``resources/start_values/``), which the FMU
reads itself.  Without them the SSP ran with HookLoad's ``annulus_sections`` and
``restrictions`` at the FMU's defaults: up to 37.03 N off the run with the scenario's tables
(at 10.859 s, the first restriction's peak).  On this run each table counts:
``annulus_sections`` from 8.758 s on (the BHA enters the 52 mm section), ``restrictions`` from
10.614 s on.  HookLoad alone, FMI 2.0 and 3.0, its String tables set after instantiation: every
output equals fmpy's ``simulate_fmu`` at every step (14.24 N off the run without the tables).
Every comparison is therefore exact (a difference of 0 was measured).

OMSimulator writes nearly every communication point twice; the last row of each point is
compared, and its time (up to 1.2e-12 s off k * 1 ms, its steps summed) taken as the nearest
step of ours.
"""
from __future__ import annotations

import json
import os
import shutil
import struct
import subprocess
import sys
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from hookload.cosim import master
from hookload.cosim.container import export_container
from hookload.cosim.ssp import NAMESPACES, export_ssp, scenario_for_export
from hookload.fmus.native_build import NATIVE_FOLDERS, build_native_fmus

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "test01_20Hz.toml"
STOP_S = 12.0        # both String tables count on test 1 from 8.758 s and 10.614 s on
STEP_S = 0.001
SETTINGS = [f"simulation.stop_time_s={STOP_S}"]
# OMSimulator's own install leaves its SSD schema where its program does not look; not about the package.
SCHEMA_WARNING = "could not load the ssd schema file"
# HookLoad alone, pulled in a deviated well with a restriction: two String tables in play.
ALONE = {"block_velocity": 0.1, "survey": "0, 80; 3, 84, 5; 6, 88, 12", "restrictions": "0.2, 0.3, 2.0, 1.5, pipe"}


@pytest.fixture(scope="session")
def omsimulator() -> Path:
    """The OMSimulator program (the test skips where there is none)."""
    found = os.environ.get("HOOKLOAD_OMSIMULATOR") or shutil.which("OMSimulator")
    if not found or not os.access(found, os.X_OK):
        pytest.skip("OMSimulator is not installed here: set HOOKLOAD_OMSIMULATOR to its OMSimulator program "
                    "or put it on PATH (built from github.com/OpenModelica/OMSimulator)")
    return Path(found)


def read_mat(path: Path) -> dict[str, np.ndarray]:
    """A result file of OMSimulator (MATLAB 4 format, OpenModelica's transposed layout: ``name``
    one column per variable, ``dataInfo`` per variable its matrix and its 1-based column, negative
    for a negated alias; ``data_2`` one column per row of the result): variable -> values."""
    data, matrices, position = path.read_bytes(), {}, 0
    element = {0: "<f8", 1: "<f4", 2: "<i4", 5: "u1"}   # the type code's P digit
    while position < len(data):
        kind, rows, columns, _, name_length = struct.unpack_from("<5i", data, position)
        name = data[position + 20:position + 20 + name_length].rstrip(b"\0").decode()
        start = position + 20 + name_length
        values = np.frombuffer(data, element[kind // 10 % 10], rows * columns, start).reshape(columns, rows)
        matrices[name] = values
        position = start + values.nbytes
    names = [bytes(column).rstrip(b"\0 ").decode() for column in matrices["name"]]
    result = {}
    for name, (matrix, column, *_) in zip(names, matrices["dataInfo"]):
        if matrix in (0, 2):       # the time (0) and the signals (2); 1: parameters, not compared
            result[name] = np.sign(column) * matrices["data_2"][:, abs(column) - 1]
    return result


def differences(result: dict[str, np.ndarray], prefix: str, time_s: np.ndarray,
                signals: dict[str, np.ndarray]) -> list[str]:
    """Where OMSimulator's result differs from our run at the same communication points, by any
    bit: each signal's count of differing points and its largest difference."""
    time = result["time"]
    last = np.r_[time[1:] != time[:-1], True]     # the last row of each communication point
    time = time[last]
    steps = np.rint((time - time_s[0]) / STEP_S).astype(int)
    problems = []
    if steps[-1] != len(time_s) - 1 or np.max(np.abs(time_s[steps] - time)) > 1e-9:
        problems.append(f"communication points: OMSimulator's end at {time[-1]!r} s, up to "
                        f"{np.max(np.abs(time_s[np.minimum(steps, len(time_s) - 1)] - time)):.3g} s off ours")
        return problems
    for name, values in signals.items():
        theirs = result[prefix + name][last]
        off = theirs != values[steps]
        if off.any():
            problems.append(f"{name}: {off.sum()} of {len(off)} points differ, by up to "
                            f"{np.max(np.abs(theirs - values[steps])):.6g}")
    return problems


def our_run(fmu_dir: Path, *settings: str) -> master.RunResult:
    """Our master's Jacobi run of test 1 (native FMUs), every step recorded."""
    scenario = scenario_for_export(SCENARIO, [*SETTINGS, "simulation.scheme=jacobi",
                                              "simulation.record_interval_s=0.001", *settings], fmu_dir, native=True)
    result = master.simulate(scenario)
    assert result.failure is None, result.failure
    return result


def at_defaults(fmu_dir: Path, *tables: str) -> master.RunResult:
    """Our Jacobi run of test 1 with HookLoad's ``tables`` at the FMU's defaults."""
    fmu = scenario_for_export(SCENARIO, SETTINGS, fmu_dir, native=True).components["hookload"].fmu
    start = {v.name: v.start for v in read_model_description(str(fmu)).modelVariables}
    return our_run(fmu_dir, *(f"components.hookload.parameters.{name}={json.dumps(start[name])}" for name in tables))


def run(command: list, folder: Path) -> list[str]:
    """Run OMSimulator in ``folder``; its log's error and warning lines (it exited 0).  A Lua
    script is skipped where OMSimulator has no Lua (its later versions, or a shared build)."""
    done = subprocess.run([str(part) for part in command], cwd=folder, capture_output=True, text=True, timeout=300)
    lines = (done.stdout + done.stderr).splitlines()
    no_lua = [line for line in lines if line.startswith("error") and ("Lua support" in line or "Lua is only" in line)]
    if no_lua:
        pytest.skip(f"this OMSimulator runs no Lua script: {no_lua[0]}")
    assert done.returncode == 0, "\n".join(lines[-40:])
    return [line for line in lines if line.startswith(("error", "warning")) and SCHEMA_WARNING not in line]


def lua_text(text: str) -> str:
    """A Lua string literal of ``text``: quotes, backslashes and control characters as decimal escapes."""
    return '"' + "".join(f"\\{ord(c):03d}" if c in '"\\' or not c.isprintable() else c for c in text) + '"'


@pytest.fixture(scope="module")
def jacobi(native_fmu_dir) -> master.RunResult:
    return our_run(native_fmu_dir)


@pytest.fixture(scope="module")
def package(native_fmu_dir, tmp_path_factory) -> Path:
    return export_ssp(SCENARIO, tmp_path_factory.mktemp("oms_ssp") / "test01.ssp", SETTINGS, native_fmu_dir, True)


def test_a_result_one_bit_or_one_point_off_is_told(jacobi):
    """The comparison itself, without OMSimulator: our own run as a result file would hold it
    (every point twice) passes; one value one bit off, or a point missing, does not."""
    doubled = np.repeat(np.arange(len(jacobi.time)), 2)
    result = {"time": jacobi.time[doubled], **{f"x.{n}": v[doubled] for n, v in jacobi.signals.items()}}
    assert differences(result, "x.", jacobi.time, jacobi.signals) == []
    nudged = {name: values.copy() for name, values in result.items()}
    nudged["x.hookload.hook_load"][-3] = np.nextafter(nudged["x.hookload.hook_load"][-3], np.inf)
    one_bit = np.spacing(jacobi.signals["hookload.hook_load"][-2])
    assert differences(nudged, "x.", jacobi.time, jacobi.signals) == [
        f"hookload.hook_load: 1 of {len(jacobi.time)} points differ, by up to {one_bit:.6g}"]
    short = {name: values[:-2] for name, values in result.items()}
    assert differences(short, "x.", jacobi.time, jacobi.signals)[0].startswith("communication points")


def test_the_container_fmu_in_omsimulator_is_our_jacobi_master_bit_for_bit(omsimulator, native_fmu_dir, jacobi,
                                                                          tmp_path):
    container = export_container(SCENARIO, tmp_path / "test01.fmu", SETTINGS, native_fmu_dir, True)
    problems = run([omsimulator, "--mode=cs", f"--stopTime={STOP_S!r}", f"--stepSize={STEP_S!r}",
                    "--resultFile=container.mat", f"--tempDir={tmp_path}", container], tmp_path)
    assert problems == []
    result = read_mat(tmp_path / "container.mat")
    assert differences(result, "", jacobi.time, jacobi.signals) == []
    assert len(result["time"]) > 2 * len(jacobi.time)         # a point after the tiny last step too


def test_the_ssp_on_omsimulators_command_line_is_our_jacobi_master_with_the_scenarios_tables(
        omsimulator, package, jacobi, native_fmu_dir, tmp_path):
    """The package as exported, from the command line: OMSimulator reads no String value of a
    parameter set, and HookLoad's copy in the package carries its tables as start-value files;
    no error, and the trace is ours bit for bit, which each table changes."""
    with zipfile.ZipFile(package) as archive:
        assert "resources/hookload/HookLoad.fmu" in archive.namelist()
        assert all(ElementTree.fromstring(archive.read(entry)).find(".//ssv:String", NAMESPACES) is None
                   for entry in archive.namelist() if entry.endswith(".ssv"))
    problems = run([omsimulator, f"--stopTime={STOP_S!r}", f"--stepSize={STEP_S!r}", "--resultFile=ssp.mat",
                    f"--tempDir={tmp_path}", package], tmp_path)
    assert problems == []
    result = read_mat(tmp_path / "ssp.mat")
    prefix = "test01_20Hz.test01_20Hz."
    assert differences(result, prefix, jacobi.time, jacobi.signals) == []
    for name in ("annulus_sections", "restrictions"):       # each table counts on this run
        without = at_defaults(native_fmu_dir, name)
        assert differences(result, prefix, without.time, without.signals) != [], name


def test_the_ssp_in_omsimulators_python_api_is_our_jacobi_master(omsimulator, package, jacobi, tmp_path):
    """Its Python API (``OMSimulatorPython3`` beside the program, with this Python): the package
    as exported, ``SSP(file).instantiate()`` at the scenario's step, no error or warning."""
    wrapper = omsimulator.with_name("OMSimulatorPython3")
    if not wrapper.is_file():
        pytest.skip(f"no OMSimulatorPython3 beside {omsimulator}: this OMSimulator has no Python API")
    (tmp_path / "run.py").write_text("\n".join([
        "from OMSimulator import SSP",
        f"model = SSP({str(package)!r}, temp_dir={str(tmp_path / 'temp')!r}).instantiate()",
        'model.setResultFile("py.mat")', f"model.setStopTime({STOP_S!r})", f"model.setFixedStepSize({STEP_S!r})",
        "model.initialize()", "model.simulate()", "model.terminate()", "model.delete()"]) + "\n")
    python_first = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    done = subprocess.run([str(wrapper), "run.py"], cwd=tmp_path, capture_output=True, text=True, timeout=300,
                          env=python_first)
    lines = (done.stdout + done.stderr).splitlines()
    assert done.returncode == 0, "\n".join(lines[-40:])
    assert [line for line in lines if line.startswith(("error", "warning")) and SCHEMA_WARNING not in line] == []
    assert differences(read_mat(tmp_path / "py.mat"), "test01_20Hz.", jacobi.time, jacobi.signals) == []


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_hookload_alone_in_omsimulator_is_fmpys_run_bit_for_bit(omsimulator, native_fmu_dir, fmi_version, tmp_path):
    """Both FMI versions of the native HookLoad in a system of its own (Lua): a Real start value
    before instantiation, the String tables after it; every output at every step as fmpy's."""
    if fmi_version == 2:
        fmu = native_fmu_dir / NATIVE_FOLDERS[2] / "HookLoad.fmu"
    else:
        (fmu,) = (path for path in build_native_fmus(tmp_path / NATIVE_FOLDERS[3], fmi_version=3)
                  if path.stem == "HookLoad")
    strings = {name: value for name, value in ALONE.items() if isinstance(value, str)}
    lines = [f"oms_setTempDirectory({lua_text(str(tmp_path))})", 'oms_newModel("m")',
             'oms_addSystem("m.root", oms_system_wc)', f'oms_addSubModel("m.root.hookload", {lua_text(str(fmu))})',
             f'oms_setReal("m.root.hookload.block_velocity", {ALONE["block_velocity"]!r})',
             'oms_setResultFile("m", "alone.mat")', f'oms_setStopTime("m", {STOP_S!r})',
             f'oms_setFixedStepSize("m.root", {STEP_S!r})', 'oms_instantiate("m")']
    lines += [f'oms_setString("m.root.hookload.{name}", {lua_text(value)})' for name, value in strings.items()]
    lines += ['oms_initialize("m")', 'oms_simulate("m")', 'oms_terminate("m")', 'oms_delete("m")']
    (tmp_path / "alone.lua").write_text("\n".join(lines) + "\n")
    problems = run([omsimulator, "alone.lua"], tmp_path)
    assert problems == []
    ours = simulate_fmu(str(fmu), stop_time=STOP_S, step_size=STEP_S, output_interval=STEP_S, start_values=ALONE)
    outputs = [v.name for v in read_model_description(str(fmu)).modelVariables if v.causality == "output"]
    signals = {name: ours[name].astype(float) for name in outputs}
    assert differences(read_mat(tmp_path / "alone.mat"), "m.root.hookload.", ours["time"], signals) == []
    without = simulate_fmu(str(fmu), stop_time=STOP_S, step_size=STEP_S, output_interval=STEP_S,
                           start_values={"block_velocity": ALONE["block_velocity"]})
    assert not np.array_equal(without["hook_load"], ours["hook_load"])      # the tables count on this run
