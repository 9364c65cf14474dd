"""The outputs of runs: the batch page shows each scenario's latest result, and the plot shows
both the simulated trace and its references."""
from __future__ import annotations

import re
import textwrap
from pathlib import Path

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
