"""``hookload export-fmu``: a scenario's whole system as one FMU (fmpy's container FMU), checked
with fmpy's validator and against our master on the same fixed step."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from hookload.cli import main
from hookload.cosim import master
from hookload.cosim.container import export_container
from hookload.scenarios.loading import parse
from hookload.scenarios.resolving import resolve
from conftest import FmuInstance

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = {"dry": ROOT / "scenarios" / "test01_20Hz.toml",
             "circulating": ROOT / "scenarios" / "test04_20Hz_circ.toml"}
STOP_S = 3.0
SHORT = [f"simulation.stop_time_s={STOP_S}"]
EXACT_N = 1e-3


@pytest.fixture(scope="module")
def containers(built_fmus, fmu_dir, tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("container")
    return {case: export_container(path, folder / f"{path.stem}_system.fmu", SHORT, fmu_dir)
            for case, path in SCENARIOS.items()}


def ours(case: str, built_fmus, *settings: str) -> np.ndarray:
    """Our master's Jacobi run, every step recorded, hook load (N)."""
    scenario = resolve(parse(SCENARIOS[case], [*SHORT, "simulation.scheme=jacobi", "simulation.record_interval_s=0.001",
                                               *settings]), built_fmus)
    result = master.simulate(scenario)
    assert result.failure is None, result.failure
    return result.signals["hookload.hook_load"]


def theirs(container: Path, **start_values) -> np.ndarray:
    result = simulate_fmu(str(container), stop_time=STOP_S, step_size=0.001, output_interval=0.001,
                          output=["hookload.hook_load"], start_values=start_values)
    return result["hookload.hook_load"]


def test_container_validates_and_exposes_parameters_and_outputs(containers):
    assert validate_fmu(str(containers["dry"])) == []
    description = read_model_description(str(containers["dry"]))
    variables = {v.name: v for v in description.modelVariables}
    assert variables["hookload.mu_kinetic_bha"].causality == "parameter"
    assert float(variables["hookload.mu_kinetic_bha"].start) == 0.846
    assert variables["hookload.restrictions"].type == "String"
    assert variables["hookload.hook_load"].causality == "output" and variables["hookload.hook_load"].unit == "N"
    assert "hookload.block_velocity" not in variables          # fed by the block: not the container's input
    assert description.coSimulation.modelIdentifier == "container"
    assert float(description.defaultExperiment.stepSize) == 0.001


@pytest.mark.parametrize("case", list(SCENARIOS))
def test_container_matches_our_jacobi_master(case, containers, built_fmus):
    mine, container = ours(case, built_fmus), theirs(containers[case])
    assert len(container) == len(mine) == round(STOP_S / 0.001) + 1
    difference = float(np.max(np.abs(container - mine)))
    print(f"container {case}: max |hook load difference| = {difference:.3g} N")
    assert difference <= EXACT_N


def test_a_parameter_set_on_the_container_reaches_the_hook_load(containers, built_fmus):
    changed = theirs(containers["dry"], **{"hookload.mu_kinetic_bha": 0.7, "hookload.mu_static_bha": 0.7})
    expected = ours("dry", built_fmus, "components.hookload.parameters.mu_kinetic_bha=0.7",
                    "components.hookload.parameters.mu_static_bha=0.7")
    assert float(np.max(np.abs(changed - expected))) <= EXACT_N
    assert float(np.max(np.abs(changed - theirs(containers["dry"])))) > 1.0


def test_export_fmu_command_writes_the_fmu_and_refuses_a_bad_scenario(built_fmus, fmu_dir, tmp_path, capsys):
    out = tmp_path / "system.fmu"
    assert main(["export-fmu", str(SCENARIOS["dry"]), "-o", str(out), "--stop-time", "1", "--fmu-dir", str(fmu_dir)]) == 0
    assert capsys.readouterr().out.strip() == str(out) and out.is_file()
    bad = tmp_path / "bad.toml"
    bad.write_text(f'extends = "{SCENARIOS["dry"].as_posix()}"\n[simulation]\nstep_s = -1.0\n')
    refused = tmp_path / "refused.fmu"
    assert main(["export-fmu", str(bad), "-o", str(refused), "--fmu-dir", str(fmu_dir)]) == 2
    error = capsys.readouterr().err
    assert "bad.toml" in error and "simulation.step_s" in error
    assert not refused.exists()


def test_export_fmu_native_packs_the_native_fmus_and_runs_like_our_master(built_fmus, tmp_path, capsys):
    assert main(["build", "--native", "--out", str(tmp_path)]) == 0
    out = tmp_path / "native_system.fmu"
    assert main(["export-fmu", str(SCENARIOS["circulating"]), "-o", str(out), "--stop-time", str(STOP_S),
                 "--fmu-dir", str(tmp_path), "--native"]) == 0
    assert capsys.readouterr().out.strip().endswith(str(out))
    assert validate_fmu(str(out)) == []
    difference = float(np.max(np.abs(theirs(out) - ours("circulating", built_fmus))))
    print(f"native container: max |hook load difference| = {difference:.3g} N")
    assert difference == 0.0       # the native FMUs step on the 1 ns grid, with no Python in between


@pytest.fixture(scope="module")
def native_container(native_fmu_dir, tmp_path_factory) -> Path:
    return export_container(SCENARIOS["dry"], tmp_path_factory.mktemp("native_container") / "dry.fmu", SHORT,
                            native_fmu_dir, native=True)


def _stepped(container: Path, steps, folder: Path) -> tuple[list[float], list[str]]:
    """The container's hook load after each of ``steps`` (s), taken one after the other from
    t = 0 (fmpy's low-level API), and its log."""
    description = read_model_description(str(container))
    hook = next(v.valueReference for v in description.modelVariables if v.name == "hookload.hook_load")
    instance = FmuInstance(Path(extract(str(container), unzipdir=str(folder))), description, "system")
    instance.initialize()
    loads = []
    for step in steps:
        instance.step(step)
        loads.append(instance.slave.getReal([hook])[0])
    instance.slave.terminate()
    instance.slave.freeInstance()
    return loads, [message for _, message in instance.messages]


def test_a_step_of_any_length_is_taken_as_whole_steps_and_a_short_last_one_as_the_parts_take_it(native_container,
                                                                                                 tmp_path):
    """1.5 s in one step is 1500 steps of the scenario's 1 ms; 1.4005 s is 1400 of them and then
    0.5 ms, a step of its own; a step below the parts' 1 ns grid (OMSimulator's last, 1e-11 s) or
    of 0 s changes nothing, and the steps after it are those of a run without it."""
    whole, log = _stepped(native_container, [0.001] * 1500, tmp_path / "whole")
    assert _stepped(native_container, [1.5], tmp_path / "one")[0] == whole[-1:]
    short = _stepped(native_container, [1.4005], tmp_path / "short")[0][0]
    assert _stepped(native_container, [0.001] * 1400 + [0.0005], tmp_path / "split")[0][-1] == short
    assert whole[1399] != whole[1400] and short not in (whole[1399], whole[1400])
    tiny, tiny_log = _stepped(native_container, [0.001] * 1200 + [1e-11, 0.0] + [0.001] * 300, tmp_path / "tiny")
    assert tiny[1200:1202] == [whole[1199]] * 2 and tiny[:1200] + tiny[1202:] == whole
    assert log == tiny_log == []
    assert np.ptp(whole) > 1.0


def test_a_negative_step_is_refused_with_a_message(native_container, tmp_path):
    description = read_model_description(str(native_container))
    instance = FmuInstance(Path(extract(str(native_container), unzipdir=str(tmp_path))), description, "system")
    instance.initialize()
    with pytest.raises(FMICallException):
        instance.step(-0.001)
    assert instance.errors() == ("fmi2DoStep: the communication step must be a number >= 0 s at a finite point; "
                                 "got -0.001 s at 0 s")
    instance.slave.freeInstance()
