"""The fluid inside the string: a string closed below runs in empty until the pumps fill it from
the top (``[string] fills = "from_the_top"``, F-4's trip in of 2016-10-05)."""
from __future__ import annotations

import csv
import datetime
import math
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from hookload.cli import main
from hookload.field.calibration import calibrate, fitted_with
from hookload.field.pulls import find_pulls
from hookload.field.string_fill import empty_volume, missing_fluid_load, top_inner_area
from hookload.field.trip import FROM_BELOW, FROM_THE_TOP, load_trip

ROOT = Path(__file__).resolve().parents[1]
TRIPIN = ROOT / "scenarios" / "trips" / "F-4_tripin.toml"
TRIPIN_LOG = ROOT / "data" / "volve" / "F-4" / "F-4_tripin_20161005T0100.csv"
FILL_START_S, FILL_END_S = 1870.0, 2520.0   # 01:31:10-01:42:00: the pumps fill the pipe in the slips


def _trip(bit_depth, flow, fills=FROM_THE_TOP, initial=0.0):
    """A trip as :func:`empty_volume` reads it: a log at 10 s, a 5 1/2 in drill pipe on top."""
    time = 10.0 * np.arange(len(bit_depth))
    log = SimpleNamespace(time_s=time, channels={"bit_depth": np.array(bit_depth, dtype=float),
                                                 "flow_in": np.array(flow, dtype=float)})
    return SimpleNamespace(log=log, fills=fills, initial_empty_m3=initial, fluid_density=1025.0,
                           string=[SimpleNamespace(id_m=0.1213612)])


def test_the_bore_empties_as_pipe_runs_in_and_fills_as_it_is_pumped():
    """Run in 40 m: the bore of 40 m of drill pipe empty; pulled up 10 m: the empty top comes out
    first; pumped 0.2 m3: that much less; pumped past full: empty nowhere (the pumps circulate);
    a missing bit depth holds the last one."""
    area = top_inner_area(_trip([0.0], [0.0]))
    trip = _trip([2000, 2020, 2040, 2030, np.nan, 2030, 2030, 2030],
                 [0, 0, 0, 0, 0, 0.02 / 10.0, 1.0, 0])
    volume = empty_volume(trip)
    assert volume[:5] == pytest.approx([0.0, 20 * area, 40 * area, 30 * area, 30 * area])
    assert volume[6] == pytest.approx(30 * area - 0.02)
    assert volume[7] == 0.0
    assert missing_fluid_load(trip)[2] == pytest.approx(1025.0 * 9.81 * 40 * area)
    assert not empty_volume(_trip([2000, 2040], [0, 0], fills=FROM_BELOW)).any()
    assert empty_volume(trip, 0.1)[0] == 0.1
    assert empty_volume(_trip([np.nan, 2000, 2040], [0, 0, 0]))[2] == pytest.approx(40 * area)   # from the first known
    assert not empty_volume(_trip([np.nan, np.nan], [0, 0])).any()   # no bit depth: no travel known


def test_f4_trip_in_fills_the_bore_its_stands_were_run_in_empty():
    """The log bears the trip file out: the pumps put into the string in the slips at 2262.6 m
    about what the 208 m of drill pipe run in since the start hold (2.17 of 2.41 m3, 21.6 kN of
    seawater), and the string is that much heavier on the hook after.  The step of the residuals at
    the fill, fitted by least squares over all the trip's strokes beside a trend in bit depth (which
    takes up what the friction factor leaves; Draper & Smith, Applied Regression Analysis, 3rd ed.,
    14): fitted with the fluid the string lacks, 8.9 +/- 7.0 kN (within two standard errors of
    none), without it 27.8 +/- 7.2 kN (3.9 of them); and the residual RMS is 8.1 kN against 9.2."""
    trip = load_trip(TRIPIN)
    assert trip.fills == FROM_THE_TOP
    volume, time = empty_volume(trip), trip.log.time_s
    before, after = volume[np.searchsorted(time, FILL_START_S)], volume[np.searchsorted(time, FILL_END_S)]
    assert before == pytest.approx(top_inner_area(trip) * 208.4, rel=0.02)
    assert before - after == pytest.approx(2.17, abs=0.05)
    pulls, _ = find_pulls(trip)
    depth = {pull.number: pull.bit_depth_start_m for pull in pulls}
    filled = {pull.number: pull.start_time_s > FILL_END_S for pull in pulls}
    steps, rms = {}, {}
    for fills in (FROM_THE_TOP, FROM_BELOW):
        changed = replace(trip, fills=fills)
        fit = calibrate(changed, pulls, changed.calibrate, together=fitted_with(changed))
        design = np.array([[1.0, depth[n], float(filled[n])] for n in fit.pulls])
        residuals = np.asarray(fit.residuals)
        coefficients, *_ = np.linalg.lstsq(design, residuals, rcond=None)
        variance = np.sum((residuals - design @ coefficients) ** 2) / (residuals.size - design.shape[1])
        steps[fills] = coefficients[2], math.sqrt(variance * np.linalg.inv(design.T @ design)[2, 2])
        rms[fills] = math.sqrt(np.mean(np.square(residuals)))
    print({fills: (round(step / 1e3, 1), round(error / 1e3, 1)) for fills, (step, error) in steps.items()})
    assert abs(steps[FROM_THE_TOP][0]) < 2.0 * steps[FROM_THE_TOP][1]
    assert steps[FROM_BELOW][0] > 3.0 * steps[FROM_BELOW][1]
    assert rms[FROM_THE_TOP] < 0.9 * rms[FROM_BELOW]


def test_a_later_log_starts_with_what_the_files_log_left_empty(tmp_path):
    """A log named with --log that begins after the file's own has begun starts with the bore the
    file's log left empty by then, not full."""
    rows = list(csv.DictReader(TRIPIN_LOG.open()))
    later = tmp_path / "later.csv"
    with later.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=rows[0].keys())
        writer.writeheader()
        writer.writerows(row for row in rows if float(row["time_s"]) >= 3600.0)
    whole, cut = load_trip(TRIPIN), load_trip(TRIPIN, log_file=later)
    at = int(np.searchsorted(whole.log.time_s, 3600.0))
    assert cut.initial_empty_m3 == pytest.approx(empty_volume(whole)[at], abs=1e-9)
    assert cut.initial_empty_m3 > 1.0
    assert empty_volume(cut) == pytest.approx(empty_volume(whole)[at:at + cut.log.time_s.size])
    gap = tmp_path / "after.csv"   # a log that begins an hour after the file's ends: the string taken full
    with gap.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=rows[0].keys())
        writer.writeheader()
        later_by = datetime.timedelta(seconds=float(rows[-1]["time_s"]) + 3600.0)
        writer.writerows({**row, "time_s": f"{float(row['time_s']) + later_by.total_seconds():g}",
                          "datetime": (datetime.datetime.fromisoformat(row["datetime"].replace("Z", "+00:00"))
                                       + later_by).strftime("%Y-%m-%dT%H:%M:%SZ")} for row in rows[-60:])
    assert load_trip(TRIPIN, log_file=gap).initial_empty_m3 == 0.0


def test_a_fill_mode_that_does_not_exist_is_refused(tmp_path, capsys):
    """One line naming the file, the key and what is accepted; exit 2; nothing written."""
    text = TRIPIN.read_text().replace("../../data/", f"{ROOT}/data/").replace("../rigs/", f"{ROOT}/scenarios/rigs/")
    text = text.replace('fills = "from_the_top"', 'fills = "sideways"').replace('with = ["F-4_stands.toml"]', "")
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["calibrate", str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    error = capsys.readouterr().err
    assert "bad.toml: string.fills: 'sideways'" in error and "'from_the_top'" in error
    assert not (tmp_path / "out").exists()
