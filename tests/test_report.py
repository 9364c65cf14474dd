"""The outputs of runs: the batch page shows each scenario's latest result, and the plot shows
both the simulated trace and its references."""
from __future__ import annotations

import re
import textwrap
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from hookload.cli import main
from hookload.scenarios import report
from hookload.scenarios.loading import parse
from hookload.scenarios.references import ReferenceTrace
from hookload.scenarios.resolving import resolve

ROOT = Path(__file__).resolve().parents[1]
CASE = f"""
    extends = "{ROOT / 'scenarios' / 'common' / 'lab_rig.toml'}"
    [simulation]
    stop_time_s = 0.5
    [components.block.parameters]
    motor_frequency = 20.0
    acceleration = 0.0706
    start_time = 0.2
    [references.regression]
    file = "refs/case.csv"
    [[checks]]
    name = "block at rest before the pull"
    kind = "window_mean"
    signal = "block.block_velocity"
    value = VALUE
    window = [0.0, 0.15]
    tolerance = 1e-9
"""


def _statuses(page: Path) -> dict[str, str]:
    return dict(re.findall(r"<tr class='(?:\w+)'><td><a href='([^/]+)/summary.json'>[^<]*</a></td><td>(\w+)</td>",
                           page.read_text()))


def test_page_shows_the_latest_run_of_each_scenario(built_fmus, tmp_path):
    fmu_dir = str(built_fmus["HookLoad"].parent)
    out = tmp_path / "results"
    for name in ("case", "other"):
        (tmp_path / f"{name}.toml").write_text(textwrap.dedent(CASE.replace("VALUE", "0.0")))
    assert main(["batch", str(tmp_path / "case.toml"), str(tmp_path / "other.toml"), "--out", str(out),
                 "--fmu-dir", fmu_dir, "--jobs", "1", "--no-progress"]) == 0
    assert _statuses(out / report.PAGE_FILE) == {"case": "pass", "other": "pass"}
    (tmp_path / "case.toml").write_text(textwrap.dedent(CASE.replace("VALUE", "0.1")))
    assert main(["run", str(tmp_path / "case.toml"), "--out", str(out), "--fmu-dir", fmu_dir, "--no-progress"]) == 1
    assert _statuses(out / report.PAGE_FILE) == {"case": "fail", "other": "pass"}
    assert "block at rest before the pull: 0 m/s vs 0.1 m/s" in (out / report.PAGE_FILE).read_text()


def test_plot_labels_each_reference_once_and_draws_the_simulation_on_top(built_fmus, tmp_path):
    (tmp_path / "case.toml").write_text(textwrap.dedent(CASE.replace("VALUE", "0.0")))
    scenario = resolve(parse(tmp_path / "case.toml"), built_fmus)
    time = np.linspace(0.0, 1.0, 11)
    signals = {"hookload.hook_load": 100.0 + time, "hookload.string_travel": time}
    references = {"regression": ReferenceTrace("regression", "regression", time, dict(signals), "file"),
                  "thesis": ReferenceTrace("thesis", "thesis_model", time, dict(signals), "model"),
                  "lab": ReferenceTrace("lab", "trace", time, dict(signals), "measured")}
    figure = report.plot_figure(scenario, time, signals, references, "pass")
    lines = {line.get_label(): line for line in figure.axes[0].lines}
    assert sorted(lines) == ["hook load (simulated)", "hook load: lab (trace)", "hook load: regression reference",
                             "hook load: thesis model"]
    simulated = lines.pop("hook load (simulated)")
    assert all(simulated.get_zorder() > line.get_zorder() for line in lines.values())
    assert lines["hook load: regression reference"].get_linewidth() > simulated.get_linewidth()


def _run_case(out: Path, tmp_path: Path, fmu_dir: str, *extra: str) -> int:
    return main(["run", str(tmp_path / "case.toml"), "--out", str(out), "--fmu-dir", fmu_dir, "--no-progress",
                 *extra])


def test_an_interrupted_run_leaves_the_older_result_folder_whole(built_fmus, tmp_path, monkeypatch, capsys):
    fmu_dir = str(built_fmus["HookLoad"].parent)
    out = tmp_path / "results"
    (tmp_path / "case.toml").write_text(textwrap.dedent(CASE.replace("VALUE", "0.0")))
    assert _run_case(out, tmp_path, fmu_dir) == 0
    before = {path.name: path.read_bytes() for path in (out / "case").iterdir()}
    assert set(before) == {report.TRACE_FILE, report.PLOT_FILE, report.SUMMARY_FILE}

    def interrupted(*_arguments):
        raise KeyboardInterrupt

    monkeypatch.setattr(report, "write_plot", interrupted)
    assert _run_case(out, tmp_path, fmu_dir, "--stop-time", "0.4") == 130
    assert {path.name: path.read_bytes() for path in (out / "case").iterdir()} == before
    assert "is as it was before" in capsys.readouterr().err
    assert sorted(path.name for path in out.iterdir()) == [".hookload.lock", "case", report.PAGE_FILE]


def test_a_run_replaces_its_older_result_folder_whole(built_fmus, tmp_path):
    fmu_dir = str(built_fmus["HookLoad"].parent)
    out = tmp_path / "results"
    (tmp_path / "case.toml").write_text(textwrap.dedent(CASE.replace("VALUE", "0.0")))
    (out / "case").mkdir(parents=True)
    (out / "case" / "left_over.txt").write_text("from an older version")
    assert _run_case(out, tmp_path, fmu_dir, "--stop-time", "0.4") == 0
    assert sorted(path.name for path in (out / "case").iterdir()) == sorted(
        [report.TRACE_FILE, report.PLOT_FILE, report.SUMMARY_FILE])
    assert not [path for path in out.iterdir() if path.name.startswith(".") and path.is_dir()]


def test_the_page_leaves_out_folders_not_moved_into_place(tmp_path):
    out = tmp_path / "results"
    half = out / ".case.x1y2.part"
    half.mkdir(parents=True)
    (half / report.SUMMARY_FILE).write_text('{"scenario": "case", "status": "pass", "checks": []}')
    assert report.page_rows(out) == []


def test_a_second_batch_into_a_locked_folder_is_refused(built_fmus, tmp_path, capsys):
    import fcntl

    fmu_dir = str(built_fmus["HookLoad"].parent)
    out = tmp_path / "results"
    out.mkdir()
    (tmp_path / "case.toml").write_text(textwrap.dedent(CASE.replace("VALUE", "0.0")))
    with (out / ".hookload.lock").open("w") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        held.write("4242\n")
        held.flush()
        for command in ("batch", "run"):
            assert main([command, str(tmp_path / "case.toml"), "--out", str(out), "--fmu-dir", fmu_dir,
                         "--no-progress"]) == 2
            error = capsys.readouterr().err
            assert error.count("\n") == 1
            assert f"--out {out}: another hookload run or batch is writing into this folder (held by process " \
                   "4242)" in error
        assert sorted(path.name for path in out.iterdir()) == [".hookload.lock"]
    assert main(["batch", str(tmp_path / "case.toml"), "--out", str(out), "--fmu-dir", fmu_dir, "--jobs", "1",
                 "--no-progress"]) == 0


def test_folders_left_by_a_killed_run_are_removed_by_the_next_one(built_fmus, tmp_path):
    fmu_dir = str(built_fmus["HookLoad"].parent)
    out = tmp_path / "results"
    (tmp_path / "case.toml").write_text(textwrap.dedent(CASE.replace("VALUE", "0.0")))
    for name in (".case.k1ll.part", ".other.k1ll.old"):
        (out / name / "case").mkdir(parents=True)
        (out / name / "case" / report.TRACE_FILE).write_text("time_s\n0\n")
    (out / ".index.html.k1ll.part").write_text("a file of another writer")
    for command in ("run", "batch"):
        assert main([command, str(tmp_path / "case.toml"), "--out", str(out), "--fmu-dir", fmu_dir,
                     "--no-progress"]) == 0
        assert sorted(path.name for path in out.iterdir()) == [".hookload.lock", ".index.html.k1ll.part", "case",
                                                               report.PAGE_FILE]
        (out / ".case.k2ll.part").mkdir()


def test_the_trace_is_written_as_pandas_writes_it_to_nine_digits(tmp_path):
    """The trace CSV, written without pandas (a worker that writes a trace alone does not import
    it), is byte for byte what ``DataFrame.to_csv(float_format="%.9g")`` writes, unrecorded values
    (NaN) left empty; a value changed in its ninth digit is written otherwise."""
    import pandas as pd

    scenario = SimpleNamespace(column=lambda signal: signal.replace(".", "_") + "_N")
    time = np.array([0.0, 0.001, 1e-7, 123456.789012])
    signals = {"hookload.hook_load": np.array([-0.0, np.nan, 1.23456789012e-5, 9.87654321e21]),
               "block.force": np.array([1.0, 2.5, np.inf, -3.0])}
    written = report.write_trace(tmp_path / "trace.csv", scenario, time, signals)
    columns = {"time_s": time, **{scenario.column(name): values for name, values in signals.items()}}
    pd.DataFrame(columns).to_csv(tmp_path / "pandas.csv", index=False, float_format="%.9g", lineterminator="\n")
    assert written.read_bytes() == (tmp_path / "pandas.csv").read_bytes()
    signals["block.force"][1] = 2.50000001
    assert report.write_trace(tmp_path / "moved.csv", scenario, time, signals).read_bytes() != written.read_bytes()
