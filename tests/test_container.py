"""``hookload export-fmu``: a scenario's whole system as one FMU (fmpy's container FMU), checked
with fmpy's validator and against our master on the same fixed step."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from hookload.cli import main
from hookload.cosim import master
from hookload.cosim.container import export_container
from hookload.scenarios.loading import parse
from hookload.scenarios.resolving import resolve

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
    assert description.coSimulation.modelIdentifier == "container_fmu"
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
