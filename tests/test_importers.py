"""The FMUs in importers of other makers, run as their users run them: fmusim (Reference-FMUs
0.0.39: FMI 2.0 and 3.0 co-simulation) and the FMU Compliance Checker (FMI 2.0), built by
``.ci/run`` into ``$HOOKLOAD_IMPORTERS`` (default ``~/.cache/hookload-importers``; the tests skip,
saying so, where they are not built).  Every FMU - the pythonfmu, native FMI 2.0 and native FMI
3.0 builds, a container FMU and the release bundles - runs to its stop time with a log free of
errors and warnings, and its trace equals fmpy's run of the same FMU to the digits the importer
writes: fmusim prints 16 significant digits, the Compliance Checker 17 (bit for bit).  The
pythonfmu FMUs run in them with nothing but ``PATH`` in the environment.

OMSimulator, which CI does not build, runs where it is installed (``tests/test_omsimulator.py``);
here its call sequence is made with fmpy's low-level API: String values set in initialisation
mode, the time read with fmi3GetFloat64 after initialisation and after every step, and
communication points summed, which leaves a last step far below the FMUs' 1 ns grid."""
from __future__ import annotations

import csv
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave
from fmpy.util import read_csv, read_ref_opt_file

from hookload.cosim.container import export_container
from hookload.fmus.native_build import NATIVE_FOLDERS, build_native_fmus
from hookload.fmus.release import export_release
from conftest import FmuInstance

ROOT = Path(__file__).resolve().parents[1]
IMPORTERS = Path(os.environ.get("HOOKLOAD_IMPORTERS", Path.home() / ".cache" / "hookload-importers")) / "bin"
MODELS = ("HookLoad", "BlockMotion", "Pump")
STEP_S = 0.001
STOP_S = 1.0
CONTAINER_STOP_S = 2.0      # test 1's pull starts at 1 s
OMS_STOP_S = 2.0            # summed 1 ms steps end 1.1e-13 s short of it: OMSimulator's tiny last step
# Each model's run: HookLoad pulled in a deviated well with friction fluctuation (a String table and
# the random stream in play), BlockMotion replaying a table, Pump ramping from the start.
START_VALUES = {"HookLoad": {"block_velocity": 0.1, "survey": "0, 80; 3, 84, 5; 6, 88, 12",
                             "friction_noise_amplitude": 0.05},
                "BlockMotion": {"position_table": "0,0; 0.4,0.1; 1.25,0.3; 2,0.5"},
                "Pump": {"start_time": 0.1, "ramp_time": 0.5}}
CLEAN = {"PATH": os.defpath}   # no Python in the importer's environment
# HookLoad's String tables, as OMSimulator sets them (oms_setString once instantiated: initialisation mode).
TABLES = {"survey": "0, 80; 3, 84, 5; 6, 88, 12", "restrictions": "0.2, 0.3, 2.0, 1.5, pipe",
          "annulus_sections": "3.21, 4.12, 0.052, 1.0, 0.3"}


def importer(name: str) -> Path:
    program = IMPORTERS / name
    if not os.access(program, os.X_OK):
        pytest.skip(f"{name} is not built in {IMPORTERS}: .ci/run builds it (set HOOKLOAD_IMPORTERS to its folder)")
    return program


@pytest.fixture(scope="module")
def fmi3_fmus(tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("importers_fmi3") / NATIVE_FOLDERS[3]
    return {path.stem: path for path in build_native_fmus(folder, fmi_version=3)}


@pytest.fixture(scope="module")
def fmus(built_fmus, native_fmus, fmi3_fmus) -> dict[str, dict[str, Path]]:
    return {"pythonfmu": built_fmus, "native": native_fmus, "native FMI 3.0": fmi3_fmus}


def fmusim(fmu: Path, folder: Path, stop: float, start_values=None, input_file: Path | None = None,
           interval: float = STEP_S) -> np.ndarray:
    """fmusim's run of ``fmu`` (co-simulation, stepping at ``interval``): its result, after
    checking that it exited 0 with no error or warning in its log."""
    output, log = folder / f"{fmu.stem}_fmusim.csv", folder / f"{fmu.stem}_fmusim.log"
    command = [str(importer("fmusim")), "--interface-type", "cs", "--stop-time", repr(stop),
               "--output-interval", repr(interval), "--logging-on", "--log-file", str(log),
               "--output-file", str(output)]
    for name, value in (start_values or {}).items():
        command += ["--start-value", name, str(value)]
    if input_file is not None:
        command += ["--input-file", str(input_file)]
    run = subprocess.run([*command, str(fmu)], capture_output=True, text=True, env=CLEAN, timeout=300)
    text = log.read_text() if log.exists() else ""
    assert run.returncode == 0, f"fmusim exited {run.returncode}:\n{run.stderr}\n{text[-3000:]}"
    problems = [line for line in text.splitlines() if line.startswith(("[Error]", "[Warning]", "[Fatal]"))]
    assert problems == [], "\n".join(problems[:20])
    return read_csv(str(output))


def fmu_check(fmu: Path, folder: Path, stop: float, input_file: Path | None = None, step: float = STEP_S) -> np.ndarray:
    """The Compliance Checker's run of ``fmu`` (co-simulation at ``step``, every step written): its
    result, after checking its summary: no warning or error from the FMU or the checker."""
    output, log = folder / f"{fmu.stem}_check.csv", folder / f"{fmu.stem}_check.log"
    command = [str(importer("fmuCheck.linux64")), "-k", "cs", "-l", "3", "-h", repr(step), "-s", repr(stop),
               "-n", "0", "-e", str(log), "-o", str(output), "-t", str(folder)]
    if input_file is not None:
        command += ["-i", str(input_file)]
    run = subprocess.run([*command, str(fmu)], capture_output=True, text=True, env=CLEAN, timeout=300)
    text = log.read_text()
    assert run.returncode == 0, f"the Compliance Checker exited {run.returncode}:\n{text[-3000:]}"
    for line in ("\t0 warning(s) and error(s)", "\t0 Warning(s)", "\t0 Error(s)"):
        assert line in text.splitlines(), text[-3000:]
    with output.open(newline="") as file:
        rows = list(csv.reader(file))
    names = rows[0]
    return np.array([tuple(float(value) for value in row) for row in rows[1:]],
                    dtype=[(name, float) for name in names])


def same_digits(ours: np.ndarray, theirs: np.ndarray, names, digits: int) -> list[str]:
    """The columns whose values differ in the first ``digits`` significant digits."""
    return [name for name in names
            if [f"{float(value):.{digits - 1}e}" for value in ours[name]]
            != [f"{float(value):.{digits - 1}e}" for value in theirs[name]]]


def outputs_of(fmu: Path) -> list[str]:
    return [v.name for v in read_model_description(str(fmu)).modelVariables if v.causality == "output"]


def moving(result: np.ndarray, names) -> bool:
    return any(np.ptp(result[name].astype(float)) > 0 for name in names)


@pytest.mark.parametrize("build", ["pythonfmu", "native", "native FMI 3.0"])
@pytest.mark.parametrize("model", MODELS)
def test_fmusim_runs_each_fmu_like_fmpy(fmus, build, model, tmp_path):
    fmu = fmus[build][model]
    theirs = fmusim(fmu, tmp_path, STOP_S, START_VALUES[model])
    ours = simulate_fmu(str(fmu), stop_time=STOP_S, output_interval=STEP_S, start_values=START_VALUES[model])
    names = outputs_of(fmu)
    assert len(theirs) == len(ours) == round(STOP_S / STEP_S) + 1
    assert same_digits(ours, theirs, ["time", *names], 16) == []
    assert moving(ours, names)


@pytest.mark.parametrize("build", ["pythonfmu", "native"])
@pytest.mark.parametrize("model", MODELS)
def test_the_compliance_checker_runs_each_fmi2_fmu_like_fmpy_bit_for_bit(fmus, build, model, tmp_path):
    """The checker sets no start values: the defaults, and HookLoad's block velocity as an input."""
    fmu = fmus[build][model]
    inputs = None
    if model == "HookLoad":
        inputs = tmp_path / "inputs.csv"
        inputs.write_text(f"time,block_velocity\n0,0.1\n{STOP_S!r},0.1\n")
    theirs = fmu_check(fmu, tmp_path, STOP_S, inputs)
    ours = simulate_fmu(str(fmu), stop_time=STOP_S, output_interval=STEP_S,
                        start_values={"block_velocity": 0.1} if inputs else {})
    names = outputs_of(fmu)
    assert len(theirs) == len(ours)
    for name in names:
        assert np.array_equal(theirs[name], ours[name].astype(float)), name
    assert model == "Pump" or moving(ours, names)      # the default pump starts later than 1 s


@pytest.mark.parametrize("native", [True, False], ids=["native", "pythonfmu"])
def test_the_container_fmu_runs_in_fmusim_and_the_compliance_checker_like_fmpy(built_fmus, fmu_dir, native_fmu_dir,
                                                                               native, tmp_path):
    """To a stop time half a step past the last whole step: both importers end with that short step."""
    container = export_container(ROOT / "scenarios" / "test01_20Hz.toml", tmp_path / "test01_system.fmu",
                                 [f"simulation.stop_time_s={CONTAINER_STOP_S}"], native_fmu_dir if native else fmu_dir,
                                 native)
    stop = CONTAINER_STOP_S + STEP_S / 2
    ours = simulate_fmu(str(container), stop_time=CONTAINER_STOP_S, step_size=STEP_S, output_interval=STEP_S)
    names = outputs_of(container)
    theirs = fmusim(container, tmp_path, stop)
    assert theirs["time"][-1] == stop and theirs["time"][-2] == CONTAINER_STOP_S
    assert same_digits(ours, theirs[:-1], names, 16) == []
    checked = fmu_check(container, tmp_path, stop)
    assert checked["time"][-1] == pytest.approx(stop, abs=1e-12)
    for name in names:
        assert np.array_equal(checked[name][:-1], ours[name].astype(float)), name
    assert same_digits(theirs[-1:], checked[-1:], names, 16) == []
    assert theirs["hookload.hook_load"][-1] != theirs["hookload.hook_load"][-2]
    assert moving(ours, ["hookload.hook_load"])


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_the_release_bundles_reference_is_reproduced_by_fmusim_and_the_compliance_checker(native_fmu_dir, fmi3_fmus,
                                                                                         fmi_version, tmp_path):
    """As an importer follows a bundle: the options file's step and stop time, the inputs file."""
    fmu_dir = native_fmu_dir if fmi_version == 2 else fmi3_fmus["HookLoad"].parents[1]
    for folder in export_release(fmu_dir, tmp_path / "release", fmi_version):
        model = folder.name
        options = read_ref_opt_file(str(folder / f"{model}_ref.opt"))
        reference = read_csv(str(folder / f"{model}_ref.csv"))
        inputs = folder / f"{model}_in.csv"
        inputs = inputs if inputs.is_file() else None
        every = round(0.01 / options["StepSize"])
        theirs = fmusim(folder / f"{model}.fmu", tmp_path, options["StopTime"], input_file=inputs,
                        interval=options["StepSize"])[::every]
        assert same_digits(reference, theirs, reference.dtype.names, 16) == [], model
        if fmi_version == 2:
            checked = fmu_check(folder / f"{model}.fmu", tmp_path, options["StopTime"], inputs,
                                options["StepSize"])[::every]
            if inputs is None:
                for name in reference.dtype.names[1:]:
                    assert np.array_equal(checked[name], reference[name]), (model, name)
                continue
            # The checker interpolates the inputs linearly at its own summed times, up to 4e-13 s
            # off the file's rows; stick-slip makes that last-bit input difference 0.0148 N.
            off = np.max(np.abs(checked["hook_load"] - reference["hook_load"]))
            print(f"the Compliance Checker's HookLoad from the bundle's inputs: hook load up to {off:.3g} N off")
            assert np.max(np.abs(checked["time"] - reference["time"])) < 1e-12
            assert 0.0 < off < 0.05


def _omsimulator_run(slave, fmi3: bool, time_reference: int | None, strings: dict[int, str], outputs: list[int],
                     stop: float) -> tuple[list[float], list[tuple[float, ...]], float]:
    """OMSimulator's calls: initialisation, the String values in initialisation mode (where
    ``oms_setString`` after ``oms_instantiate`` puts them: it reads none from an SSP), the time
    read after it and after every step, communication points summed, the last step what is left."""
    if fmi3:
        slave.enterInitializationMode(startTime=0.0, stopTime=stop)
    else:
        slave.setupExperiment(startTime=0.0, stopTime=stop)
        slave.enterInitializationMode()
    for reference, value in strings.items():
        slave.setString([reference], [value])
    slave.exitInitializationMode()
    read = slave.getFloat64 if fmi3 else slave.getReal
    times = [read([time_reference])[0]] if fmi3 else []
    rows, point, steps = [], 0.0, []
    while point < stop:
        steps.append(STEP_S if point + STEP_S <= stop else stop - point)
        slave.doStep(point, steps[-1])
        point += steps[-1]
        if fmi3:
            times.append(read([time_reference])[0])
        rows.append(tuple(read(outputs)))
    return times, rows, steps[-1]


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_omsimulator_s_call_sequence_with_a_tiny_last_step_runs_without_error(native_fmus, fmi3_fmus, fmi_version,
                                                                              tmp_path):
    fmu = (native_fmus if fmi_version == 2 else fmi3_fmus)["HookLoad"]
    description = read_model_description(str(fmu))
    variables = {v.name: v for v in description.modelVariables}
    folder = extract(str(fmu), unzipdir=str(tmp_path / "unzipped"))
    if fmi_version == 3:
        messages = []
        slave = FMU3Slave(guid=description.guid, unzipDirectory=folder, instanceName="hookload",
                          modelIdentifier=description.coSimulation.modelIdentifier)
        slave.instantiate(logMessage=lambda environment, status, category, message: messages.append(message))
    else:
        instance = FmuInstance(Path(folder), description, "hookload")     # records the log
        slave, messages = instance.slave, instance.messages
    strings = {variables[name].valueReference: value for name, value in TABLES.items()}
    outputs = [variables[name].valueReference for name in ("hook_load", "string_travel")]
    (slave.setFloat64 if fmi_version == 3 else slave.setReal)([variables["block_velocity"].valueReference], [0.1])
    times, rows, last = _omsimulator_run(slave, fmi_version == 3, variables["time"].valueReference
                                         if fmi_version == 3 else None, strings, outputs, OMS_STOP_S)
    slave.terminate()
    slave.freeInstance()
    print(f"FMI {fmi_version}.0: {len(rows)} steps, the last {last!r} s")
    assert 0.0 < last < 1e-9 and len(rows) == round(OMS_STOP_S / STEP_S) + 1
    assert messages == []
    if fmi_version == 3:
        assert times[0] == 0.0 and times[-1] == times[-2] == pytest.approx(OMS_STOP_S, abs=1e-15)
        assert np.allclose(times[1:-1], STEP_S * np.arange(1, len(times) - 1), rtol=0, atol=1e-15)
    # The same FMU stepped k * h to the stop time by fmpy, without the tiny step, with the same tables
    # (which change the hook load: they were not dropped).
    names = ["hook_load", "string_travel"]
    ours = simulate_fmu(str(fmu), stop_time=OMS_STOP_S, output_interval=STEP_S,
                        start_values={"block_velocity": 0.1, **TABLES}, output=names)
    assert rows[:-1] == [tuple(row) for row in ours[names][1:].tolist()]
    assert rows[-1] == rows[-2]
    untabled = simulate_fmu(str(fmu), stop_time=OMS_STOP_S, output_interval=STEP_S,
                            start_values={"block_velocity": 0.1}, output=names)
    assert np.max(np.abs(untabled["hook_load"] - ours["hook_load"])) > 1.0
    assert np.ptp([row[0] for row in rows]) > 1.0
