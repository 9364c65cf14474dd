"""Speed and accuracy of the forecasts on the Volve trips: one pull ahead on every trip, with
its wall time as a ratio to one calibration of the same trip measured in the same run (the
work a forecaster repeats once a pull), and the scores the targets of the field report judge
(one pull ahead from the sixth pull on, the flags on injected overpulls).

Usage (from the repository root):

    python benchmarks/field_forecast.py

This is a benchmark, not a test: it prints numbers and asserts nothing.
"""
from __future__ import annotations

import time
from pathlib import Path

from hookload.field.calibration import calibrate
from hookload.field.forecast import FIRST_SCORED_PULL, load_priors, one_pull_ahead, prepare
from hookload.field.injections import flag_score
from hookload.field.pulls import find_pulls
from hookload.field.scoring import score
from hookload.field.trip import load_trip

ROOT = Path(__file__).resolve().parents[1]


def _timed(function, *args):
    started = time.perf_counter()
    value = function(*args)
    return value, time.perf_counter() - started


def main() -> None:
    for path in sorted((ROOT / "scenarios" / "trips").glob("*.toml")):
        trip = load_trip(path)
        pulls, slips = find_pulls(trip)
        _, calibrate_s = _timed(calibrate, trip, pulls[:trip.calibration_pulls or len(pulls)], trip.calibrate)
        priors = [prepare(prior, *find_pulls(prior)) for prior in load_priors(trip)]
        data, prepare_s = _timed(prepare, trip, pulls, slips)
        forecasts, forecast_s = _timed(one_pull_ahead, data, priors)
        later = score([f.compared for f in forecasts[FIRST_SCORED_PULL - 1:]])
        flags = flag_score(trip, forecasts)
        print(f"{trip.name}: {len(pulls)} pulls, {len(priors)} prior trip(s)")
        print(f"  one calibration (the baseline): {calibrate_s:.2f} s; samples compared in {prepare_s:.2f} s; one pull "
              f"ahead on every pull {forecast_s:.2f} s = {forecast_s / calibrate_s:.1f} calibrations")
        print(f"  from pull {FIRST_SCORED_PULL}: steady RMS {later.steady_rms_percent:.2f} % over {later.pulls} pulls, "
              f"every moving sample {later.moving_rms_percent:.2f} %")
        print("  flags: " + ", ".join(f"{size / 1e3:.0f} kN found {percent:.0f} %"
                                      for size, percent in flags.detected_percent.items())
              + f"; {flags.false_alarms_per_100:.1f} false alarms per 100 pulls")


if __name__ == "__main__":
    main()
