"""What the field plots mark and how they scale: a joint or stand pulled in two goes is found
(F-4_stands' pull 8 finishes the stand that pull 7, left out for pumping, began), single joints
pulled one after another are not, and one pull's wide band does not set the error axis."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from hookload.field.forecast_outputs import error_axis_limit
from hookload.field.outputs import split_pulls
from hookload.field.pulls import all_pulls
from hookload.field.trip import load_trip

TRIPS = Path(__file__).resolve().parents[1] / "scenarios" / "trips"


def test_a_stand_pulled_in_two_goes_is_marked_and_joints_pulled_one_by_one_are_not():
    stands, _ = all_pulls(load_trip(TRIPS / "F-4_stands.toml", []))
    assert split_pulls(stands) == {8: 7}
    joints, _ = all_pulls(load_trip(TRIPS / "F-4.toml", []))
    assert len(joints) == 41 and split_pulls(joints) == {}


def test_one_wide_band_does_not_stretch_the_error_axis():
    errors = np.array([-100.0, 5.0, -8.0, 12.0, 3.0])
    bands = np.array([184.0, 25.0, 24.0, 26.0, 25.0])
    assert error_axis_limit(errors, bands) == 1.15 * 100.0
    assert error_axis_limit(errors[1:], bands) == 1.15 * 26.0
    assert error_axis_limit(errors, np.full(5, 30.0)) == 1.15 * 100.0


def test_a_window_that_lowers_and_pulls_draws_each_branch_apart_and_a_long_title_whole(tmp_path, monkeypatch):
    """F-4_wash lowers twice and pulls once: the forecast plot draws the lowering forecast and the
    pulling one as lines of their own (one line through both would join the slack-off and the
    pick-up loads), the pulling stroke's band as a bar, and its long title on two lines."""
    from hookload.field import forecast_outputs
    from hookload.field.forecast import one_pull_ahead, prepared

    drawn = {}
    monkeypatch.setattr(forecast_outputs, "_save", lambda figure, path: drawn.setdefault("figure", figure) and path)
    trip = load_trip(TRIPS / "F-4_wash.toml")
    data = prepared(trip)
    forecasts = one_pull_ahead(data, [])
    forecast_outputs.plot_forecast(forecasts, trip.title, tmp_path / "forecast.png")
    loads = drawn["figure"].axes[0]
    lines = {line.get_label(): line for line in loads.get_lines()}
    lowering, pulling = lines["forecast, lowering"], lines["forecast, pulling"]
    assert len(lowering.get_xdata()) == 2 and len(pulling.get_xdata()) == 1
    assert max(lowering.get_xdata()) < min(pulling.get_xdata()) - 100.0   # slack-off below pick-up
    assert "\n" in drawn["figure"]._suptitle.get_text() and len(trip.title) > 110
