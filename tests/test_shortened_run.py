"""A run shortened with --stop-time judges what it can: the checks whose window it cut are "not
judged (shortened run)" in the console, summary.json and the results page, and decide nothing;
the checks it can judge still decide, and a run that fails one of them still fails."""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from hookload.cli import main
from hookload.scenarios.checks import FAIL, NOT_JUDGED, PASS, evaluate_all, verdict, window_is_whole, worst
from hookload.scenarios.references import ReferenceTrace

TEST_01 = Path(__file__).resolve().parents[1] / "scenarios" / "test01_20Hz.toml"
TIME = np.arange(0.0, 10.0 + 1e-9, 0.01)
SIGNALS = {"hl.hook_load": 140.0 + np.sin(TIME), "hl.string_travel": 0.12 * TIME}


@dataclass
class _Scenario:
    """The little of a scenario that evaluate_all reads."""

    checks: list
    stop_time: float = 10.0
    written_stop_time: float = 45.0
    recorded: tuple = ("hl.hook_load", "hl.string_travel")

    @property
    def shortened(self) -> bool:
        return self.stop_time < self.written_stop_time

    def unit(self, signal: str) -> str:
        return "N" if signal == "hl.hook_load" else "m"


def _check(kind: str, **extra) -> dict:
    return {"name": f"{kind} {extra}", "kind": kind, "signal": "hl.hook_load", "tolerance": 0.01, **extra}


def test_a_window_is_whole_when_the_run_has_passed_it():
    travel = {"hl.string_travel": SIGNALS["hl.string_travel"]}          # 0 to 1.2 m
    assert window_is_whole({"window": [2.0, 9.0]}, travel, 10.0)
    assert not window_is_whole({"window": [5.0, 40.0]}, travel, 10.0)
    assert not window_is_whole({}, travel, 10.0)                         # the whole run
    by_travel = {"window_signal": "hl.string_travel"}
    assert window_is_whole({**by_travel, "window": [0.5, 1.0]}, travel, 10.0)
    assert not window_is_whole({**by_travel, "window": [0.78, 1.28]}, travel, 10.0)   # still inside
    assert not window_is_whole({**by_travel, "window": [2.13, 2.63]}, travel, 10.0)   # not reached


def test_checks_a_shortened_run_cut_are_not_judged_and_decide_nothing():
    reference = ReferenceTrace("ref", "regression", TIME, dict(SIGNALS), "test")
    cut = [_check("window_mean", value=0.0, window=[5.0, 40.0]), _check("peak_time", value=0.0),
           _check("peak_position", value=0.0, position="hl.string_travel",
                  window_signal="hl.string_travel", window=[0.78, 1.28])]
    judged = [_check("rms_error", reference="ref"), _check("window_mean", value=140.0, window=[0.0, 6.2832])]
    results = evaluate_all(_Scenario(cut + judged), TIME, SIGNALS, {"ref": reference})
    assert [r.status for r in results] == [NOT_JUDGED] * 3 + [PASS, PASS]
    assert all("not judged (shortened run)" in r.line() and "45 s" in r.line() for r in results[:3])
    assert verdict(results) == PASS and worst(results) in results[3:]
    full_length = evaluate_all(_Scenario(cut + judged, written_stop_time=10.0), TIME, SIGNALS, {"ref": reference})
    assert [r.status for r in full_length] == [FAIL] * 3 + [PASS, PASS], "a run of full length judges every check"
    failing = evaluate_all(_Scenario(cut + [_check("rms_error", reference="ref")]), TIME,
                           {**SIGNALS, "hl.hook_load": SIGNALS["hl.hook_load"] + 1.0}, {"ref": reference})
    assert verdict(failing) == FAIL, "a judged check that fails still fails a shortened run"


@pytest.mark.parametrize("perturbed", [False, True])
def test_hookload_run_stop_time_reports_what_it_did_not_judge(built_fmus, tmp_path, capsys, perturbed):
    extra = ["--set", "components.hookload.parameters.mu_kinetic_bha=0.8"] if perturbed else []
    status = main(["run", str(TEST_01), "--stop-time", "3", "--out", str(tmp_path), "--no-progress",
                   "--fmu-dir", str(built_fmus["HookLoad"].parent), *extra])
    console = capsys.readouterr().out
    summary = json.loads((tmp_path / "test01_20Hz" / "summary.json").read_text())
    statuses = {check["name"]: check["status"] for check in summary["checks"]}
    assert statuses["time of the highest hook load"] == NOT_JUDGED
    assert "time of the highest hook load" in summary["not_judged"]
    assert "time of the highest hook load: not judged (shortened run)" in console
    assert "not judged (shortened run)" in (tmp_path / "index.html").read_text()
    if perturbed:
        assert status == 1 and summary["status"] == FAIL and statuses["hook load RMS error"] == FAIL
    else:
        assert status == 0 and summary["status"] == PASS and statuses["hook load RMS error"] == PASS
        assert "checks not judged (shortened run)" in console.splitlines()[-1]
