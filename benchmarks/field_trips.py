"""Speed and accuracy of the real-trip commands on the Volve trips: reading, segmentation,
calibration and replay, each with its wall time and its ratio to the time of one steady
sliding evaluation of the trip's pulls measured in the same run (the unit of work a
calibration repeats), and the replay's real-time factor (logged time of the pulls / wall time).

Usage (from the repository root):

    python benchmarks/field_trips.py

This is a benchmark, not a test: it prints numbers and asserts nothing.
"""
from __future__ import annotations

import time
from pathlib import Path

from hookload.field.calibration import calibrate
from hookload.field.forecast import prepare
from hookload.field.outputs import summary
from hookload.field.pulls import find_pulls
from hookload.field.replay import replay
from hookload.field.trip import load_trip

ROOT = Path(__file__).resolve().parents[1]


def _timed(function, *args):
    started = time.perf_counter()
    value = function(*args)
    return value, time.perf_counter() - started


def main() -> None:
    for path in sorted((ROOT / "scenarios" / "trips").glob("*.toml")):
        trip, read_s = _timed(load_trip, path)
        (pulls, slips), segment_s = _timed(find_pulls, trip)
        _, evaluation_s = _timed(prepare, trip, pulls, slips)   # every pull's steady load at the file's values
        used = pulls[:trip.calibration_pulls] if trip.calibration_pulls else pulls
        fit, calibrate_s = _timed(calibrate, trip, used, trip.calibrate)
        result, replay_s = _timed(replay, fit.trip, pulls, slips)
        logged = sum(p.end_time_s - p.start_time_s for p in pulls)
        facts = summary(result)
        print(f"{trip.name}: {len(pulls)} pulls, {trip.log.time_s.size} log samples")
        print(f"  read {read_s:.2f} s, pulls found in {segment_s:.3f} s")
        print(f"  one steady evaluation of every pull (the baseline): {evaluation_s:.2f} s")
        print(f"  calibrate {', '.join(trip.calibrate)} on {len(used)} pulls: {calibrate_s:.2f} s = "
              f"{calibrate_s / evaluation_s:.1f} evaluations ({fit.iterations} iterations)")
        print(f"  replay: {replay_s:.2f} s = {replay_s / evaluation_s:.1f} evaluations; {logged:.0f} s of pulls at "
              f"{logged / replay_s:.0f}x real time")
        print(f"  steady pulling load error RMS {facts['rms_error_kN']:.1f} kN ({facts['rms_error_percent']:.2f} %); "
              f"TRIPEXPHKLD on the same pulls: {facts['expected_hook_load']['rms_error_kN']:.1f} kN")


if __name__ == "__main__":
    main()
