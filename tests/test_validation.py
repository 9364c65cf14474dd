"""The validation report against the laboratory, regenerated from scratch: every row is a test.

Rows the physics does not reproduce are expected failures with the reason; they are strict, so
a change that makes one pass shows up and the report's text must be revisited.
"""
import json
from pathlib import Path

import numpy as np
import pytest

from hookload.cli import main
from hookload.validation.field_case import field_budget, field_signature
from hookload.validation.report import build_report
from hookload.validation.rig import Rig, outrun_limits
from hookload.validation.targets import SLACK_MIN_S, peak_placement, peaks_placed, ringing, row_verdicts, seed_counts
from hookload.validation.traces import PEAK_POSITIONS_M, SLACK_LOW_N, SLACK_PLATEAU_N, Trace, load_traces, traces_in
from hookload.validation.variants import DAMPING_TESTS, DAMPING_VARIANTS, SEEDS, damping_runs, load_seeded_traces

NOT_REPRODUCED = {
    "O5": "the flow force on the BHA stays below its friction: no low plateau in tests 4, 5 (see T8)",
    "T8": "the flow force on the BHA stays below its friction: no low plateau in tests 4, 5",
}
SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
ROWS = ["O1", "O2", "O3", "O4", "O5", "O6", "O7", "O8", "O9",
        "T1", "T2", "T3", "T4", "T5", "T6", "T7", "T8", "T9", "T10", "T11", "F1"]


@pytest.fixture(scope="session")
def validation_dir(tmp_path_factory, native_fmu_dir):
    """The validation run with the native FMUs, which the master steps in C: their traces are the
    pythonfmu FMUs' bit for bit in every distinct set-up the scenarios ship (test_native_fmus.py),
    so the report is the same, in a fraction of the time."""
    out = tmp_path_factory.mktemp("validation")
    status = main(["validate", "--out", str(out), "--fmu-dir", str(native_fmu_dir), "--native", "--jobs", "2",
                   "--no-progress", "--strict"])
    assert (out / "README.md").is_file()
    assert status == (0 if all(row.passed for row in build_report(out / "runs", out).rows) else 1)
    return out


@pytest.fixture(scope="session")
def report(validation_dir):
    return build_report(validation_dir / "runs", validation_dir)


def test_every_shipped_scenario_passes_its_regression_checks(validation_dir):
    """The runs behind the report are the shipped scenarios, each against its shipped
    regression reference with the limits of its file."""
    shipped = sorted(path.stem for path in SCENARIOS.glob("*.toml"))
    summaries = {path.parent.name: json.loads(path.read_text()) for path in (validation_dir / "runs").glob("*/summary.json")}
    assert sorted(summaries) == shipped
    for name, summary in summaries.items():
        failed = [c["name"] for c in summary["checks"] if not c["informational"] and c["status"] != "pass"]
        assert summary["status"] == "pass" and not failed, f"{name}: {failed}"


def test_field_budget_explains_the_first_peak(validation_dir):
    """The parameters account for the field trace: the load at rest, and a first peak that stays
    below the bound of static friction plus string and block inertia."""
    budget = field_budget(Path("scenarios/field_mme2012_one_stand.toml"))
    _, measured = field_signature(validation_dir / "runs" / "field_mme2012_one_stand" / "trace.csv")
    assert measured["initial_kN"] == pytest.approx(budget["at_rest_kN"], rel=1e-3)
    bound = budget["hoisting_factor"] * (budget["static_minus_kinetic_kN"] + budget["mass_times_acceleration_kN"])
    assert 0.0 < measured["first_peak_kN"] - measured["steady_kN"] < bound
    assert measured["steady_kN"] == pytest.approx(budget["steady_estimate_kN"], rel=0.1)


@pytest.mark.parametrize("key", [
    pytest.param(key, marks=pytest.mark.xfail(strict=True, reason=NOT_REPRODUCED[key])) if key in NOT_REPRODUCED
    else key for key in ROWS])
def test_row(report, key):
    row = report.row(key)
    assert row.passed, f"{row.key} {row.quantity}: ours {row.ours}, thesis {row.thesis}, tolerance {row.tolerance}"


def test_report_names_every_row_and_figure(report, tmp_path):
    assert [r.key for r in report.rows] == ROWS
    assert len(report.figures) == 3
    assert [r.key for r in report.calibration_rows()] == ["O1", "O3", "O7", "T1", "T2", "T7", "T9"]


def test_every_failing_row_says_why(report, validation_dir):
    text = (validation_dir / "README.md").read_text()
    for row in report.rows:
        if not row.passed:
            assert row.key in report.reasons, row.key
            assert f"- **{row.key}** ({row.quantity}): {report.reasons[row.key]}" in text


def test_report_reads_the_calibrated_values_from_the_scenario_files(report, validation_dir):
    rig = Rig.read(SCENARIOS)
    lab = (SCENARIOS / "common" / "lab_rig.toml").read_text()
    wet = (SCENARIOS / "common" / "lab_circulating.toml").read_text()
    assert f"mu_kinetic_bha = {rig.mu_bha_dry:g}" in lab and f"mu_kinetic_bha = {rig.mu_bha_wet:g}" in wet
    assert f"top_spring_damping = {rig.damping:g}" in lab
    text = (validation_dir / "README.md").read_text()
    assert f"({rig.mu_bha_dry:.3f}, on test 1's mean" in text and f"({rig.mu_bha_wet:.3f}, on test 4's mean" in text
    assert f'annulus_sections = "3.21, 4.12, 0.052, 1.0, {rig.section_friction_per_speed:.3f}"' in lab
    assert f"(beta = {rig.section_friction_per_speed:.3f} s/m" in text


def test_annulus_hydraulics_section_reads_the_rig(report, validation_dir):
    """The scenarios' eccentricity and drag model, and the BHA's mud forces by variant: the
    eccentric annulus lowers the pressure force, the wall shear exceeds eq. 9's drag."""
    rig = Rig.read(SCENARIOS)
    assert (rig.eccentricity, rig.drag_model) == (1.0, 2)
    for row in rig.hydraulics:
        assert abs(row.section_eccentric) < abs(row.section_concentric)
        assert abs(row.annulus_eccentric) < abs(row.annulus_concentric)
        assert abs(row.drag_wall_shear) > abs(row.drag_eq9)
    text = (validation_dir / "README.md").read_text()
    assert "## Annulus hydraulics (T4, T11)\n\n" + report.hydraulics in text


def test_committed_report_is_what_validate_makes(validation_dir):
    """docs/validation/README.md is exactly the report regenerated from scratch: nothing in it
    varies from run to run (no timings, dates or versions)."""
    committed = (SCENARIOS.parent / "docs" / "validation" / "README.md").read_text()
    assert (validation_dir / "README.md").read_text() == committed


def _trace(load, string_velocity=None, block_velocity=None, dt=0.01):
    n = len(load)
    time = np.arange(n) * dt
    travel = np.linspace(0.0, 4.9, n)
    block = np.asarray(block_velocity if block_velocity is not None else np.full(n, 0.12), float)
    return Trace(1, time, np.asarray(load, float), travel,
                            np.asarray(string_velocity if string_velocity is not None else np.full(n, 0.12), float),
                            block, np.zeros(n), np.zeros(n))


def test_peak_finder_locates_and_misses_peaks():
    n = 4901
    load = np.full(n, 140.0)
    travel = np.linspace(0.0, 4.9, n)
    for position in PEAK_POSITIONS_M:
        load[np.argmin(np.abs(travel - position))] = 170.0
    found = _trace(load).peaks()
    assert [round(p[0], 2) for p in found] == list(PEAK_POSITIONS_M)
    shifted = np.roll(load, 200)        # every peak 0.2 m later: outside the 0.10 m tolerance
    offsets = [abs(p[0] - q) for p, q in zip(_trace(shifted).peaks(), PEAK_POSITIONS_M)]
    assert min(offsets) > 0.10


def test_slack_detector_needs_a_low_plateau_long_enough_with_the_string_ahead():
    n = 1000
    load = np.full(n, 127.5)
    load[300:420] = SLACK_PLATEAU_N          # 1.2 s on the thesis's plateau
    load[600:680] = SLACK_PLATEAU_N          # 0.8 s: too short
    faster = np.full(n, 0.12)
    faster[[300, 600]] = 0.2                             # the string outruns the block as each begins
    found = _trace(load, string_velocity=faster)
    assert found.slack_intervals() == pytest.approx([1.2, 0.8])
    assert found.longest_slack() == pytest.approx(1.2)
    assert [d >= SLACK_MIN_S for d in found.slack_intervals()] == [True, False]
    assert _trace(load).slack_intervals() == []          # low, but the string never ahead of the block
    above = load.copy()
    above[300:420] = SLACK_LOW_N + 1.0        # nearer the mean than the plateau
    assert _trace(above, string_velocity=faster).longest_slack() == pytest.approx(0.8)


def test_slack_detector_ignores_the_load_once_the_block_stops():
    n = 1000
    load = np.full(n, 127.5)
    load[850:] = 20.0                                    # the last 1.5 s, at rest
    block = np.full(n, 0.12)
    block[850:] = 0.0
    faster = np.full(n, 0.12)
    faster[850] = 0.2
    assert _trace(load, string_velocity=faster, block_velocity=block).slack_intervals() == []


def test_outrun_limits_are_the_pump_flow_over_each_hole():
    """q / A_hole with q = 37 L/min (thesis 5.1): 0.264 m/s in the 54.5 mm annulus (the thesis's
    own 5.1 value), 0.291 m/s in the 52 mm section, 0.117 m/s in the 82 mm washout."""
    flow, limits = outrun_limits(SCENARIOS)
    assert flow == pytest.approx(0.000617)
    assert {name: round(v, 3) for name, (_, v) in limits.items()} == {
        "annulus": 0.264, "52 mm section": 0.291, "washout": 0.117}


def test_seed_counts_count_each_seed_on_its_own_verdicts():
    verdicts = {1: {"T5": True, "T7": False}, 2: {"T5": True, "T7": True}, 3: {"T5": False, "T7": False}}
    assert seed_counts(verdicts) == {"T5": 2, "T7": 1}


def test_every_row_is_judged_on_every_seed(validation_dir, report):
    """All 18 tests ran with every seed, the seeds change the traces, and a row passes only if it
    holds for all five."""
    runs = validation_dir / "runs"
    traces = load_traces(runs)
    seeded = load_seeded_traces(runs, traces)
    assert sorted(seeded) == list(SEEDS)
    assert all(sorted(t) == list(range(1, 19)) for t in seeded.values())
    for seed in SEEDS[1:]:
        assert not np.array_equal(seeded[seed][1].hook_load, traces[1].hook_load)
    counts = seed_counts({seed: row_verdicts(t) for seed, t in seeded.items()})
    assert set(counts) == set(ROWS) - {"F1"}
    for row in report.rows:
        if row.key in counts:
            assert f"holds for {counts[row.key]} of {len(SEEDS)} seeds" in row.ours
            assert row.passed == (counts[row.key] == len(SEEDS))


def test_damping_table_judges_each_variant_on_its_own_runs(validation_dir):
    """Every damping variant ran at every seed with its own settings (the traces differ from the
    shipped ones), and each line's counts are the T5/T7 verdicts of its own runs; the shipped
    line agrees with the T5 and T7 rows, which are judged on the 18 tests."""
    runs = validation_dir / "runs"
    traces = load_traces(runs)
    seeded = load_seeded_traces(runs, traces)
    variants = damping_runs(runs, seeded)
    assert sorted(variants) == sorted(["shipped", *DAMPING_VARIANTS])
    text = (validation_dir / "README.md").read_text()
    lines = [line for line in text.splitlines() if line.startswith("| ") and "peaks prominent" in line]
    assert len(lines) == len(variants)
    for line, (name, by_seed) in zip(lines, variants.items()):
        assert sorted(by_seed) == list(SEEDS)
        if name != "shipped":
            assert not np.array_equal(by_seed[1][3].hook_load, traces[3].hook_load)
        verdicts = [(peaks_placed(*peak_placement(t)), ringing(t)[1])
                    for t in by_seed.values()]
        cells = [cell.strip() for cell in line.split("|")]
        assert cells[5] == f"{sum(v[0] for v in verdicts)} of {len(verdicts)}", line
        assert cells[7] == f"{sum(v[1] for v in verdicts)} of {len(verdicts)}", line
    assert "(shipped)" in lines[0]
    counts = seed_counts({seed: row_verdicts(t) for seed, t in seeded.items()})
    assert lines[0].split("|")[7].strip() == f"{counts['T7']} of {len(SEEDS)}"


def test_damping_variants_are_what_their_folders_hold(validation_dir):
    """A variant's run used its settings: the in-time fluctuation differs from the rough wall at
    the same damping, and 10 N s/m rings more after peak 4 than 30 N s/m."""
    runs = validation_dir / "runs"
    assert set(DAMPING_VARIANTS["in_time"]) == {"friction_noise_length", "friction_noise_interval"}
    in_time = traces_in(runs / "in_time" / "seed1", DAMPING_TESTS)
    shipped = traces_in(runs, DAMPING_TESTS)
    assert not np.array_equal(in_time[1].hook_load, shipped[1].hook_load)
    low, high = (traces_in(runs / name / "seed1", DAMPING_TESTS) for name in ("damping10", "damping30"))
    assert low[3].std_after_peak4() > high[3].std_after_peak4()
