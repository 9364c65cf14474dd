"""A later window of a known trip (``--log``): the drawworks read over the file's log and the new
one together, the file's pulls continued in the fit, and the report's cut of a trip in two."""
from __future__ import annotations

import datetime
import json
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from hookload.cli import main
from hookload.field.forecast import load_priors, one_pull_ahead, prepare, prepared, prepared_priors
from hookload.field.later_windows import later_window, split_time, split_trip
from hookload.field.pulls import find_pulls
from hookload.field.trip import load_trip

ROOT = Path(__file__).resolve().parents[1]
F7 = ROOT / "scenarios" / "trips" / "F-7.toml"
F7_LATER = ROOT / "data" / "volve" / "F-7" / "F-7_tripout_20160729T0503.csv"
SAME_PULL_N = 2e3   # N: the later window predicts the whole log's pulls within 0.6 kN (F-4) and 0.12 kN (F-7)


def _window_file(tmp_path: Path, log: str | None = None) -> Path:
    """F-7.toml with its first window alone (or ``log`` alone) as its log, no stroke tables."""
    text = F7.read_text().replace("../../data/", f"{ROOT}/data/").replace("../rigs/", f"{ROOT}/scenarios/rigs/")
    text = re.sub(r"later_windows = \[[^\]]*\]\n", "", text)
    text = re.sub(r"stroke_medians = \[[^\]]*\]\n", "", text, flags=re.S)
    if log is not None:
        text = re.sub(r'^file = "[^"]*F-7_tripout_20160729T0217.csv"', f'file = "{log}"', text, flags=re.M)
    path = tmp_path / ("F-7_first.toml" if log is None else "F-7_alone.toml")
    path.write_text(text)
    return path


def test_a_later_window_reads_the_drawworks_over_both_logs(tmp_path):
    """The travelling equipment and the sheave efficiency of a window named with --log are read
    off the empty block of the file's log and that window together: F-7's two windows so give
    what F-7.toml (both windows in one file) gives, not what the later window gives alone."""
    first = _window_file(tmp_path)
    later = load_trip(first, log_file=F7_LATER)
    whole, alone = load_trip(F7), load_trip(_window_file(tmp_path, str(F7_LATER)))
    assert later.log.time_s.size == alone.log.time_s.size   # the window's own samples are what is replayed
    assert (later.travelling_weight, later.sheave_efficiency) == (whole.travelling_weight, whole.sheave_efficiency)
    assert abs(alone.sheave_efficiency - whole.sheave_efficiency) > 1e-4
    prior, = load_priors(later)   # the file's own log, with the same drawworks
    assert (prior.travelling_weight, prior.sheave_efficiency) == (whole.travelling_weight, whole.sheave_efficiency)


def test_a_later_window_continues_the_files_pulls(tmp_path, capsys):
    """Forecast one pull ahead, a later window's first pull is fitted on the file's 15 pulls and
    its band is as narrow as those give (before: the file's fit as another trip's prior, widened
    by 0.1 in friction, a band of +/- 133 kN on F-4); the command says so."""
    later = load_trip(_window_file(tmp_path), log_file=F7_LATER)
    forecasts = one_pull_ahead(prepared(later), prepared_priors(later))
    assert [f.fit.pulls_used for f in forecasts] == list(range(15, 20))
    assert forecasts[0].sigma_N < 10e3
    assert main(["forecast", str(_window_file(tmp_path)), "--log", str(F7_LATER), "--out", str(tmp_path / "out"),
                 "--no-progress"]) == 0
    assert "continues the trip file's own log (15 pulls before this log begins" in capsys.readouterr().out


def test_a_log_that_begins_inside_the_files_own_continues_the_pulls_before_it(tmp_path):
    """F-7.toml holds both windows; given its later window alone with --log, the 15 pulls of the
    file's log before that window begins are continued (before: none, as the file's log ends after
    the new one begins), and the later window's pulls are forecast as the whole log forecasts them
    (`hookload forecast` of them: 0.80 % off the log before, 0.62 % now)."""
    later = load_trip(F7, log_file=F7_LATER)
    prior, = load_priors(later)
    assert len(find_pulls(prior)[0]) == 15
    assert prior.log.start + datetime.timedelta(seconds=float(prior.log.time_s[-1])) < later.log.start
    forecasts = one_pull_ahead(prepared(later), prepared_priors(later))
    assert [f.fit.pulls_used for f in forecasts] == list(range(15, 20))
    whole = one_pull_ahead(prepared(load_trip(F7)), prepared_priors(load_trip(F7)))[15:]
    assert np.allclose([f.predicted_N for f in forecasts], [f.predicted_N for f in whole], rtol=0.0, atol=SAME_PULL_N)
    assert load_priors(load_trip(_window_file(tmp_path, str(F7_LATER)), log_file=F7_LATER)) == []   # nothing before


@pytest.mark.parametrize("name", ["F-4", "F-7"])
def test_a_trip_cut_in_two_forecasts_its_later_part_as_its_whole_log_does(name):
    """The report's cut (:mod:`later_windows`): F-4's single window in the middle of its 41 pulls,
    F-7 at its second window; the later part's pulls, continued from the earlier part, are
    predicted as the whole log predicts them.  On F-4 the earlier part taken as another trip's prior
    (a file of its own) misses that by far more: the check can fail (F-7's friction in its near-
    vertical hole moves its loads too little to tell the two apart)."""
    trip = load_trip(ROOT / "scenarios" / "trips" / f"{name}.toml")
    data = prepared(trip)
    within = one_pull_ahead(data, [])
    window = later_window(data, [], within)
    assert window is not None and window.earlier_pulls + len(window.forecasts) == len(data.pulls)
    gap = np.array([f.predicted_N - w.predicted_N for f, w in zip(window.forecasts, window.within)])
    print(f"{name}: later window minus whole log, largest {np.abs(gap).max() / 1e3:.2f} kN")
    assert np.abs(gap).max() < SAME_PULL_N
    if name != "F-4":
        return
    earlier, later = split_trip(trip, split_time(trip, data.pulls))
    other = replace(earlier, path=earlier.path.with_name("another_trip.toml"))
    apart = one_pull_ahead(prepare(later, *find_pulls(later)), [prepare(other, *find_pulls(other))])
    gap = np.array([f.predicted_N - w.predicted_N for f, w in zip(apart, window.within)])
    assert np.abs(gap).max() > 5 * SAME_PULL_N


def test_a_later_windows_flags_are_measured_from_its_first_pull():
    """A later window's first pulls are forecast from the earlier window's, so its injections and
    false alarms count from its first pull; a trip's own from its FIRST_SCORED_PULL-th."""
    from types import SimpleNamespace

    from hookload.field.forecast import FIRST_SCORED_PULL
    from hookload.field.injections import random_injections

    forecasts = [SimpleNamespace(compared=SimpleNamespace(measured_steady=np.zeros(4))) for _ in range(FIRST_SCORED_PULL)]
    own = random_injections(forecasts, 100e3, 2, 50, seed=3)
    later = random_injections(forecasts, 100e3, 2, 50, seed=3, first=1)
    assert {i.index for i in own} == {FIRST_SCORED_PULL - 1}
    assert min(i.index for i in later) < FIRST_SCORED_PULL - 1


def test_calibrate_continues_the_files_own_log_as_the_forecast_does(tmp_path, capsys):
    """``hookload calibrate`` on a later window named with --log fits the strokes of the file's own
    log too, every value shared, as the forecast does: F-4_stands' first window (a copy without its
    later windows) continued by its 08:12 window fits what one file holding both windows fits, to
    rounding; the 08:12 window's one pull fitted without the earlier five gives other values."""
    trips = ROOT / "scenarios" / "trips"
    text = (trips / "F-4_stands.toml").read_text().replace("../../data/", f"{ROOT}/data/")
    text = text.replace("../rigs/", f"{ROOT}/scenarios/rigs/").replace('"F-4', f'"{trips}/F-4')
    first = tmp_path / "F-4_stands_first.toml"
    first.write_text(re.sub(r"later_windows = \[[^\]]*\]\n", "", text))
    later = ROOT / "data" / "volve" / "F-4" / "F-4_tripout_20161005T0812.csv"
    both = f'log.later_windows=["{later}"]'

    def fitted(*arguments: str) -> dict:
        out = tmp_path / str(len(list(tmp_path.iterdir())))
        assert main(["calibrate", *arguments, "--out", str(out), "--no-progress"]) == 0
        return json.loads((out / "calibration.json").read_text())

    continued = fitted(str(first), "--log", str(later))
    assert "continues the trip file's own log: 5 strokes before this log begins" in capsys.readouterr().out
    whole = fitted(str(trips / "F-4_stands.toml"), "--set", both)
    assert (continued["earlier_window_strokes"], continued["pulls"], whole["pulls"]) == (5, [1], [1, 2, 3, 4, 5, 6])
    for name, value in whole["fitted"].items():
        assert continued["fitted"][name]["value"] == pytest.approx(value["value"], rel=1e-9)
        assert continued["fitted"][name]["standard_error"] == pytest.approx(value["standard_error"], rel=1e-9)
    alone = first.with_name("F-4_stands_alone.toml")
    alone.write_text(first.read_text().replace("F-4_tripout_20161005T0655.csv", later.name))
    lone = fitted(str(alone))
    assert lone["earlier_window_strokes"] == 0
    error = whole["fitted"]["cased_hole"]["standard_error"]
    assert abs(lone["fitted"]["cased_hole"]["value"] - whole["fitted"]["cased_hole"]["value"]) > error


def test_a_later_window_is_scored_against_its_own_stroke_table(tmp_path, capsys):
    """--log takes the file's stroke tables away with its log; --set log.stroke_medians names the
    new window's own (relative to the working folder), and the forecast is scored against it."""
    table = F7_LATER.with_suffix(".json")
    out = tmp_path / "out"
    assert main(["forecast", str(_window_file(tmp_path)), "--log", str(F7_LATER), "--set",
                 f'log.stroke_medians=["{table}"]', "--out", str(out), "--no-progress"]) == 0
    scored = json.loads((out / "forecast.json").read_text())["stroke_medians"]["all_pulls"]
    assert scored["strokes"] == 5 and 0.0 < scored["rms_percent"] < 2.0
    assert "against the data's stroke medians: 5 strokes" in capsys.readouterr().out
    assert main(["forecast", str(_window_file(tmp_path)), "--log", str(F7_LATER), "--out", str(tmp_path / "bare"),
                 "--no-progress"]) == 0
    assert "stroke_medians" not in json.loads((tmp_path / "bare" / "forecast.json").read_text())
