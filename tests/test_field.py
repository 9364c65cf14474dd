"""Real rig data: trip files, pull segmentation, the steady and dynamic model of a field string,
calibration (recovering known factors from a synthetic trip), overpull flags, the commands and
their bad input, and the report in docs/field."""
from __future__ import annotations

import dataclasses
import json
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest

from hookload.cli import main
from hookload_physics.drawworks import DEADLINE, FAST_LINE
from hookload.field.calibration import CalibrationError, applied, calibrate, read_result, write_result
from hookload.field.model import adjusted_linear_mass, free_hanging_load, hook_load_model, in_slips_load, steady_pulling_load
from hookload.field.pulls import find_pulls, out_of_slips_level
from hookload.field.scoring import compare_pull
from hookload.field.replay import replay, simulate_pull
from hookload.field.drawworks import efficiency_from_descent, empty_block
from hookload.field.report import fitted_slope
from hookload.field.same_numbers import same_numbers, table as _table
from hookload.field.trip import TripError, load_trip
from hookload.field.wellbore import HoleSection, Trajectory
from hookload.paths import display_path
from synthetic_log import synthetic_trip

ROOT = Path(__file__).resolve().parents[1]
TRIPS = ROOT / "scenarios" / "trips"


@pytest.fixture(scope="module")
def f4():
    trip = load_trip(TRIPS / "F-4.toml")
    return (trip, *find_pulls(trip))


@pytest.fixture(scope="module")
def f9():
    trip = load_trip(TRIPS / "F-9.toml")
    return (trip, *find_pulls(trip))


def test_pulls_are_found_as_the_trip_made_them(f4, f9):
    trip, pulls, slips = f4
    assert len(pulls) == 41 and len(slips) >= 41
    assert pulls[0].bit_depth_start_m == pytest.approx(2573.8, abs=0.2)
    assert pulls[-1].bit_depth_start_m == pytest.approx(2085.4, abs=0.2)
    assert sum(11.0 < p.length_m < 13.0 for p in pulls) >= 39     # single joints of 11.8 m
    starts = [p.bit_depth_start_m for p in pulls]
    assert all(np.diff(starts) < 0)
    assert all(p.measured_steady_N > 1.3e6 for p in pulls) and all(s.measured_median_N < 7e5 for s in slips)
    trip9, pulls9, _ = f9
    assert len(pulls9) == 7 and pulls9[0].bit_depth_start_m == pytest.approx(200.05, abs=0.1)


def test_steady_solution_is_what_the_dynamic_model_settles_to(f4):
    trip = f4[0]
    model = hook_load_model(trip, 2500.0, max_internal_step=0.01)
    for _ in range(30):
        model.advance(1.0, 0.2, 0.0, 0.0)
    steady = steady_pulling_load(trip, 2500.0, 6.0, 0.2)
    print(f"2500 m at 0.2 m/s: dynamic {model.outputs()['hook_load']:.1f} N, steady {steady:.1f} N")
    assert model.outputs()["hook_load"] == pytest.approx(steady, abs=500.0)
    assert abs(steady_pulling_load(trip, 2500.0, 6.0, 0.2) - steady_pulling_load(
        applied(trip, {"cased_hole": trip.friction.cased_hole + 0.02}), 2500.0, 6.0, 0.2)) > 5e3


def test_free_hanging_weight_is_the_buoyed_weight_along_the_hole(f9):
    trip = f9[0]
    mill, pipe = trip.string
    depth = 150.0
    steel = [(adjusted_linear_mass(mill), mill.length_m), (adjusted_linear_mass(pipe), depth - mill.length_m)]
    buoyed = sum(m * length for m, length in steel) * 9.81 * (1.0 - trip.fluid_density / 7850.0)
    inclination = np.radians(np.interp(np.linspace(0, depth, 50), trip.trajectory.md_m, trip.trajectory.inclination_deg))
    assert free_hanging_load(trip, depth) == pytest.approx(trip.travelling_weight + buoyed * np.cos(inclination).mean(),
                                                           rel=1e-4)


def test_the_replay_step_is_converged(f4):
    trip, pulls, _ = f4
    coarse, fine = simulate_pull(trip, pulls[0]), simulate_pull(trip, pulls[0], internal_step=0.002)
    print(f"largest difference 10 ms vs 2 ms: {np.max(np.abs(coarse - fine)):.0f} N")
    assert np.max(np.abs(coarse - fine)) < 2e3


def test_the_replay_keeps_each_elements_geometry_at_no_cost_to_its_loads(f4):
    """The replay evaluates an element's direction and curvature again each GEOMETRY_REFRESH_M of
    its travel: at the log samples of three F-4 strokes within 14-27 N of the evaluation at every
    step (measured), so within 100 N; a 5 m refresh moves them by 450-650 N and fails."""
    trip, pulls, _ = f4
    for pull in (pulls[0], pulls[11], pulls[25]):
        exact = simulate_pull(trip, pull, geometry_refresh=0.0)
        kept = simulate_pull(trip, pull)
        coarse = simulate_pull(trip, pull, geometry_refresh=5.0)
        print(f"pull {pull.number}: kept geometry {np.max(np.abs(kept - exact)):.0f} N, "
              f"5 m {np.max(np.abs(coarse - exact)):.0f} N")
        assert np.max(np.abs(kept - exact)) < 100.0
        assert np.max(np.abs(coarse - exact)) > 100.0


def test_a_replays_sub_steps_in_one_call_are_its_steps_one_by_one(f4):
    """The replay advances through a log interval's sub-steps in one C call
    (``advance_through``): the same hook loads bit for bit as advancing and reading the outputs
    one sub-step at a time, the state left the same; arrays of different shapes are refused."""
    from hookload.field.model import hook_load_model

    trip, pulls, _ = f4
    durations = np.full(30, 0.1)
    velocities = np.linspace(0.0, 0.4, 30)
    one, many = (hook_load_model(trip, pulls[0].bit_depth_start_m) for _ in range(2))
    loads = []
    for duration, velocity in zip(durations, velocities):
        one.advance(duration, velocity, 0.0, 0.0)
        loads.append(one.outputs()["hook_load"])
    assert np.array_equal(many.advance_through(durations, velocities, np.zeros(30)), np.array(loads))
    assert np.array_equal(many.state.displacement, one.state.displacement) and many.outputs() == one.outputs()
    with pytest.raises(ValueError, match="the same length"):
        many.advance_through(durations, velocities[:-1], np.zeros(30))


def test_a_reading_that_drifts_with_block_height_shows_as_the_slope_within_the_pulls(f9):
    """The report's slope of the residuals against the block's height within the pulls
    (``in_pull_trend``): a drift of -0.7 kN per metre of block height added to F-9's log (a drill
    line's weight) moves it by -0.7 kN per metre within its standard error, and the log as it is
    reads -0.51 +/- 0.15 kN per metre."""
    from hookload.field.forecast import prepared
    from hookload.field.forecast_report import in_pull_trend

    trip, _, _ = f9
    before = in_pull_trend(prepared(trip))
    block = trip.log.channels["block_position"]
    load = trip.log.channels["hook_load"] - 700.0 * block
    drifting = dataclasses.replace(trip, log=dataclasses.replace(trip.log, channels={**trip.log.channels,
                                                                                      "hook_load": load}))
    after = in_pull_trend(prepared(drifting))
    print(f"slope {before['height'] / 1e3:.3f} +/- {before['height_se'] / 1e3:.3f} kN/m, with the drift "
          f"{after['height'] / 1e3:.3f} kN/m")
    assert abs(after["height"] - before["height"] + 700.0) < before["height_se"]
    assert -0.9e3 < before["height"] < -0.1e3 and 0.0 < before["height_se"] < 0.3e3


@pytest.fixture(scope="module")
def two_holes(f4):
    """A synthetic well: vertical to 500 m, built to 60 deg at 1500 m and held, cased to 3000 m;
    the F-4 tubing (in 40 m elements) pulled as on F-4's log, 1000 m deeper (3051-3574 m): in
    casing alone on the shallower pulls, in up to 574 m of open hole on the deeper ones."""
    trip, pulls, _ = f4
    md = np.array([0.0, 500.0, 1000.0, 1500.0, 4000.0])
    trajectory = Trajectory(md, np.array([0.0, 0.0, 30.0, 60.0, 60.0]), np.zeros(md.size), "synthetic")
    hole = [HoleSection("casing", 0.0, 3000.0, 0.21679, 0.24448), HoleSection("open hole", 3000.0, 4000.0, 0.2159, None)]
    string = [dataclasses.replace(trip.string[0], joint_length_m=40.0)]
    channels = {**trip.log.channels, "bit_depth": trip.log.channels["bit_depth"] + 1000.0}
    synthetic = dataclasses.replace(trip, trajectory=trajectory, hole=hole, string=string,
                                    log=dataclasses.replace(trip.log, channels=channels),
                                    out_of_slips_above=out_of_slips_level(trip))
    return synthetic, [dataclasses.replace(pull, bit_depth_start_m=pull.bit_depth_start_m + 1000.0) for pull in pulls]


def test_calibration_recovers_known_factors_from_a_synthetic_trip(two_holes):
    trip, pulls = two_holes
    truth = {"cased_hole": 0.23, "open_hole": 0.31}
    exact = calibrate(synthetic_trip(trip, pulls, truth, noise_N=0.0, seed=0), pulls, ("cased_hole", "open_hole"))
    assert exact.values == pytest.approx(truth, abs=1e-3)
    noisy = calibrate(synthetic_trip(trip, pulls, truth, noise_N=10e3, seed=4), pulls, ("cased_hole", "open_hole"))
    print(f"with 10 kN of noise: {noisy.values} +/- {noisy.standard_errors}, residual RMS {noisy.rms_N:.0f} N")
    for name, value in truth.items():
        assert abs(noisy.values[name] - value) <= 3.0 * noisy.standard_errors[name]
        assert 0.0 < noisy.standard_errors[name] < 0.03
    assert 1e3 < noisy.rms_N < 15e3
    other = calibrate(synthetic_trip(trip, pulls, {"cased_hole": 0.28, "open_hole": 0.31}, 0.0, 0), pulls,
                      ("cased_hole", "open_hole"))
    assert other.values["cased_hole"] == pytest.approx(0.28, abs=1e-3)


def test_one_factor_for_cased_and_open_hole(two_holes):
    trip, pulls = two_holes
    measured = synthetic_trip(trip, pulls, {"cased_hole": 0.27, "open_hole": 0.27}, noise_N=0.0, seed=0)
    fit = calibrate(measured, pulls, ("friction",))
    assert fit.values["friction"] == pytest.approx(0.27, abs=1e-3)
    assert fit.trip.friction.cased_hole == fit.trip.friction.open_hole == fit.values["friction"]
    with pytest.raises(CalibrationError, match="not both"):
        calibrate(measured, pulls, ("friction", "open_hole"))


def test_a_factor_that_acts_nowhere_is_refused(f4):
    trip, pulls, _ = f4
    with pytest.raises(CalibrationError, match="open_hole moves no pull's load"):
        calibrate(trip, pulls[:4], ("cased_hole", "open_hole"))


def test_a_fit_along_a_valley_never_leaves_the_loads_worse_than_it_found_them(f4, monkeypatch):
    """Pick-up loads alone hardly tell friction from the tubing's weight: on F-4's first 14 pulls
    the linearised step runs along that valley to cased_hole = 1 and a residual RMS of 311 kN.
    Backtracking halves such a step until the loads fit better, so the fit of both is at least as
    good as that of the weight alone (14.7 kN against 17.2 kN), its standard errors saying how
    little the strokes determine; without it (no halving) the fit runs off."""
    import hookload.field.forecast as forecast

    trip, pulls, _ = f4
    alone = calibrate(trip, pulls[:14], ("section_linear_mass",))
    both = calibrate(trip, pulls[:14], ("cased_hole", "section_linear_mass"))
    print(f"both: {both.values}, RMS {both.rms_N:.0f} N; the weight alone: RMS {alone.rms_N:.0f} N")
    assert both.rms_N <= alone.rms_N
    assert both.standard_errors["cased_hole"] > 0.1
    monkeypatch.setattr(forecast, "HALVINGS", 0)
    assert calibrate(trip, pulls[:14], ("cased_hole", "section_linear_mass")).rms_N > 10 * alone.rms_N


def test_bha_mass_fitted_on_one_pull_reproduces_it(f9):
    trip, pulls, _ = f9
    fit = calibrate(trip, pulls[:1], ("bha_linear_mass",))
    assert fit.residuals[0] == pytest.approx(0.0, abs=1.0)
    assert not np.isfinite(fit.standard_errors["bha_linear_mass"])
    compared = compare_pull(fit.trip, pulls[0], [])
    assert compared.predicted_N == pytest.approx(compared.measured_N, abs=1.0)


def test_a_factor_the_strokes_do_not_determine_is_said_so(f4):
    """A factor whose standard error is wider than its whole range (a vertical hole's friction)
    is printed with that said, not as a fitted number; a determined one is not."""
    trip, pulls, _ = f4
    fit = calibrate(trip, pulls[::8])
    assert "not determined" not in fit.describe()
    vague = dataclasses.replace(fit, standard_errors={"cased_hole": 14.0})
    assert vague.describe().endswith("+/- 14 (not determined by these strokes: its standard error is wider than "
                                     "its range 0-1)")


def test_calibration_file_round_trip_and_bad_files(f4, tmp_path):
    trip, pulls, _ = f4
    fit = calibrate(trip, pulls[::8])
    path = write_result(tmp_path / "calibration.json", fit)
    assert read_result(path, trip).friction.cased_hole == pytest.approx(fit.values["cased_hole"])
    data = json.loads(path.read_text())
    data["friction"]["cased_hole"]["kinetic"] = 7.0
    (tmp_path / "bad.json").write_text(json.dumps(data))
    with pytest.raises(CalibrationError, match="kinetic factor in"):
        read_result(tmp_path / "bad.json", trip)
    (tmp_path / "other.json").write_text("[1, 2]")
    with pytest.raises(CalibrationError, match="not a calibration file"):
        read_result(tmp_path / "other.json", trip)


def test_an_overpull_is_flagged_and_a_clean_pull_is_not(f4):
    trip, pulls, slips = f4
    chosen = pulls[10:13]
    trip = calibrate(trip, chosen).trip
    clean = replay(trip, chosen, slips)
    assert not clean.flagged()
    load = np.array(trip.log.channels["hook_load"])
    middle = chosen[1]
    load[middle.steady[len(middle.steady) // 2]] += 150e3
    channels = {**trip.log.channels, "hook_load": load}
    stuck = dataclasses.replace(trip, log=dataclasses.replace(trip.log, channels=channels))
    flagged = replay(stuck, find_pulls(stuck)[0][10:13], slips).flagged()
    assert [result.pull.number for result in flagged] == [middle.number]
    assert flagged[0].overpull_N > 100e3


RIG_LINE = f'file = "{ROOT}/scenarios/rigs/maersk_inspirer.toml"'   # a copied trip's rig file, by its absolute path


def _write_trip(folder: Path, edit: tuple[str, str] | None = None, name: str = "F-4") -> Path:
    """A copy of a shipped trip file in ``folder``, its data named by absolute paths, with ``edit``."""
    text = (TRIPS / f"{name}.toml").read_text().replace("../../data/", f"{ROOT}/data/")
    text = text.replace('file = "../rigs/', f'file = "{ROOT}/scenarios/rigs/')
    text = re.sub(r'^with = \["([^"]+)"\]', lambda m: f'with = ["{TRIPS}/{m.group(1)}"]', text, flags=re.M)
    if edit:
        assert edit[0] in text
        text = text.replace(*edit)
    path = folder / "trip.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("edit, message", [
    (("fluid_density_kg_per_m3 = 1025.0", "fluid_density_kg_per_m3 = 'sea'"),
     "well.fluid_density_kg_per_m3: 'sea' has the wrong type"),
    (("fluid_density_kg_per_m3 = 1025.0", "fluid_density_kg_per_m3 = 1e9"),
     "well.fluid_density_kg_per_m3: 1000000000.0 is above the maximum 2500.0; accepted: density of the fluid"),
    (("[pulls]", "[pulls]\nspeed = 3"), "pulls.speed: unknown key"),
    (("F-4_trajectory.csv", "missing.csv"), "well.trajectory: "),
    (("joint_length_m = 11.8", "joint_length_m = 11.8\nlength_m = 3000.0"), "the top section has no length"),
    (("od_m = 0.1778", "od_m = 0.30"), "the model of the string at its deepest (2573.9 m): parameter"),
])
def test_bad_trip_files_exit_2_and_write_nothing(tmp_path, capsys, edit, message):
    path = _write_trip(tmp_path, edit)
    out = tmp_path / "out"
    assert main(["replay", str(path), "--out", str(out), "--no-progress"]) == 2
    assert main(["calibrate", str(path), "--out", str(out), "--no-progress"]) == 2
    assert not out.exists()
    err = capsys.readouterr().err
    assert "trip.toml" in err and message in err


def test_a_trajectory_that_does_not_reach_the_bit_is_refused(tmp_path):
    rows = (ROOT / "data" / "volve" / "F-4" / "F-4_trajectory.csv").read_text().splitlines()
    short = [rows[0]] + [row for row in rows[1:] if float(row.split(",")[0]) < 2000.0]
    (tmp_path / "short.csv").write_text("\n".join(short) + "\n")
    path = _write_trip(tmp_path, (f"{ROOT}/data/volve/F-4/F-4_trajectory.csv", str(tmp_path / "short.csv")))
    with pytest.raises(TripError, match="ends at .* the bit reaches 2573.9 m"):
        load_trip(path)


def test_a_string_shorter_than_the_bit_depth_is_refused(tmp_path):
    path = _write_trip(tmp_path, ("length_m = 12.0 ", "length_m = 250.0 "), "F-9")
    with pytest.raises(TripError, match="sections below the top one are 250 m long, the bit is at most 200.051 m"):
        load_trip(path)


def test_a_string_longer_than_the_bit_depth_of_a_pull_is_refused(tmp_path, capsys):
    path = _write_trip(tmp_path, ("length_m = 12.0 ", "length_m = 100.0 "), "F-9")
    assert main(["replay", str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    assert "100 m long, longer than the bit depth at the start of pull(s) 6, 7;" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_witsml_log_gives_the_pulls_its_csv_gives(f9):
    trip, pulls, _ = f9
    witsml = ROOT / "data" / "volve" / "F-9" / "witsml" / "log" / "GenTime_00003.xml"
    window = [f"log.file={str(witsml)!r}", "log.start='2016-09-29T21:12:00Z'", "log.end='2016-09-29T21:58:00Z'"]
    from_witsml, _ = find_pulls(load_trip(TRIPS / "F-9.toml", window))
    assert len(from_witsml) == len(pulls)
    for ours, theirs in zip(from_witsml, pulls):
        assert ours.bit_depth_start_m == pytest.approx(theirs.bit_depth_start_m, abs=1e-3)
        assert ours.measured_steady_N == pytest.approx(theirs.measured_steady_N, abs=1.0)
    with pytest.raises(TripError, match="log.start: 'yesterday' is not a UTC time"):
        load_trip(TRIPS / "F-9.toml", ["log.start='yesterday'"])


# Numbers of the report's tables compared to this relative tolerance: their last digits move
# between machines (numpy's OpenBLAS picks its kernels by CPU, DYNAMIC_ARCH), not with the load
# or the BLAS threads (on one machine, the same to the bit with OPENBLAS_NUM_THREADS 1 and 2, twice
# each, under load): docs/field and a machine that made it again differed by up to 2.9e-11
# relative (F-4_stands' ours_rms_error_kN_on_the_same_pulls); a few times that, far below any
# digit the report prints.
REPORT_RTOL = 1e-10


def _same_numbers(ours, theirs) -> bool:
    return same_numbers(ours, theirs, REPORT_RTOL)


def test_report_numbers_compare_to_a_tolerance_that_catches_a_changed_digit():
    assert _same_numbers({"a": [1.0, "x"], "b": "2.5"}, {"a": [1.0 + 1e-15, "x"], "b": "2.5000000000001"})
    assert not _same_numbers({"a": [1.0]}, {"a": [1.0 + 1e-9]}) and not _same_numbers(["2.5"], ["2.6"])
    assert not _same_numbers({"a": 1.0}, {"b": 1.0}) and not _same_numbers(["x"], ["y"])


def test_the_field_report_is_what_hookload_field_makes(tmp_path):
    status = main(["field", "--out", str(tmp_path), "--no-progress"])
    assert status == 0, "the report is written: exit 0 whatever its targets' verdicts"
    assert (tmp_path / "README.md").read_text() == (ROOT / "docs" / "field" / "README.md").read_text(), \
        "run `hookload field --out docs/field` and commit the result"
    for trip in ("F-4", "F-4_stands", "F-7", "F-9", "F-9_tubing"):
        for name in ("pulls.csv", "summary.json", "calibration.json", "forecast.csv", "forecast.json"):
            ours, theirs = tmp_path / trip / name, ROOT / "docs" / "field" / trip / name
            assert _same_numbers(_table(ours), _table(theirs)), f"{trip}/{name}: run `hookload field --out docs/field`"


@pytest.mark.parametrize("efficiency, lines", [(0.99, 10), (0.995, 12), (0.97, 4)])
def test_the_descending_reading_gives_back_its_sheave_efficiency(efficiency, lines):
    """A fast-line sensor reads n / sum K^-i times the load while lowering, a deadline sensor
    n K^-n / sum K^-i (Luke & Juvkam-Wold 1992): each ratio gives back its K; a ratio no K of
    [0.5, 1] gives is refused."""
    fast = lines / sum(efficiency ** -i for i in range(1, lines + 1))
    deadline = lines * efficiency ** -lines / sum(efficiency ** -i for i in range(1, lines + 1))
    assert fast < 1.0 < deadline
    assert efficiency_from_descent(fast, lines, FAST_LINE) == pytest.approx(efficiency, abs=1e-9)
    assert efficiency_from_descent(deadline, lines, DEADLINE) == pytest.approx(efficiency, abs=1e-9)
    with pytest.raises(ValueError, match="descending at"):
        efficiency_from_descent(fast, lines, DEADLINE)


def test_a_ratio_within_its_sampling_of_what_the_sensor_reads_is_taken_at_that_bound():
    """An empty block that reads 0.1 % above its reading at rest descending, which no fast-line
    sensor reads: within three standard errors (0.2 % each) it is sheaves without friction the log
    can resolve (K = 1); sampled ten times finer, a contradiction, refused naming the error."""
    from hookload.field.drawworks import EmptyBlock, efficiency_from_empty_block

    rest = 660e3
    loose = EmptyBlock(rest, 1.001 * rest, 0.0, at_rest_height_m=20.0, descending_height_m=20.0,
                       at_rest_se_N=0.001 * rest, descending_se_N=0.001 * rest)
    assert loose.relative_error(-1) == pytest.approx(math.hypot(1e-3 / 1.001, 1e-3))
    assert efficiency_from_empty_block(loose, 12, FAST_LINE) == pytest.approx(1.0, abs=1e-9)
    tight = dataclasses.replace(loose, at_rest_se_N=1e-4 * rest, descending_se_N=1e-4 * rest)
    with pytest.raises(ValueError, match=r"descending at 1.0010 times its reading at rest \(standard error 0.0001\)"):
        efficiency_from_empty_block(tight, 12, FAST_LINE)
    hoisted = EmptyBlock(rest, 0.96 * rest, 0.0, hoisting_N=0.9995 * rest, at_rest_height_m=20.0,
                         descending_height_m=20.0, hoisting_height_m=20.0, at_rest_se_N=1e-4 * rest,
                         descending_se_N=1e-4 * rest, hoisting_se_N=0.002 * rest)
    both = efficiency_from_empty_block(hoisted, 12, FAST_LINE)   # the hoisted block taken at the rest reading
    assert both > efficiency_from_descent(0.96, 12, FAST_LINE)


def test_the_trips_read_the_empty_block_as_the_log_does(f4):
    """The F-4 trip's sheave efficiency makes the model read the descending empty block as the
    log does; at rest it reads the travelling equipment; moving, the two directions differ."""
    trip, _, _ = f4
    block = empty_block(trip)
    assert trip.hook_load_sensor == FAST_LINE and 0.99 < trip.sheave_efficiency < 1.0
    assert in_slips_load(trip, -1.0) / in_slips_load(trip) == pytest.approx(block.descending_N / block.at_rest_N,
                                                                              rel=1e-9)
    assert in_slips_load(trip, 1.0) > in_slips_load(trip) == trip.travelling_weight > in_slips_load(trip, -1.0)


def test_a_deadline_sensor_cannot_read_the_f4_log(tmp_path):
    rig = ROOT / "scenarios" / "rigs" / "maersk_inspirer.toml"
    (tmp_path / "rig.toml").write_text(rig.read_text().replace('hook_load_sensor = "fast_line"',
                                                               'hook_load_sensor = "deadline"'))
    path = _write_trip(tmp_path, (RIG_LINE, 'file = "rig.toml"'))
    with pytest.raises(TripError, match="rig.sheave_efficiency.*descending at 0.9"):
        load_trip(path)


@pytest.mark.parametrize("edit, message", [
    ('rig.hook_load_sensor="deadline"', "rig.hook_load_sensor: 'deadline' contradicts the rig's 'fast_line' "
                                        r"\(.*maersk_inspirer.toml, Maersk Inspirer\)"),
    ("rig.number_of_lines=10", "rig.number_of_lines: 10 contradicts the rig's 12"),
    ("rig.sheave_efficiency=0.98", None),   # a reading of the rig's rule, as the monitor freezes it
    ('rig.file="none.toml"', r"rig.file: .*none.toml does not exist"),
])
def test_a_trip_that_says_otherwise_than_its_rig_is_refused(edit, message):
    trip = ROOT / "scenarios" / "trips" / "F-4.toml"
    if message is None:
        assert load_trip(trip, [edit]).sheave_efficiency == 0.98
        return
    with pytest.raises(TripError, match=message):
        load_trip(trip, [edit])


def test_a_rig_file_is_checked_and_the_lines_strung_are_needed(tmp_path):
    rig = ROOT / "scenarios" / "rigs" / "maersk_inspirer.toml"
    (tmp_path / "rig.toml").write_text(rig.read_text().replace("number_of_lines = 12", "number_of_lines = 'many'"))
    path = _write_trip(tmp_path, (RIG_LINE, 'file = "rig.toml"'))
    with pytest.raises(TripError, match=r"rig.file: .*rig.toml: number_of_lines: 'many' has the wrong type"):
        load_trip(path)
    path = _write_trip(tmp_path, (RIG_LINE, "# no rig file:"))
    with pytest.raises(TripError, match="rig.number_of_lines: missing; accepted: lines strung, 1 to 20"):
        load_trip(path)


def test_f4_from_its_two_witsml_logs_gives_the_pulls_its_csv_gives(f4):
    trip, pulls, _ = f4
    logs = ROOT / "data" / "volve" / "F-4" / "witsml" / "log"
    witsml = [f"log.file={str(logs / 'CementData_00004.xml')!r}", f"log.also=[{str(logs / 'GenTime2_00008.xml')!r}]",
              "log.start='2016-10-04T17:25:00Z'", "log.end='2016-10-04T22:53:00Z'"]
    merged = load_trip(TRIPS / "F-4.toml", witsml)
    assert "GenTime2" in merged.log.mnemonics["bit_depth"]
    from_witsml, _ = find_pulls(merged)
    assert len(from_witsml) == len(pulls) == 41
    for ours, theirs in zip(from_witsml, pulls):
        assert ours.bit_depth_start_m == pytest.approx(theirs.bit_depth_start_m, abs=1e-3)
        assert ours.measured_steady_N == pytest.approx(theirs.measured_steady_N, abs=1.0)
    with pytest.raises(TripError, match="log.file: CementData_00004.xml: no 'BITDEP' or 'bit_depth' for the channel"):
        load_trip(TRIPS / "F-4.toml", witsml[:1] + witsml[2:] + ["log.also=[]"])
    same_twice = [witsml[0], f"log.also=[{str(logs / 'CementData_00004.xml')!r}]", *witsml[2:]]
    with pytest.raises(TripError, match="has no bit_depth; accepted: logs that together give"):
        load_trip(TRIPS / "F-4.toml", same_twice)


def test_slope_standard_error_is_the_textbook_one():
    """Least squares through (0, 0), (1, 1), (2, 1), (3, 3): slope 0.9, residuals 0.1, 0.2, -0.7, 0.4,
    variance 0.7 / 2, Sxx = 5, standard error sqrt(0.07); a line has none; too few points give NaN."""
    slope, error = fitted_slope(np.array([0.0, 1.0, 2.0, 3.0]), np.array([0.0, 1.0, 1.0, 3.0]))
    assert slope == pytest.approx(0.9) and error == pytest.approx(math.sqrt(0.07))
    slope, error = fitted_slope(np.array([1.0, 2.0, 4.0, 8.0]), np.array([3.0, 5.0, 9.0, 17.0]))
    assert slope == pytest.approx(2.0) and error == pytest.approx(0.0, abs=1e-12)
    assert math.isnan(fitted_slope(np.array([0.0, 1.0, 2.0]), np.array([0.0, 1.0, 3.0]))[1])


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
@pytest.mark.parametrize("edit, key", [
    (("fluid_density_kg_per_m3 = 1025.0", "fluid_density_kg_per_m3 = VALUE"), "well.fluid_density_kg_per_m3"),
    (("joint_length_m = 11.8", "joint_length_m = VALUE"), "string.sections[0].joint_length_m"),
    (('travelling_equipment_weight_kN = "from_log"', "travelling_equipment_weight_kN = VALUE"),
     "rig.travelling_equipment_weight_kN"),
])
def test_a_trip_number_that_is_not_finite_is_refused_by_its_key(tmp_path, capsys, value, edit, key):
    path = _write_trip(tmp_path, (edit[0], edit[1].replace("VALUE", value)))
    out = tmp_path / "out"
    assert main(["replay", str(path), "--out", str(out), "--no-progress"]) == 2
    assert not out.exists()
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"trip.toml: {key}: {value} is not a finite number; accepted: " in lines[0], lines


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_a_trip_set_override_that_is_not_finite_is_refused_by_its_key(tmp_path, capsys, value):
    out = tmp_path / "out"
    assert main(["replay", str(_write_trip(tmp_path)), "--set", f"friction.cased_hole={value}", "--out", str(out),
                 "--no-progress"]) == 2
    assert not out.exists()
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"trip.toml: friction.cased_hole: {value} is not a finite number; accepted: a " \
                               "Coulomb friction factor in [0, 1]" in lines[0], lines


@pytest.mark.parametrize("lines", ["21", "9223372036854775807"])
def test_more_lines_than_the_model_takes_are_refused(tmp_path, lines):
    path = _write_trip(tmp_path, ("[rig]\n", f"[rig]\nnumber_of_lines = {lines}\n"))
    with pytest.raises(TripError) as caught:
        load_trip(path)
    assert caught.value.lines == [f"{path}: rig.number_of_lines: {lines} is above the maximum 20; accepted: lines "
                                  "strung, 1 to 20"]


@pytest.mark.parametrize("joint, elements", [("0.1", "25739"), ("5e-324", "inf")])
def test_a_string_of_too_many_elements_is_refused_with_the_count_and_the_limit(tmp_path, joint, elements):
    path = _write_trip(tmp_path, ("joint_length_m = 11.8", f"joint_length_m = {joint}"))
    path.write_text(re.sub(r"(?m)^connection = .*$", "", path.read_text()))
    with pytest.raises(TripError) as caught:
        load_trip(path)
    assert caught.value.lines == [
        f"{path}: string.sections[0].joint_length_m: the string with the bit at 2573.9 m makes {elements} elements "
        f"({elements} of them in this section), above the limit of 20000; accepted: joints long enough for at most "
        "20000 elements in all"]


def _not_regular(kind: str, folder: Path) -> Path:
    """A path that is not a readable regular file of sane size: a FIFO, /dev/zero, a folder, or a
    sparse file of 201 MB."""
    if kind == "fifo":
        os.mkfifo(folder / "pipe")
        return folder / "pipe"
    if kind == "folder":
        (folder / "folder").mkdir()
        return folder / "folder"
    if kind == "large":
        with (folder / "large.csv").open("wb") as handle:
            handle.truncate(201_000_000)
        return folder / "large.csv"
    return Path("/dev/zero")


NOT_REGULAR = {"fifo": "is a named pipe (FIFO), not a regular file", "device": "is a character device, not a "
               "regular file", "folder": "is a folder, not a regular file",
               "large": "is 201 MB, above the limit of 200 MB"}


@pytest.mark.parametrize("kind", sorted(NOT_REGULAR))
def test_a_log_or_trip_that_is_not_a_regular_file_is_refused_without_reading_it(tmp_path, capsys, kind):
    target = _not_regular(kind, tmp_path)
    path = _write_trip(tmp_path, (f"{ROOT}/data/volve/F-4/F-4_trajectory.csv", str(target)))
    with pytest.raises(TripError) as caught:
        load_trip(path)
    assert caught.value.lines == [f"{path}: well.trajectory: {target} {NOT_REGULAR[kind]}; accepted: a regular "
                                  "file of at most 200 MB, its path relative to the trip file (to the working folder "
                                  "where --set gives it)"]
    assert main(["replay", str(target), "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    assert f"{target}: {NOT_REGULAR[kind]}; accepted: a trip TOML file" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_the_travelling_equipment_is_read_off_the_log_being_read():
    """rig.travelling_equipment_weight_kN = "from_log": the median reading with the string in the
    slips and the block at rest, of the log the trip reads and, for another window of the trip
    named with --log, of the file's own log before that window begins too (F-4_stands.toml's last
    window named alone so reads what the file's three windows read; alone it reads 3.8 kN more);
    a log with no such sample is refused naming the key."""
    trip = load_trip(TRIPS / "F-4_stands.toml")
    assert trip.travelling_weight == empty_block(trip).at_rest_N
    later = load_trip(TRIPS / "F-4_stands.toml", log_file=ROOT / "data" / "volve" / "F-4" / "F-4_tripout_20161005T0921.csv")
    alone = empty_block(later).at_rest_N
    print(f"the trip's three windows {trip.travelling_weight / 1e3:.1f} kN, its last named with --log "
          f"{later.travelling_weight / 1e3:.1f} kN, that window alone {alone / 1e3:.1f} kN")
    assert later.travelling_weight == trip.travelling_weight and abs(alone - trip.travelling_weight) > 1e3
    with pytest.raises(TripError) as caught:
        load_trip(TRIPS / "F-4.toml", ["pulls.out_of_slips_above_kN=1.0"])
    assert caught.value.lines == [f"{display_path(TRIPS / 'F-4.toml')}: rig.travelling_equipment_weight_kN = "
                                  "\"from_log\": the log has no sample with the string in the slips and the block at "
                                  "rest; accepted: a log that has, or a number in kN"]


@pytest.mark.parametrize("name, change, factor_out, load_out", [("F-7", -20.0, True, True), ("F-9_tubing", 0.0, False, True),
                                                                  ("F-7", 0.0, None, None), ("F-7_tripin", 0.0, None, None)])
def test_a_factor_outside_the_published_range_is_weighed_against_its_standard_errors(name, change, factor_out,
                                                                                     load_out):
    """Where a trip's fitted cased-hole factor lies outside 0.1-0.4 the report says how many of
    its standard errors it lies out and what load the range's nearest end leaves, with that mean's
    standard error: F-7 read with its travelling equipment 20 kN lighter than its log gives fits
    the bound 1 (4.1 standard errors above 0.4, which leaves 16.9 +/- 0.5 kN); F-9's tubing, its
    factor fitted in place of its lower end's mass, 1 +/- 9 (no factor is told apart, yet 0.4
    leaves 10 +/- 1.8 kN).  F-7 and its trip in as shipped fit 0.12 and 0.11, inside the range:
    nothing to weigh."""
    from hookload.field.calibration import calibrate
    from hookload.field.report import SURELY_OUT, _missing_load

    trip = load_trip(TRIPS / f"{name}.toml")
    if change:
        lighter = f"rig.travelling_equipment_weight_kN={trip.travelling_weight / 1e3 + change}"
        trip = load_trip(TRIPS / f"{name}.toml", [lighter])
    pulls, _ = find_pulls(trip)
    missing = _missing_load(calibrate(trip, pulls, ("cased_hole",)), pulls)
    print(f"{name}: {missing}")
    if factor_out is None:
        assert missing is None
        return
    assert missing is not None
    assert (missing.standard_errors >= SURELY_OUT) == factor_out
    assert (abs(missing.load_N) >= SURELY_OUT * missing.load_error_N) == load_out


def test_a_vertical_holes_pick_up_loads_weigh_the_string_not_its_friction():
    """F-9_tubing's hole is vertical: its lower end's mass (the load its trip file models there)
    fitted one pull ahead scores 1.03 % from the sixth pull (measured), the tubing alone with its
    friction factor fitted 2.58 %: the first at most half the second, which the factor fitted in
    place of the lower end fails."""
    from hookload.field.forecast import FIRST_SCORED_PULL, one_pull_ahead, prepared
    from hookload.field.scoring import score

    trip = load_trip(TRIPS / "F-9_tubing.toml")
    assert trip.calibrate == ("bha_linear_mass",) and trip.string[0].bha
    tubing_alone = dataclasses.replace(trip, string=trip.string[1:], calibrate=("cased_hole",))
    scores = {}
    for name, fitted in (("lower end", trip), ("factor", tubing_alone)):
        forecasts = one_pull_ahead(prepared(fitted), [])
        scores[name] = score([f.compared for f in forecasts[FIRST_SCORED_PULL - 1:]]).steady_rms_percent
    print(scores)
    assert 2.0 * scores["lower end"] <= scores["factor"]


def test_a_fitted_weight_is_weighed_against_the_tubular_files_and_its_tolerance():
    """The report's words on a fitted section mass: F-4's 7 in tubing, fitted with its trip in,
    weighs 12.5 % less than the tubular file's plain body, beyond API 5CT's tolerance; at the file's
    mass the words say within it; a trip that fits no section mass gets none."""
    from hookload.field.report import fitted_weight_words

    trip = load_trip(TRIPS / "F-4.toml")
    pulls, _ = find_pulls(trip)
    fit = calibrate(trip, pulls[:12], ("cased_hole", "section_linear_mass"))
    words = fitted_weight_words(trip, fit)
    print(words)
    assert "of the trip file's 42 kg/m: beyond the mass tolerance of API 5CT tubulars" in words
    at_file = dataclasses.replace(fit, values={**fit.values, "section_linear_mass": 42.0})
    assert "+0.0 % of the trip file's 42 kg/m: within the mass tolerance" in fitted_weight_words(trip, at_file)
    f7 = load_trip(TRIPS / "F-7.toml")
    assert fitted_weight_words(f7, calibrate(f7, find_pulls(f7)[0][:6], f7.calibrate)) == ""


@pytest.mark.parametrize("standard_errors, load_kN, words", [
    (2.1, -3.3, "carries the factor out of the range"), (0.03, 17.2, "not determined by these strokes"),
    (3.0, 0.5, "trend with depth, not their level"), (0.4, 1.8, "do not put the factor outside the range")])
def test_the_missing_load_paragraph_names_what_puts_the_factor_out(standard_errors, load_kN, words):
    """Each of the four cases of a factor and the load its range's end leaves (1 kN standard error),
    each beyond SURELY_OUT standard errors or not, gets its own words."""
    from hookload.field.report import MissingLoad

    text = MissingLoad(0.1, standard_errors, load_kN * 1e3, 1e3).describe(False)
    assert words in text and f"{standard_errors:.1f} of its standard errors" in text
    assert "string's weight as read" not in text   # no weight given: nothing said of it


@pytest.mark.parametrize("load_kN, weight_kN, words", [
    (-3.3, 240.0, "-1.4 % of the string's weight as read (240 kN): within the mass tolerance"),
    (17.2, 140.0, "+12.3 % of the string's weight as read (140 kN): beyond the mass tolerance"),
    (-10.0, 240.0, "-4.2 % of the string's weight as read (240 kN): beyond the mass tolerance")])
def test_the_missing_load_is_weighed_against_the_tubulars_mass_tolerance(load_kN, weight_kN, words):
    """The load the range's end leaves, as a share of the string's weight as read: within API
    5CT's -3.5 / +6.5 % tolerance on a tubular's mass a string lighter or heavier than nominal
    carries it; beyond, not the tubulars' weight alone."""
    from hookload.field.report import MissingLoad

    text = MissingLoad(0.1, 2.1, load_kN * 1e3, 1e3, weight_kN * 1e3).describe(False)
    assert words in text


def test_a_stroke_left_out_for_pumping_is_measured_against_the_model_with_the_flow():
    """F-4_stands pulls its seventh stroke pumping 1462 L/min (left out of the fit and the
    forecasts): predicted at the fit with the logged flow (the annulus flow forces), the model
    reads it far below the log, several times the fit's residual RMS; the same stroke with the
    log lowered by that much reads within it, and the report's sentence says which."""
    from hookload.field.calibration import fitted_with
    from hookload.field.pulls import all_pulls, left_out
    from hookload.field.report import PUMPED_RMS, pumped_strokes, pumped_words

    trip = load_trip(TRIPS / "F-4_stands.toml")
    pulls, slips = find_pulls(trip)
    calibration = calibrate(trip, pulls, trip.calibrate, together=fitted_with(trip))
    left = left_out(trip, all_pulls(trip)[0])
    pumped = pumped_strokes(calibration, left, slips)
    print(pumped_words(pumped, calibration.rms_N))
    assert [p.number for p in pumped] == [7] and pumped[0].flow_L_per_min > 1400.0
    assert pumped[0].error_N < -PUMPED_RMS * calibration.rms_N
    assert "the pumps bring a load the physics does not carry" in pumped_words(pumped, calibration.rms_N)
    stroke = next(entry.pull for entry in left if entry.pull.number == 7)
    load = trip.log.channels["hook_load"].copy()
    load[stroke.start:stroke.end + 1] += pumped[0].error_N
    lowered = dataclasses.replace(trip, log=dataclasses.replace(trip.log, channels={**trip.log.channels,
                                                                                     "hook_load": load}))
    again = pumped_strokes(dataclasses.replace(calibration, trip=dataclasses.replace(calibration.trip,
                                                                                        log=lowered.log)), left, slips)
    assert abs(again[0].error_N) < 1.0   # N: the stroke's figure moves by the load added to all its samples (0 measured)
    assert abs(again[0].error_N) < calibration.rms_N
    assert "the model's flow forces carry them" in pumped_words(again, calibration.rms_N)
