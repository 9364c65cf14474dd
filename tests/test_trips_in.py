"""Trips into the hole: lowering strokes found in the log (checked against the strokes the data's
own JSON lists, an independent definition), the slack-off branch of the steady model, the hoisted
empty block, a fit on both branches, and the commands on a trip in."""
from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest

from hookload.cli import main
from hookload.field.calibration import applied, calibrate
from hookload.field.drawworks import efficiency_from_empty_block, empty_block
from hookload.field.model import free_hanging_load, steady_pulling_load
from hookload.field.pulls import DOWN, UP, all_pulls, find_pulls
from hookload.field.trip import load_trip
from synthetic_log import synthetic_trip

ROOT = Path(__file__).resolve().parents[1]
TRIP_IN = ROOT / "scenarios" / "trips" / "F-4_tripin.toml"
TRIP_IN_JSON = ROOT / "data" / "volve" / "F-4" / "F-4_tripin_20161005T0100.json"


@pytest.fixture(scope="module")
def trip_in():
    trip = load_trip(TRIP_IN)
    return (trip, *find_pulls(trip))


def test_the_lowering_strokes_are_those_the_data_lists(trip_in):
    trip, _, _ = trip_in
    found = all_pulls(trip)[0]
    listed = json.loads(TRIP_IN_JSON.read_text())["quality"]["string_lowering_strokes"]
    assert [stroke.direction for stroke in found] == [DOWN] * len(listed)
    starts = np.array([stroke.bit_depth_start_m for stroke in found])
    listed_starts = np.array([stroke["bit_depth_from_m"] for stroke in listed])
    print(f"bit depth at the start of each stroke, found - listed: {np.round(starts - listed_starts, 2)}")
    assert np.max(np.abs(starts - listed_starts)) < 1.0
    steady = [stroke for stroke in found if stroke.steady.size >= 3]
    medians = {round(s["bit_depth_from_m"]): s["hook_load_moving_median_kN"] for s in listed}
    differences = [stroke.measured_steady_N / 1e3 - medians[round(stroke.bit_depth_start_m)] for stroke in steady]
    print(f"measured steady load - listed moving median (kN): {np.round(differences, 1)}")
    assert np.max(np.abs(differences)) < 40.0


def test_without_lowering_the_trip_in_has_no_stroke(trip_in):
    trip, _, _ = trip_in
    assert all_pulls(dataclasses.replace(trip, lowering=False))[0] == []


def test_slack_off_lies_below_the_free_weight_and_pick_up_above(trip_in):
    trip, _, _ = trip_in
    depth = 2500.0
    free = free_hanging_load(dataclasses.replace(trip, sheave_efficiency=1.0), depth)
    ideal = dataclasses.replace(trip, sheave_efficiency=1.0)
    slack, pick = (steady_pulling_load(ideal, depth, 0.5 * sign * 20.0, sign * 0.4) for sign in (DOWN, UP))
    print(f"{depth:g} m: slack-off {slack / 1e3:.1f} kN, free {free / 1e3:.1f} kN, pick-up {pick / 1e3:.1f} kN")
    assert slack < free - 50e3 < free + 50e3 < pick
    rougher = applied(ideal, {"cased_hole": trip.friction.cased_hole + 0.05})
    assert steady_pulling_load(rougher, depth, -10.0, -0.4) < slack - 10e3


def test_the_hoisted_empty_block_sets_the_sheave_efficiency(trip_in):
    trip, _, _ = trip_in
    block = empty_block(trip)
    print(f"hoisted {block.hoisting_N / 1e3:.1f} kN at {block.hoisting_height_m:.1f} m, at rest "
          f"{block.at_rest_N / 1e3:.1f} kN at {block.at_rest_height_m:.1f} m: ratio {block.ratio(UP):.4f}, "
          f"K = {trip.sheave_efficiency:.5f}")
    assert 1.0 < block.ratio(UP) < 1.05
    assert 0.99 < trip.sheave_efficiency < 1.0
    heavier = dataclasses.replace(block, hoisting_N=1.01 * block.hoisting_N)
    assert efficiency_from_empty_block(heavier, trip.number_of_lines, trip.hook_load_sensor) < trip.sheave_efficiency


def test_a_hoisted_empty_block_within_its_sampling_of_rest_reads_ideal_sheaves():
    """F-7_tripin's window read to 12:00, past the set-down its file ends before: the hoisted
    empty block then reads 0.9993 times its reading at rest, which no fast-line sensor with sheave
    friction reads, but its standard error is 0.0155: the log cannot resolve the sheaves' friction
    hoisting, and the trip reads them ideal instead of being refused."""
    trip = load_trip(ROOT / "scenarios" / "trips" / "F-7_tripin.toml", ['log.end="2016-07-29T12:00:00Z"'])
    block = empty_block(trip)
    assert block.ratio(UP) < 1.0 < block.ratio(UP) * (1.0 + 3.0 * block.relative_error(UP))
    assert trip.sheave_efficiency == pytest.approx(1.0, abs=1e-6)


def test_each_direction_of_the_empty_block_weighs_by_its_sampling():
    """A descent read to 0.1 % and a hoist read to 2 %, the two pointing at different sheave
    efficiencies: the efficiency both give lies at the descent's, not halfway (each ratio's
    logarithm weighed by the inverse square of its relative standard error); the errors swapped,
    at the hoist's."""
    from hookload.field.drawworks import EmptyBlock, efficiency_from_descent
    from hookload_physics.drawworks import FAST_LINE, reading_gain

    rest, lines = 660e3, 12
    descent, hoist = efficiency_from_descent(0.96, lines, FAST_LINE), 0.998
    hoisted = reading_gain(lines, hoist, 1.0, FAST_LINE) / reading_gain(lines, hoist, 0.0, FAST_LINE)
    block = EmptyBlock(rest, 0.96 * rest, 0.0, hoisting_N=hoisted * rest, at_rest_height_m=20.0,
                       descending_height_m=20.0, hoisting_height_m=20.0, at_rest_se_N=1e-5 * rest,
                       descending_se_N=1e-3 * rest, hoisting_se_N=0.02 * rest)
    both = efficiency_from_empty_block(block, lines, FAST_LINE)
    swapped = efficiency_from_empty_block(dataclasses.replace(block, descending_se_N=0.02 * rest,
                                                              hoisting_se_N=1e-3 * rest), lines, FAST_LINE)
    print(f"descent alone K = {descent:.5f}, hoist alone {hoist:.5f}: both {both:.5f}, errors swapped {swapped:.5f}")
    assert abs(both - descent) < 0.01 * (hoist - descent)
    assert abs(swapped - hoist) < 0.01 * (hoist - descent)


def test_a_hoist_of_two_samples_is_not_read_and_a_later_window_with_one_is_forecast(tmp_path, capsys):
    """F-4's window of 2016-10-05 22:05 hoists its empty block once, on two samples, one as it
    speeds up and one as it stops (0.99 times its reading at rest, which no fast-line sensor reads
    hoisting): a median of two has no scatter to weigh it by, so the window alone reads no sheave
    efficiency off it, and forecast as a later window of the trip F-4_stands.toml describes (the
    same string that morning) its loads are read with the sheaves the descending empty block of
    both logs gives, instead of being refused: the morning's descents read as they read alone (every
    descending sample, whether or not the trip lowers the string), not their mid-stroke samples
    only (0.98773 against the morning's own 0.99182)."""
    wash = ROOT / "data" / "volve" / "F-4" / "F-4_wash_20161005T2205.csv"
    alone = load_trip(ROOT / "scenarios" / "trips" / "F-4_wash.toml")
    assert not np.isfinite(empty_block(alone).hoisting_N)
    code = main(["forecast", str(ROOT / "scenarios" / "trips" / "F-4_stands.toml"), "--log", str(wash),
                 "--set", "pulls.lowering=true", "--set", "pulls.pumping=true", "--out", str(tmp_path),
                 "--no-progress"])
    printed = capsys.readouterr().out
    print(printed)
    assert code == 0
    both = re.search(r"sheave efficiency read off both logs' empty block: [\d.]+ kN, ([\d.]+)", printed)
    morning = load_trip(ROOT / "scenarios" / "trips" / "F-4_stands.toml").sheave_efficiency
    assert both and abs(float(both.group(1)) - morning) < 0.001
    assert (tmp_path / "forecast.csv").is_file()


def test_the_efficiency_search_finds_the_minimum_inside_and_at_a_bound():
    """The golden-section search that fits the sheave efficiency to both directions: a parabola's
    minimum at 0.73 within its tolerance, and one beyond either end of the interval at that end."""
    from hookload.field.drawworks import golden_section

    assert golden_section(lambda x: (x - 0.73) ** 2, 0.5, 1.0, 1e-9) == pytest.approx(0.73, abs=1e-9)
    assert golden_section(lambda x: (x - 2.0) ** 2, 0.5, 1.0, 1e-9) == pytest.approx(1.0, abs=1e-9)
    assert golden_section(lambda x: (x - 0.1) ** 2, 0.5, 1.0, 1e-9) == pytest.approx(0.5, abs=1e-9)


def test_the_drill_lines_drift_from_the_block_parked_at_the_floor_and_the_top(trip_in):
    """The empty block at rest reads less with the block at the top than at the floor (the drill
    line's weight): the drift is the two parked readings' difference over their heights (a
    straight line through every reading at rest gives the other sign on this log), so a top
    reading 10 kN lighter steepens it by 10 kN over the height between, and the rig's drift is the
    median of its trips'."""
    from hookload.field.candidates import rig_line_drift

    trip, _, _ = trip_in
    block = empty_block(trip)
    print(f"drill line: {block.line_drift_N_per_m:.1f} N/m parked at the floor and the top; "
          f"straight line through every reading at rest {block.drift_N_per_m:.1f} N/m")
    assert -1000.0 < block.line_drift_N_per_m < -100.0
    load, height = trip.log.channels["hook_load"], trip.log.channels["block_position"]
    top = height > 30.0
    lighter = dataclasses.replace(trip, log=dataclasses.replace(trip.log, channels={
        **trip.log.channels, "hook_load": np.where(top, load - 10e3, load)}))
    steeper = empty_block(lighter)
    floor_to_top = 10e3 / (block.line_drift_N_per_m - steeper.line_drift_N_per_m)
    print(f"a top reading 10 kN lighter: {steeper.line_drift_N_per_m:.1f} N/m, over {floor_to_top:.1f} m")
    assert 30.0 < floor_to_top < 45.0
    assert rig_line_drift([trip, lighter]) == pytest.approx(0.5 * (block.line_drift_N_per_m
                                                                   + steeper.line_drift_N_per_m))


def test_a_fit_on_slack_off_loads_recovers_a_known_factor(trip_in):
    trip, strokes, _ = trip_in
    made = synthetic_trip(trip, strokes, {"cased_hole": 0.27}, noise_N=0.0, seed=0)
    assert calibrate(made, strokes, ("cased_hole",)).values["cased_hole"] == pytest.approx(0.27, abs=1e-3)
    flipped = [dataclasses.replace(stroke, direction=UP) for stroke in strokes]
    assert abs(calibrate(made, flipped, ("cased_hole",)).values["cased_hole"] - 0.27) > 0.1


def test_calibrate_and_forecast_run_on_a_trip_in(tmp_path, capsys):
    assert main(["calibrate", str(TRIP_IN), "--out", str(tmp_path / "calibration"), "--no-progress"]) == 0
    fitted = json.loads((tmp_path / "calibration" / "calibration.json").read_text())
    assert 0.0 < fitted["fitted"]["cased_hole"]["value"] < 1.0
    assert main(["forecast", str(TRIP_IN), "--out", str(tmp_path / "forecast"), "--no-progress"]) == 0
    forecast = json.loads((tmp_path / "forecast" / "forecast.json").read_text())
    print(capsys.readouterr().out)
    assert forecast["all_pulls"]["pulls"] == 13


def test_calibrate_is_the_forecasters_fit_without_a_prior(trip_in):
    """calibrate fits what the forecaster's fit gives on the same strokes without a prior (the
    strokes' ends learned from them alike); with a tight prior the forecaster's moves away."""
    trip, strokes, slips = trip_in
    from hookload.field.forecast import PullPredictions, fit, prepare

    calibration = calibrate(trip, strokes, ("cased_hole",))
    data = prepare(trip, strokes, slips)
    model = PullPredictions()
    assert model.learn_ends(data.compared).strokes == (0, 13)
    free = fit(data, len(strokes), [], ("cased_hole",), model,
               prior=(np.array([trip.friction.cased_hole]), np.array([np.inf])))
    assert calibration.values["cased_hole"] == pytest.approx(free.values[0], abs=1e-9)
    held = fit(data, len(strokes), [], ("cased_hole",), model,
               prior=(np.array([trip.friction.cased_hole]), np.array([0.01])))
    assert abs(held.values[0] - calibration.values["cased_hole"]) > 5.0 * calibration.standard_errors["cased_hole"]


def test_critical_buckling_loads_are_the_published_formulas():
    """5 in drill pipe (OD 127 mm, ID 108.6 mm, 284 N/m buoyed) lying in an 8 1/2 in horizontal hole:
    Dawson & Paslay's 2 sqrt(E I w / r) by hand; helical sqrt(2) times that; a vertical string
    Lubinski's 1.94 (E I w^2)^(1/3)."""
    import math

    from hookload.field.buckling import critical_loads

    stiffness = 210e9 * math.pi * (0.127 ** 4 - 0.1086 ** 4) / 64.0
    clearance = 0.5 * (0.2159 - 0.127)
    sinusoidal, helical = critical_loads(0.127, 0.1086, 284.0, math.pi / 2.0, clearance)
    assert sinusoidal == pytest.approx(2.0 * math.sqrt(stiffness * 284.0 / clearance), rel=1e-12)
    assert 170e3 < sinusoidal < 190e3 and helical == pytest.approx(math.sqrt(2.0) * sinusoidal, rel=1e-12)
    vertical, _ = critical_loads(0.127, 0.1086, 284.0, 0.0, clearance)
    assert vertical == pytest.approx(1.94 * (stiffness * 284.0 ** 2) ** (1.0 / 3.0), rel=1e-12)


def test_the_trip_in_stays_in_tension_at_its_deepest_stroke(trip_in):
    """F-4's string hangs 2600 m in a 26 deg hole with its lower end free: the element nearest to
    buckling is the lowest, still pulled while the string slides down at the fitted friction."""
    from hookload.field.buckling import slack_off_buckling

    trip, strokes, _ = trip_in
    deepest = strokes[-1]
    check = slack_off_buckling(trip, deepest.bit_depth_start_m, deepest.travel_m, deepest.velocity_m_per_s)
    print(check, check.state)
    assert check.state == "none" and check.compression_N < 0.0 < check.margin_N
    assert abs(check.md_m - (deepest.bit_depth_start_m + 0.5 * deepest.length_m)) < 40.0


@pytest.mark.parametrize("command", ["calibrate", "forecast", "replay"])
def test_a_trip_out_said_to_lower_is_refused_naming_the_key(tmp_path, capsys, command):
    text = (ROOT / "scenarios" / "trips" / "F-7.toml").read_text().replace("../../data/", f"{ROOT}/data/") \
        .replace('file = "../rigs/', f'file = "{ROOT}/scenarios/rigs/')
    trip = tmp_path / "out_said_in.toml"
    trip.write_text(text.replace("min_length_m = 5.0", "min_length_m = 5.0\nlowering = true"))
    out = tmp_path / "out"
    arguments = [command, str(trip), "--out", str(out)]
    if command == "replay":
        arguments += ["--friction", str(tmp_path / "none.json")]
    assert main(arguments) == 2
    error = capsys.readouterr().err
    assert "pulls.lowering: true, but the log pulls the string out" in error and str(trip.name) in error
    assert not out.exists()


@pytest.mark.parametrize("command", ["calibrate", "forecast"])
def test_a_trip_in_taken_for_a_trip_out_is_refused_naming_the_key(tmp_path, capsys, command):
    """F-9.toml (its junk mill pulled out) given the log that ran it in: the empty block's hoists,
    during which these logs' bit-depth register follows the block, would be taken for 35 m of pulls
    while the bit goes from 5.5 m to 200.1 m."""
    out = tmp_path / "out"
    log = ROOT / "data" / "volve" / "F-9" / "F-9_tripin_20160929T2015.csv"
    assert main([command, str(ROOT / "scenarios" / "trips" / "F-9.toml"), "--log", str(log), "--out", str(out)]) == 2
    error = capsys.readouterr().err
    assert "pulls.lowering: false (a trip out), but the log runs the string in: the bit depth from 5.5 m to " \
           "200.1 m, 35 m pulled" in error and "F-9.toml" in error and len(error.splitlines()) == 1
    assert not out.exists()


def test_strokes_while_pumping_are_kept_and_modelled_with_the_logged_flow():
    """F-4_stands' pull 7 moved while the pumps ran at about 1430 L/min: left out by default,
    kept with pulls.pumping = true, and its prediction then carries the laboratory model's annular
    flow force (the flow up the annulus lifts the string) at the logged flow."""
    from hookload.field.scoring import compare_pull

    stands = ROOT / "scenarios" / "trips" / "F-4_stands.toml"
    assert 7 not in [p.number for p in find_pulls(load_trip(stands))[0]]
    trip = load_trip(stands, ["pulls.pumping=true"])
    strokes, slips = find_pulls(trip)
    pumped = next(p for p in strokes if p.number == 7)
    still = next(p for p in strokes if p.number == 8)
    with_flow, without = (compare_pull(t, pumped, slips).predicted_N for t in (trip, dataclasses.replace(trip, pumping=False)))
    print(f"pull 7: {with_flow / 1e3:.1f} kN with the logged flow, {without / 1e3:.1f} kN without")
    assert without - 60e3 < with_flow < without - 10e3
    assert compare_pull(trip, still, slips).predicted_N == compare_pull(
        dataclasses.replace(trip, pumping=False), still, slips).predicted_N


def test_a_window_that_lowers_and_pulls_while_pumping():
    """F-4_wash lowers the string and pulls it with the pumps running: its strokes are found in
    both directions in time order, as the window's JSON lists them (an independent definition),
    the two one-sample reversals are left out by the trip file, and every kept stroke is
    predicted with the logged flow."""
    from hookload.field.scoring import compare_pull

    wash = ROOT / "scenarios" / "trips" / "F-4_wash.toml"
    trip = load_trip(wash)
    strokes, slips = find_pulls(trip)
    assert [(p.number, p.direction) for p in strokes] == [(1, DOWN), (4, DOWN), (5, UP)]
    assert not trip.efficiency_from_log and load_trip(TRIP_IN).efficiency_from_log   # its number, not its empty block
    listed = json.loads((ROOT / "data" / "volve" / "F-4" / "F-4_wash_20161005T2205.json").read_text())["quality"]
    long_ones = sorted([s["bit_depth_from_m"] for kind in ("string_lowering_strokes", "string_pull_strokes")
                        for s in listed[kind] if s["n_moving_samples"] >= 20])
    starts = sorted(p.bit_depth_start_m for p in strokes)
    print(f"stroke starts found {starts}, listed {long_ones}")
    assert np.allclose(starts, long_ones, atol=6.0)
    for stroke in strokes:
        with_flow = compare_pull(trip, stroke, slips).predicted_N
        without = compare_pull(dataclasses.replace(trip, pumping=False), stroke, slips).predicted_N
        print(f"stroke {stroke.number}: {with_flow / 1e3:.1f} kN with the logged flow, {without / 1e3:.1f} kN without")
        assert without - 20e3 < with_flow < without - 2e3


def test_both_branches_tell_the_strings_weight_from_its_friction(trip_in):
    """Made at a known tubing weight and friction with 5 kN of noise: the pick-up loads alone leave
    the two confounded (wide standard errors), the pick-up and slack-off loads fitted together
    recover both."""
    from hookload.field.forecast import prepare

    names = ("cased_hole", "section_linear_mass")
    truth = {"cased_hole": 0.2, "section_linear_mass": 37.0}
    trip_in_, strokes_in, slips_in = trip_in
    trip_out = load_trip(ROOT / "scenarios" / "trips" / "F-4_stands.toml")
    pulls_out, slips_out = find_pulls(trip_out)
    made_in = synthetic_trip(trip_in_, strokes_in, truth, noise_N=5e3, seed=1)
    made_out = synthetic_trip(trip_out, pulls_out, truth, noise_N=5e3, seed=2)
    alone = calibrate(made_out, pulls_out, names)
    both = calibrate(made_out, pulls_out, names, together=[prepare(made_in, strokes_in, slips_in)])
    print(f"pick-up alone: {alone.describe()}; both branches: {both.describe()}")
    assert both.together == ("F-4_tripin",)
    for name, value in truth.items():
        assert abs(both.values[name] - value) < 3.0 * both.standard_errors[name]
    assert both.standard_errors["section_linear_mass"] < 0.5
    assert alone.standard_errors["section_linear_mass"] > 3.0 * both.standard_errors["section_linear_mass"]


@pytest.mark.parametrize("edit, message", [
    (('with = ["F-4_stands.toml"]', 'with = ["trip.toml"]'), r"calibration.with\[0\]: names the trip itself"),
    (('with = ["F-4_stands.toml"]', 'with = ["F-7.toml"]'), r"calibration.with\[0\]: .*F-7.toml is of well '15/9-F-7'"),
    (('with = ["F-4_stands.toml"]', 'with = ["nowhere.toml"]'), r"calibration.with\[0\]: .*nowhere.toml does not exist"),
    (("fitted_mass = true", "bha = false"), "section_linear_mass: trip marks 0 sections with fitted_mass = true"),
])
def test_a_joint_fit_that_cannot_be_made_is_refused_naming_the_key(tmp_path, capsys, edit, message):
    trips = ROOT / "scenarios" / "trips"
    text = TRIP_IN.read_text().replace(*edit).replace("../../data/", f"{ROOT}/data/") \
        .replace('file = "../rigs/', f'file = "{ROOT}/scenarios/rigs/')
    for name in ("F-4_stands", "F-7"):
        shipped = (trips / f"{name}.toml").read_text().replace("../../data/", f"{ROOT}/data/") \
            .replace('file = "../rigs/', f'file = "{ROOT}/scenarios/rigs/')
        (tmp_path / f"{name}.toml").write_text(re.sub(r'"(F-[^"/]+\.toml)"', rf'"{trips}/\1"', shipped))
    (tmp_path / "trip.toml").write_text(text)
    status = main(["calibrate", str(tmp_path / "trip.toml"), "--out", str(tmp_path / "out"), "--no-progress"])
    assert status == 2
    assert re.search(message, capsys.readouterr().err)
    assert not (tmp_path / "out").exists()
