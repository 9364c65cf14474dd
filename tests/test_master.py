"""The fixed-step master, the outputs of a run, references and the batch, on short runs."""
from __future__ import annotations

import argparse
import json
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from pythonfmu import FmuBuilder

from hookload import atomic
from hookload.cli import run
from hookload.cosim import master
from hookload.scenarios.loading import parse
from hookload.scenarios.references import ReferenceUnavailable, load
from hookload.scenarios.resolving import resolve

ROOT = Path(__file__).resolve().parents[1]
TEST_01 = ROOT / "scenarios" / "test01_20Hz.toml"
TEST_04 = ROOT / "scenarios" / "test04_20Hz_circ.toml"


def cli(*arguments) -> int:
    parser = argparse.ArgumentParser(prog="hookload")
    run.register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args([str(a) for a in arguments])
    return args.run(args)


@pytest.fixture(scope="module")
def fault_fmu(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("fault")
    return Path(FmuBuilder.build_FMU(ROOT / "tests" / "fmus" / "fault_injector.py", dest=folder))


def scenario_file(folder: Path, text: str, name: str = "case.toml") -> Path:
    path = folder / name
    path.write_text(textwrap.dedent(text))
    return path


LAB = f"""
    extends = "{TEST_01.parent / 'common' / 'lab_rig.toml'}"
    [simulation]
    stop_time_s = 2.0
    [components.block.parameters]
    motor_frequency = 20.0
    acceleration = 0.0706
    start_time = 0.2
    [references.regression]
    file = "refs/lab.csv"
"""


def test_components_step_after_their_sources(built_fmus, tmp_path):
    text = LAB.replace("[simulation]", "[components.hookload]\nmodel = 'HookLoad'\n[simulation]")
    scenario = resolve(parse(scenario_file(tmp_path, text)), built_fmus)
    assert master.dependency_order(scenario) == ["block", "pump", "hookload"]
    assert list(scenario.components)[0] == "hookload"


def test_short_run_records_every_interval(built_fmus):
    scenario = resolve(parse(TEST_01, ["simulation.stop_time_s=0.5"]), built_fmus)
    result = master.simulate(scenario)
    assert result.failure is None and result.steps_done == 500
    assert np.allclose(result.time, np.arange(0.0, 0.501, 0.01))
    assert np.all(np.isfinite(result.signals["hookload.hook_load"]))
    assert result.signals["block.block_position"][-1] == 0.0  # the pull starts at 1 s
    assert result.timings.do_step_total_s > 0 and result.timings.overhead_ratio >= 1.0


def test_gauss_seidel_and_jacobi_agree_closely(built_fmus):
    overrides = ["simulation.stop_time_s=3.0"]
    seidel = master.simulate(resolve(parse(TEST_04, overrides), built_fmus))
    jacobi = master.simulate(resolve(parse(TEST_04, [*overrides, "simulation.scheme='jacobi'"]), built_fmus))
    difference = seidel.signals["hookload.hook_load"] - jacobi.signals["hookload.hook_load"]
    assert np.sqrt(np.mean(difference ** 2)) < 1.0
    assert seidel.signals["hookload.string_travel"][-1] == pytest.approx(
        jacobi.signals["hookload.string_travel"][-1], abs=1e-3)


FAULTY = """
    [simulation]
    stop_time_s = 0.2
    step_s = 0.01
    [components.hookload]
    model = "HookLoad"
    [components.fault]
    fmu = "{fmu}"
    parameters = {{ fail_time = 0.05, mode = {mode} }}
    [[connections]]
    from = "fault.clock"
    to = "hookload.block_position"
    [record]
    variables = ["hookload.hook_load", "fault.clock"]
    [plot]
    load = "hookload.hook_load"
"""


def test_failing_component_is_reported_and_everything_is_freed(built_fmus, fault_fmu, tmp_path):
    path = scenario_file(tmp_path, FAULTY.format(fmu=fault_fmu, mode=1))
    scenario = resolve(parse(path), built_fmus)
    result = master.simulate(scenario)
    failure = result.failure
    assert failure is not None and failure.component == "fault" and failure.call == "fmi2DoStep"
    assert failure.time_s == pytest.approx(0.05)
    assert "injected failure at t = 0.060 s" in str(failure)
    assert result.time.size == 6 and result.signals["fault.clock"][-1] == pytest.approx(0.05)
    again = master.simulate(resolve(parse(TEST_01, ["simulation.stop_time_s=0.1"]), built_fmus))
    assert again.failure is None
    out = tmp_path / "results"
    assert cli("run", path, "--out", out, "--fmu-dir", built_fmus["HookLoad"].parent, "--no-progress") == 1
    summary = json.loads((out / "case" / "summary.json").read_text())
    assert summary["status"] == "error" and summary["error"]["time_s"] == pytest.approx(0.05)
    assert "injected failure" in summary["error"]["message"]


def test_a_component_that_asks_to_stop_ends_the_run_without_failing(built_fmus, fault_fmu, tmp_path, capsys):
    path = scenario_file(tmp_path, FAULTY.format(fmu=fault_fmu, mode=3))
    result = master.simulate(resolve(parse(path), built_fmus))
    assert result.failure is None
    assert result.stopped == master.StopRequest("fault", pytest.approx(0.05))
    assert result.time.size == 6 and result.steps_done == 5
    out = tmp_path / "results"
    cli("run", path, "--out", out, "--fmu-dir", built_fmus["HookLoad"].parent, "--no-progress")
    assert "stopped: component 'fault' asked to stop at t = 0.05 s" in capsys.readouterr().out
    summary = json.loads((out / "case" / "summary.json").read_text())
    assert summary["status"] != "error" and summary["error"] is None
    assert summary["stopped"]["component"] == "fault" and summary["stopped"]["time_s"] == pytest.approx(0.05)


def test_a_bad_parameter_reaches_the_user_in_the_fmus_own_words(built_fmus, tmp_path, capsys):
    out = tmp_path / "results"
    arguments = ("--stop-time", "0.1", "--set", "components.hookload.parameters.mu_static_bha=0.1",
                 "--out", out, "--fmu-dir", built_fmus["HookLoad"].parent, "--no-progress")
    assert cli("run", TEST_01, *arguments) == 1
    said = capsys.readouterr()
    assert "parameter 'mu_static_bha' = 0.1: accepted >= mu_kinetic_bha = 0.846" in said.err
    assert "Fatal" not in said.err and "unknown error" not in said.err
    summary = json.loads((out / "test01_20Hz" / "summary.json").read_text())
    assert not any("Fatal" in line for line in summary["fmu_logs"]["hookload"])
    assert cli("batch", TEST_01, *arguments) == 1
    (row,) = [line for line in capsys.readouterr().out.splitlines() if line.startswith("test01_20Hz ")]
    assert "hookload: HookLoad 'hookload': parameter 'mu_static_bha' = 0.1: accepted" in row


def test_run_writes_trace_summary_and_plot(built_fmus, tmp_path):
    out = tmp_path / "results"
    text = LAB + """
        [[checks]]
        name = "at rest before the pull"
        kind = "window_mean"
        signal = "block.block_velocity"
        value = 0.0
        window = [0.0, 0.15]
        tolerance = 1e-9
    """
    path = scenario_file(tmp_path, text, "lab.toml")
    assert cli("run", path, "--out", out, "--fmu-dir", built_fmus["HookLoad"].parent, "--no-progress") == 0
    folder = out / "lab"
    trace = pd.read_csv(folder / "trace.csv")
    assert list(trace.columns[:3]) == ["time_s", "hook_load_N", "string_travel_m"]
    assert "string_top_velocity_m_per_s" in trace.columns and len(trace) == 201
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["status"] == "pass" and summary["settings"]["scheme"] == "gauss-seidel"
    assert summary["settings"]["order"] == ["block", "pump", "hookload"]
    assert summary["versions"]["fmpy"] and summary["versions"]["fmus"]["hookload"]["build_key"]
    assert summary["checks"][0]["measured"] == 0.0 and summary["checks"][0]["tolerance"] == 1e-9
    assert {"wall_s", "loop_s", "do_step_s", "overhead_ratio"} <= set(summary["timings"])
    assert (folder / "plot.png").read_bytes()[:4] == b"\x89PNG"
    assert not list(folder.glob("*.part"))
    failing = path.read_text().replace("value = 0.0", "value = 0.1")
    assert cli("run", scenario_file(tmp_path, failing, "lab.toml"), "--out", out, "--fmu-dir",
               built_fmus["HookLoad"].parent, "--no-progress") == 1


def test_measured_trace_with_units_in_the_header_gets_the_same_report(built_fmus, tmp_path):
    out = tmp_path / "results"
    fmu_dir = built_fmus["HookLoad"].parent
    assert cli("run", scenario_file(tmp_path, LAB, "lab.toml"), "--out", out, "--fmu-dir", fmu_dir,
               "--no-progress") == 0
    trace = pd.read_csv(out / "lab" / "trace.csv")
    measured = pd.DataFrame({"t [ms]": trace["time_s"] * 1000.0, "HKL [kN]": trace["hook_load_N"] / 1000.0,
                             "reel": trace["string_travel_m"] * 100.0})
    measured.to_csv(tmp_path / "measured.csv", index=False)
    text = LAB + """
        [references.lab]
        kind = "trace"
        file = "measured.csv"
        time_column = "t [ms]"
        columns = { "hookload.hook_load" = "HKL [kN]", "hookload.string_travel" = "reel" }
        units = { "reel" = "cm" }
        [[checks]]
        name = "hook load against the measured trace"
        kind = "rms_error"
        signal = "hookload.hook_load"
        reference = "lab"
        tolerance = 0.01
        [[checks]]
        name = "travel against the measured trace"
        kind = "max_abs_error"
        signal = "hookload.string_travel"
        reference = "lab"
        tolerance = 1e-6
    """
    path = scenario_file(tmp_path, text, "lab_measured.toml")
    assert cli("run", path, "--out", out, "--fmu-dir", fmu_dir, "--no-progress") == 0
    measured["HKL [kN]"] += 0.005
    measured.to_csv(tmp_path / "measured.csv", index=False)
    assert cli("run", path, "--out", out, "--fmu-dir", fmu_dir, "--no-progress") == 1
    checks = json.loads((out / "lab_measured" / "summary.json").read_text())["checks"]
    assert checks[0]["status"] == "fail" and checks[0]["measured"] == pytest.approx(5.0, rel=1e-3)
    assert checks[1]["status"] == "pass"


def test_reference_command_writes_a_regression_that_a_physics_change_fails(built_fmus, tmp_path):
    fmu_dir = built_fmus["HookLoad"].parent
    text = LAB + """
        [[checks]]
        name = "hook load RMS error"
        kind = "rms_error"
        signal = "hookload.hook_load"
        reference = "regression"
        tolerance = 4.0
        [[checks]]
        name = "mean hook load"
        kind = "window_mean"
        signal = "hookload.hook_load"
        reference = "regression"
        window = [1.0, 2.0]
        tolerance = 1.0
    """
    path = scenario_file(tmp_path, text, "lab.toml")
    out = tmp_path / "results"
    assert cli("run", path, "--out", out, "--fmu-dir", fmu_dir, "--no-progress") == 1
    assert cli("reference", path, "--fmu-dir", fmu_dir, "--no-progress", "--jobs", "1") == 0
    written = (tmp_path / "refs" / "lab.csv").read_text().splitlines()
    assert written[1].startswith("# made by: hookload reference")
    assert any("step 0.0005 s" in line and "hookload.max_internal_step = 0.0001" in line for line in written)
    assert next(line for line in written if not line.startswith("#")) == "time_s,hook_load_N,string_travel_m"
    assert cli("run", path, "--out", out, "--fmu-dir", fmu_dir, "--no-progress") == 0
    changed = ["--set", "components.hookload.parameters.mu_kinetic_bha=0.9"]
    assert cli("run", path, "--out", out, "--fmu-dir", fmu_dir, "--no-progress", *changed) == 1


def test_batch_survives_a_crashing_scenario(built_fmus, fault_fmu, tmp_path, capsys):
    fmu_dir = built_fmus["HookLoad"].parent
    crash = scenario_file(tmp_path, FAULTY.format(fmu=fault_fmu, mode=2), "crash.toml")
    fine = scenario_file(tmp_path, LAB.replace("stop_time_s = 2.0", "stop_time_s = 0.5"), "fine.toml")
    out = tmp_path / "results"
    assert cli("batch", crash, fine, "--out", out, "--fmu-dir", fmu_dir, "--jobs", "2", "--no-progress") == 1
    table = capsys.readouterr().out
    assert "crash" in table and "crashed (exit code 3)" in table
    assert any(line.startswith("fine ") and "| pass " in line for line in table.splitlines())
    page = (out / "index.html").read_text()
    assert "<a href='fine/plot.png'><img src='fine/plot.png'" in page and "crash" in page   # the full image a click away
    assert (out / "fine" / "summary.json").exists()


def test_thesis_model_reference_is_driven_by_the_run_at_1_hz(built_fmus):
    scenario = resolve(parse(TEST_01), built_fmus)
    time = np.arange(0.0, 45.0 + 1e-9, 0.01)
    travel = np.clip(0.12 * (time - 2.0), 0.0, 4.9)
    reference = load("thesis", scenario, time, {"hookload.string_travel": travel})
    assert reference.kind == "thesis_model"
    assert np.allclose(reference.time, np.arange(0.0, 45.5, 1.0))
    assert np.all(np.isfinite(reference.signals["hookload.hook_load"]))
    with pytest.raises(ReferenceUnavailable, match="refused"):
        load("thesis", scenario, time[:1000], {"hookload.string_travel": travel[:1000]})


def test_atomic_write_leaves_nothing_behind_on_failure(tmp_path):
    target = tmp_path / "out" / "trace.csv"

    def broken(temporary: Path) -> None:
        temporary.write_text("half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic.write_with(target, broken)
    assert not target.exists() and not list(target.parent.iterdir())
    atomic.write_text(target, "whole")
    assert target.read_text() == "whole"
