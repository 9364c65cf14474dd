"""Observations 1-9 of the thesis and the numeric targets 1-11, each a :class:`Row` measured on the
18 tests' traces."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .traces import PEAK_POSITIONS_M, SLACK_LOW_N, SLACK_PLATEAU_N, Trace
from .variants import DAMPING_TESTS

PEAK_PROMINENCE_N = 5.0       # a peak must stand this far above the steady mean
PEAK_OFFSET_M = 0.10          # and lie this near its table-6 position (target 5)
SLACK_MIN_S = 1.0             # target 8: a low plateau lasts at least this long (s)
SLACK_SHOWN = (4, 5)                         # 5.3.2, figures 21, 22
SLACK_ABSENT_CIRCULATING = (6, 10, 11, 12)   # figure 23; 5.3.3, figure 28
DRY_TESTS = (1, 2, 3, 7, 8, 9, 13, 14, 15)     # no circulation, no plateau reported (5.3.1, 5.3.3)
CIRCULATION_PAIRS = ((1, 4), (2, 5), (3, 6), (7, 10), (8, 11), (9, 12), (13, 16), (14, 17), (15, 18))
WASHOUT_TRAVEL_M = (1.5, 2.6)   # target 9: the string travel over which the long washout acts (m)


@dataclass
class Row:
    """One line of the report: what the thesis says, what we get, the tolerance, the verdict."""

    key: str
    quantity: str
    thesis: str
    ours: str
    tolerance: str
    passed: bool
    role: str = "validation"
    note: str = ""


def row_verdicts(t: dict[int, Trace]) -> dict[str, bool]:
    """Whether each observation and target holds on one set of the 18 tests' traces."""
    targets = numeric_targets(t)
    return {row.key: row.passed for row in observations(t, targets) + targets}


def seed_counts(verdicts: dict[int, dict[str, bool]]) -> dict[str, int]:
    """``{row: for how many seeds it holds}`` from ``{seed: {row: holds}}``."""
    keys = next(iter(verdicts.values()))
    return {key: sum(rows[key] for rows in verdicts.values()) for key in keys}


def circulating_means_ordered(mean: dict[int, float]) -> bool:
    """T4: test 5's mean above test 4's, test 6's within 3 N of test 5's (observation 4)."""
    return mean[5] > mean[4] and abs(mean[6] - mean[5]) <= 3.0


def drag_small(trace: Trace) -> tuple[bool, float, float]:
    """T11 on test 4's trace: whether the mean drag over the steady window (N) is 0.06-6 N in
    size (a tenth to ten times the thesis's -0.6 N) and below 5 % of the mean friction (N);
    with both means."""
    drag = float(trace.drag[trace.steady].mean())
    friction = float(trace.friction[trace.steady].mean())
    return 0.06 <= abs(drag) <= 6.0 and abs(drag) < 0.05 * abs(friction), drag, friction


def format_values(values, unit="N", digits=1) -> str:
    return ", ".join(f"{v:.{digits}f}" for v in values) + (f" {unit}" if unit else "")


def peak_placement(t: dict[int, Trace]) -> tuple[float, int, int]:
    """Target 5 on the tests in ``t``: the largest distance (m) of a found peak from its table-6
    position, how many peaks stand at least ``PEAK_PROMINENCE_N`` above their test's mean, of how many."""
    offsets, prominent = [], []
    for tr in t.values():
        mean = tr.steady_mean()
        for (position, _, load), target in zip(tr.peaks(), PEAK_POSITIONS_M):
            offsets.append(abs(position - target))
            prominent.append(load - mean >= PEAK_PROMINENCE_N)
    return max(offsets), sum(prominent), len(prominent)


def peaks_placed(offset: float, prominent: int, total: int) -> bool:
    """Target 5 from :func:`peak_placement`'s numbers: every peak near its position and prominent."""
    return offset <= PEAK_OFFSET_M and prominent == total


def ringing(t: dict[int, Trace]) -> tuple[dict[int, float], bool]:
    """Target 7: the spread after peak 4 of tests 1-3 and 7-9 (N), and whether it grows strictly
    with speed in both series."""
    spread = {n: t[n].std_after_peak4() for n in DAMPING_TESTS}
    return spread, spread[1] < spread[2] < spread[3] and spread[7] < spread[8] < spread[9]


def numeric_targets(t: dict[int, Trace]) -> list[Row]:
    """Targets 1-11 of the validation issue, each measured on the traces."""
    mean = {n: tr.steady_mean() for n, tr in t.items()}
    rows = []
    dry = [mean[1], mean[2], mean[3]]
    rows.append(Row("T1", "mean steady hook load, tests 1, 2, 3", "140 N each", format_values(dry), "+/- 5 N",
                    all(abs(m - 140.0) <= 5.0 for m in dry), "calibration (test 1)",
                    "tests 2 and 3 differ from test 1 only by the viscous friction of the BHA in the 52 mm "
                    "section (T9's calibration)"))
    rows.append(Row("T2", "mean steady hook load, test 4", "125-130 N", format_values([mean[4]]), "+/- 3 N",
                    122.0 <= mean[4] <= 133.0, "calibration"))
    lowered = [mean[c] < mean[d] for d, c in CIRCULATION_PAIRS]
    rows.append(Row("T3", "circulation lowers the mean (9 pairs)", "yes, all 9",
                    f"{sum(lowered)} of 9 (" + ", ".join(f"{d}->{c}: {mean[c] - mean[d]:+.1f}" for d, c in CIRCULATION_PAIRS) + " N)",
                    "all", all(lowered)))
    rows.append(Row("T4", "test 5 mean above test 4; test 6 within 3 N of test 5", "yes",
                    f"5-4: {mean[5] - mean[4]:+.1f} N, 6-5: {mean[6] - mean[5]:+.1f} N", "> 0; <= 3 N",
                    circulating_means_ordered(mean)))
    offset, prominent, total = peak_placement(t)
    rows.append(Row("T5", "peaks at 1.03, 2.38, 3.07, 4.17 m, every test", "table 6",
                    f"largest offset {offset:.3f} m; {prominent} of {total} peaks >= {PEAK_PROMINENCE_N:g} N above the mean",
                    f"{PEAK_OFFSET_M:g} m", peaks_placed(offset, prominent, total),
                    note="restriction positions are placed from table 6 (an input), heights assumed"))
    release = []
    for n, tr in t.items():
        peaks = tr.peaks()
        _, t4, load4 = peaks[3]
        after = (tr.time > t4) & (tr.time <= t4 + 1.0)
        release.append(load4 >= max(p[2] for p in peaks) and tr.hook_load[after].min() < mean[n])
    rows.append(Row("T6", "peak 4 the highest, then below the mean within 1 s", "every test",
                    f"{sum(release)} of 18 tests", "all", all(release),
                    note="follows from the assumed restriction heights (peak 4's the highest)"))
    spread, growing = ringing(t)
    rows.append(Row("T7", "std of hook load 2 s after peak 4 grows with speed", "20 < 40 < 60 Hz",
                    f"tests 1-3: {format_values([spread[1], spread[2], spread[3]])}; 7-9: {format_values([spread[7], spread[8], spread[9]])}",
                    "strictly growing", growing, "calibration (damping)",
                    "the top-spring damping is chosen where T5 and T7 both hold (\"The damping: T5 against T7\")"))
    slack = {n: tr.longest_slack() for n, tr in t.items()}
    lowest = {n: float(tr.hook_load[tr.steady].min()) for n, tr in t.items()}
    dry = max(slack[n] for n in DRY_TESTS)
    rows.append(Row("T8", f"low plateau (hook load <= {SLACK_LOW_N:g} N for >= {SLACK_MIN_S:g} s at full speed, "
                    "string ahead of the block in it)", "in tests 4, 5; not in 6, 10-12 nor dry",
                    "longest: " + ", ".join(f"{n}: {slack[n]:.2f} s" for n in (4, 5, 6, 10, 11, 12))
                    + f", dry tests at most {dry:.2f} s; lowest full-speed load: "
                    + ", ".join(f"{n}: {lowest[n]:.0f}" for n in (4, 5)) + " N",
                    "as expected", all(slack[n] >= SLACK_MIN_S for n in SLACK_SHOWN)
                    and all(slack[n] < SLACK_MIN_S for n in SLACK_ABSENT_CIRCULATING + DRY_TESTS),
                    note=f"the plateau level {SLACK_PLATEAU_N:g} N is the thesis's own (Appendix A), not 0 N; "
                    "tests 16-18 are not judged (the thesis does not report them): "
                    + ", ".join(f"{n}: {slack[n]:.2f} s" for n in (16, 17, 18))))
    mid = {n: t[n].travel_mean(*WASHOUT_TRAVEL_M) for n in (1, 2, 3, 7, 8, 9)}
    rows.append(Row("T9", "long washout, dry: mean over travel 1.5-2.6 m vs no washout",
                    "8 < 2, 9 < 3; |7 - 1| <= 3 N",
                    f"8-2: {mid[8] - mid[2]:+.1f}, 9-3: {mid[9] - mid[3]:+.1f}, 7-1: {mid[7] - mid[1]:+.1f} N",
                    "as stated", mid[8] < mid[2] and mid[9] < mid[3] and abs(mid[7] - mid[1]) <= 3.0,
                    "calibration (tests 1 and 7)",
                    "the BHA's viscous friction in the 52 mm section is fitted to put 1 - 7 at -1.5 N, the middle "
                    "of the 3 N; 8 < 2 and 9 < 3 then follow from friction growing with speed"))
    short = [mean[13] - mean[1], mean[14] - mean[2], mean[15] - mean[3]]
    rows.append(Row("T10", "short washout, tests 13-15 vs 1-3", "within 3 N",
                    format_values(short), "3 N", all(abs(d) <= 3.0 for d in short)))
    small, drag, friction = drag_small(t[4])
    rows.append(Row("T11", "mud drag on the string, test 4", "about -0.6 N (eq. 9), small next to friction",
                    f"{drag:.3f} N (friction {friction:.1f} N)", "0.06-6 N in size; < 5 % of friction",
                    small))
    return rows


def observations(t: dict[int, Trace], targets: list[Row]) -> list[Row]:
    """Observations 1-9 (docs/lab_facts.md), each judged by the targets that measure it and, where a
    target does not cover it, by its own measure."""
    verdict = {r.key: r.passed for r in targets}
    one = t[1]
    start = one.time[np.argmax(one.block_velocity > 0)]
    accelerating = (one.time >= start) & (one.time <= start + 3.0)
    first_peak = float(one.hook_load[accelerating].max())
    s = one.steady
    correlation = float(np.corrcoef(one.hook_load[s], one.string_velocity[s])[0, 1])
    no_first_peak = first_peak < one.peaks()[3][2]
    four = t[4]
    half = four.travel[four.steady].mean()
    rising = four.hook_load[four.steady & (four.travel > half)].mean() > four.hook_load[four.steady & (four.travel <= half)].mean()
    return [
        Row("O1", "tests 1-3: ~140 N, no first high peak, load up when string slows",
            "yes", f"T1; start-up max {first_peak:.0f} N < peak 4; corr(load, string velocity) = {correlation:+.2f}",
            "T1 and both", verdict["T1"] and no_first_peak and correlation < 0, "calibration (test 1)"),
        Row("O2", "four peaks at table-6 positions, peak 4 highest with a low after", "yes", "T5, T6",
            "T5 and T6", verdict["T5"] and verdict["T6"],
            note="follows from the inputs: restrictions placed at table 6's positions with assumed heights"),
        Row("O3", "faster pull, more oscillation after a peak", "yes", "T7", "T7", verdict["T7"], "calibration (T7)"),
        Row("O4", "circulation lowers the mean; 40 Hz a little above 20 Hz; rises during the pull", "yes",
            f"T2, T3, T4; test 4 second half above first: {'yes' if rising else 'no'}", "all",
            verdict["T2"] and verdict["T3"] and verdict["T4"] and rising, "validation",
            "its first part, T2, is the calibration"),
        Row("O5", "20, 40 Hz circulating: low constant hook load (\"slack wire\"), string outruns the block",
            "yes (tests 4, 5)", "T8",
            "T8", verdict["T8"]),
        Row("O6", "expansion 1 circulating: no low plateau", "yes", "T8 (tests 10-12)", "T8",
            all(t[n].longest_slack() < SLACK_MIN_S for n in (10, 11, 12))),
        Row("O7", "expansion 1 dry: lower mean over 1.5-2.6 m at 40, 60 Hz, none at 20 Hz", "yes", "T9", "T9",
            verdict["T9"], "calibration (T9)"),
        Row("O8", "expansion 2 has no visible effect", "yes", "T10", "T10", verdict["T10"]),
        Row("O9", "eq. 9 drag tiny; the flow force on the BHA is missing", "yes", "T11", "T11", verdict["T11"]),
    ]
