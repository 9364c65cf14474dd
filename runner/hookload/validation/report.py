"""Validation against the laboratory: the observations of the thesis (5.3, collected in
``docs/lab_facts.md``) and the numeric targets derived from them, measured on the traces of the
18 test scenarios and the field case.

Which observations calibrate and which validate is stated in ``scenarios/common/`` and in each
row: the BHA's viscous friction in the 52 mm section is fitted to observation 7 (target 9, tests
1 and 7), its dry kinetic friction to target 1 on test 1 only, its wet friction to target 2 on
test 4 only (:mod:`hookload.validation.calibration` refits all three); every other row is a prediction.  The report reads the rig's values from the scenario files and states, for every
failing row, why it fails.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from hookload_physics import DEFAULTS, HookLoadModel, drawworks  # noqa: E402
from hookload_physics.kernel import eccentric_turbulent_factor  # noqa: E402

from ..atomic import write_text  # noqa: E402
from ..scenarios.loading import parse  # noqa: E402

PEAK_POSITIONS_M = (1.03, 2.38, 3.07, 4.17)   # thesis table 6
PEAK_SEARCH_M = 0.25          # half-width of the travel window searched for each peak
PEAK_PROMINENCE_N = 5.0       # a peak must stand this far above the steady mean
PEAK_OFFSET_M = 0.10          # and lie this near its table-6 position (target 5)
# Target 8, the "slack wire" of tests 4 and 5 (docs/lab_facts.md): the thesis shows a plateau, not
# a reading near 0 N.  Its level is the thesis's 90 N (Appendix A, `sum_HKL = 90`), against a
# circulating mean of 125-130 N (5.3.2); a sample counts as low when it is nearer the plateau
# than the mean's lower end, i.e. at or below their midpoint.  The plateau spans at least two of
# the thesis's 1 Hz samples (`posMax` to `posMin`), so it lasts at least 1 s.
SLACK_PLATEAU_N = 90.0
CIRCULATING_MEAN_LOW_N = 125.0
SLACK_LOW_N = (SLACK_PLATEAU_N + CIRCULATING_MEAN_LOW_N) / 2.0
SLACK_MIN_S = 1.0
SLACK_SHOWN = (4, 5)                         # 5.3.2, figures 21, 22
SLACK_ABSENT_CIRCULATING = (6, 10, 11, 12)   # figure 23; 5.3.3, figure 28
DRY_TESTS = (1, 2, 3, 7, 8, 9, 13, 14, 15)     # no circulation, no plateau reported (5.3.1, 5.3.3)
DRAG_MODEL_NAMES = {1: "thesis eq. 9", 2: "the wall shear of the gap flow"}   # parameter drag_model
# Every test is also run with these seeds of the friction fluctuation (`seed` in
# scenarios/common/lab_rig.toml; 1 is the shipped one), into runs/seed<N>/: a row passes only if
# it holds for every seed.
SEEDS = (1, 2, 3, 4, 5)
SEEDED_TESTS = tuple(range(1, 19))
# The top-spring damping is calibrated with T5 and T7 in view (scenarios/common/lab_rig.toml): the
# dry tests that T5 and T7 share a speed series in are also run, at every seed, with the damping on
# either side of the shipped value and with the friction fluctuation drawn in time as it was
# before the rough wall (renewed every 0.1 s), into runs/<variant>/seed<N>/.
DAMPING_TESTS = (1, 2, 3, 7, 8, 9)
DAMPING_VARIANTS = {
    "damping10": {"top_spring_damping": 10.0},
    "damping30": {"top_spring_damping": 30.0},
    "in_time": {"friction_noise_length": 0.0, "friction_noise_interval": 0.1},
}
CIRCULATION_PAIRS = ((1, 4), (2, 5), (3, 6), (7, 10), (8, 11), (9, 12), (13, 16), (14, 17), (15, 18))
SPEEDS_HZ = {1: 20, 2: 40, 3: 60}
WASHOUT_TRAVEL_M = (1.5, 2.6)   # target 9: the string travel over which the long washout acts (m)


@dataclass
class Trace:
    """One test's recorded signals (SI units) from ``trace.csv``."""

    test: int
    time: np.ndarray
    hook_load: np.ndarray
    travel: np.ndarray
    string_velocity: np.ndarray
    block_velocity: np.ndarray
    friction: np.ndarray
    drag: np.ndarray
    pressure: np.ndarray | None = None

    @classmethod
    def read(cls, test: int, path: Path) -> "Trace":
        frame = pd.read_csv(path, comment="#")
        column = lambda name: frame[name].to_numpy(dtype=float)  # noqa: E731
        return cls(test, column("time_s"), column("hook_load_N"), column("string_travel_m"),
                   column("string_top_velocity_m_per_s"), column("block_velocity_m_per_s"),
                   column("friction_force_N"), column("fluid_drag_force_N"),
                   column("flow_pressure_force_N"))

    @property
    def steady(self) -> np.ndarray:
        """Samples at full pulling speed, string travel 0.3 to 4.6 m (the mean-hook-load window)."""
        cruise = self.block_velocity.max()
        return (self.block_velocity >= 0.99 * cruise) & (self.travel > 0.3) & (self.travel < 4.6)

    def steady_mean(self) -> float:
        return float(self.hook_load[self.steady].mean())

    def travel_mean(self, low: float, high: float) -> float:
        """Mean hook load while the string travel is within [low, high] m."""
        window = (self.travel >= low) & (self.travel <= high)
        return float(self.hook_load[window].mean())

    def peaks(self) -> list[tuple[float, float, float]]:
        """(travel m, time s, hook load N) of the highest hook load near each table-6 position."""
        found = []
        for position in PEAK_POSITIONS_M:
            window = np.flatnonzero(np.abs(self.travel - position) <= PEAK_SEARCH_M)
            best = window[np.argmax(self.hook_load[window])]
            found.append((float(self.travel[best]), float(self.time[best]), float(self.hook_load[best])))
        return found

    def slack_intervals(self) -> list[float]:
        """Durations (s) of the low plateaus of target 8: runs of samples in the steady window
        with the hook load at or below ``SLACK_LOW_N`` during which the string's top moves
        faster than the block at least once (it outruns the block, 5.3.2)."""
        low = self.steady & (self.hook_load <= SLACK_LOW_N)
        ahead = self.string_velocity > self.block_velocity
        dt = float(np.median(np.diff(self.time)))
        durations = []
        edges = np.flatnonzero(np.diff(np.concatenate(([0], low.astype(int), [0]))))
        for begin, end in zip(edges[::2], edges[1::2]):
            if ahead[begin:end].any():
                durations.append((end - begin) * dt)
        return durations

    def longest_slack(self) -> float:
        return max(self.slack_intervals(), default=0.0)

    def std_after_peak4(self) -> float:
        """Standard deviation of the hook load in the 2 s after peak 4, N (target 7)."""
        _, t4, _ = self.peaks()[3]
        after = (self.time > t4) & (self.time <= t4 + 2.0)
        return float(self.hook_load[after].std())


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


@dataclass
class Report:
    rows: list[Row] = field(default_factory=list)
    figures: list[str] = field(default_factory=list)
    reasons: dict[str, str] = field(default_factory=dict)
    slack: str = ""
    hydraulics: str = ""
    damping: str = ""

    def row(self, key: str) -> Row:
        return next(r for r in self.rows if r.key == key)

    def calibration_rows(self) -> list[Row]:
        """Rows judged on a fitted quantity: not evidence."""
        return [r for r in self.rows if r.role.startswith("calibration")]

    def validation_rows(self) -> list[Row]:
        return [r for r in self.rows if not r.role.startswith("calibration")]


@dataclass(frozen=True)
class HydraulicsRow:
    """The mud's forces toward the exit on the BHA (N) with test 4's flow, the BHA sliding at
    ``speed`` (m/s): the pressure force with a concentric annulus and with the scenarios'
    eccentricity, in the 52 mm section and in the 54.5 mm annulus, and the drag of thesis eq. 9
    and of the wall shear in the 52 mm section."""

    speed: float
    section_concentric: float
    section_eccentric: float
    annulus_concentric: float
    annulus_eccentric: float
    drag_eq9: float
    drag_wall_shear: float


@dataclass(frozen=True)
class Rig:
    """The rig's fitted and assumed values as the scenario files state them, and the flow and
    friction forces on the BHA in the 52 mm section that they give (test 4's settings); the
    annulus hydraulics (eccentricity, drag model) and the BHA's mud forces by variant."""

    mu_bha_dry: float
    mu_bha_wet: float
    damping: float
    noise_length: float
    restriction_heights: tuple[float, ...]
    section_friction_per_speed: float
    buoyancy_lowering: float
    cruise_velocity: float
    flow_force_at_rest: float
    flow_force_moving: float
    bha_kinetic_friction: float
    eccentricity: float
    drag_model: int
    turbulent_eccentric_factor: float
    hydraulics: tuple[HydraulicsRow, ...]
    string_mass: float
    top_spring: float

    @property
    def critical_damping(self) -> float:
        """2 sqrt(k m) of the string (mass m, kg) on the top spring (k, N/m), N s/m (Den Hartog 1956, ch. 2)."""
        return 2.0 * math.sqrt(self.top_spring * self.string_mass)

    @property
    def mode_frequency(self) -> float:
        """sqrt(k / m) / (2 pi) of the string as one mass on the top spring, Hz."""
        return math.sqrt(self.top_spring / self.string_mass) / (2.0 * math.pi)

    @classmethod
    def read(cls, scenarios_dir: Path) -> "Rig":
        """From ``test01_20Hz.toml`` (dry) and ``test04_20Hz_circ.toml`` (wet), with what they extend."""
        dry = _parameters(Path(scenarios_dir) / "test01_20Hz.toml")
        wet_data = parse(Path(scenarios_dir) / "test04_20Hz_circ.toml").document.data
        wet = wet_data["components"]["hookload"]["parameters"]
        block = wet_data["components"]["block"]["parameters"]
        flow = wet_data["components"]["pump"]["parameters"]["flow_rate_setpoint"]
        heights = tuple(float(row.split(",")[2]) for row in dry["restrictions"].split(";"))
        beta = float(dry["annulus_sections"].split(",")[4])
        model = HookLoadModel(wet)
        n = model.string.count
        section_top = float(wet.get("annulus_sections", dry["annulus_sections"]).split(",")[0])
        into_section = np.full(n, float(model.string.top0[model.string.shoulder_element]) - section_top)
        cruise = block["velocity_per_hz"] * block["motor_frequency"]
        at_rest = model.element_loads(into_section, np.zeros(n), 0.0, flow)
        moving = model.element_loads(into_section, np.full(n, cruise), 0.0, flow)
        merged, dry_merged = {**DEFAULTS, **wet}, {**DEFAULTS, **dry}
        ratio = merged["mud_density"] / merged["steel_density"]
        eccentricity = float(merged["annulus_eccentricity"])
        section_diameter = float(wet.get("annulus_sections", dry["annulus_sections"]).split(",")[2])
        turbulent = float(eccentric_turbulent_factor(eccentricity, merged["bha_od"] / section_diameter))
        return cls(float(dry["mu_kinetic_bha"]), float(wet["mu_kinetic_bha"]), float(dry["top_spring_damping"]),
                   float(dry_merged["friction_noise_length"]), heights, beta, ratio, cruise,
                   float(at_rest.pressure[-1]), float(moving.pressure[-1]),
                   float((moving.mu_kinetic[-1] + moving.mu_viscous[-1] * cruise) * moving.normal[-1]), eccentricity, int(merged["drag_model"]),
                   turbulent, _hydraulics(wet, into_section, flow, cruise), float(model.string.mass.sum()),
                   float(dry_merged["top_spring_stiffness"]))


def _hydraulics(wet: dict, into_section: np.ndarray, flow: float, cruise: float) -> tuple[HydraulicsRow, ...]:
    """The BHA's mud forces (:class:`HydraulicsRow`) at rest and at the cruise speeds of 20, 40
    and 60 Hz, the BHA in the 52 mm section (``into_section``) or, at the start, in the annulus."""
    def bha(eccentricity: float, drag_model: int, displacement: np.ndarray, speed: float):
        model = HookLoadModel({**wet, "annulus_eccentricity": eccentricity, "drag_model": drag_model})
        loads = model.element_loads(displacement, np.full(displacement.size, speed), 0.0, flow)
        return float(loads.pressure[-1]), float(loads.drag[-1])

    eccentricity = float({**DEFAULTS, **wet}["annulus_eccentricity"])
    in_annulus = np.zeros(into_section.size)
    rows = []
    for speed in (0.0, cruise, 2.0 * cruise, 3.0 * cruise):
        section_concentric, drag_eq9 = bha(0.0, 1, into_section, speed)
        section_eccentric, drag_wall_shear = bha(eccentricity, 2, into_section, speed)
        rows.append(HydraulicsRow(speed, section_concentric, section_eccentric, bha(0.0, 1, in_annulus, speed)[0],
                                  bha(eccentricity, 1, in_annulus, speed)[0], drag_eq9, drag_wall_shear))
    return tuple(rows)


def outrun_limits(scenarios_dir: Path) -> tuple[float, dict[str, tuple[float, float]]]:
    """The fastest the flow can carry the string ahead of the block, by hole around the BHA:
    ``(q m3/s, {name: (hole diameter m, q / A_hole m/s)})`` (docs/lab_facts.md, "slack wire").

    Continuity of an incompressible mud: moving at v toward the exit, the BHA leaves A_hole v of
    room behind it each second; of the pump's flow q (thesis 5.1) the rest, q - A_hole v, passes
    its gap relative to it.  The flow can push (higher pressure below the BHA than above) only
    while that rest flows toward the exit, so the string can outrun a block moving at v_block
    only if v_block < q / A_hole.  Diameters and q from test 4 (annulus, 52 mm section) and
    test 10 (washout)."""
    wet = _parameters(Path(scenarios_dir) / "test04_20Hz_circ.toml")
    washout = _parameters(Path(scenarios_dir) / "test10_20Hz_exp1_circ.toml")
    data = parse(Path(scenarios_dir) / "test04_20Hz_circ.toml").document.data
    flow = float(data["components"]["pump"]["parameters"]["flow_rate_setpoint"])
    diameters = {"annulus": float({**DEFAULTS, **wet}["hole_diameter"]),
                 "52 mm section": float(wet["annulus_sections"].split(",")[2]),
                 "washout": float(washout["annulus_sections"].split(",")[2])}
    return flow, {name: (d, flow / (np.pi / 4.0 * d ** 2)) for name, d in diameters.items()}


def _parameters(path: Path) -> dict:
    return parse(path).document.data["components"]["hookload"]["parameters"]


def load_traces(runs_dir: Path) -> dict[int, Trace]:
    """The 18 tests' traces from a batch's output folder (``runs_dir/testNN_*/trace.csv``)."""
    return traces_in(runs_dir, range(1, 19))


def traces_in(folder: Path, tests) -> dict[int, Trace]:
    """The traces of ``tests`` from ``folder/testNN_*/trace.csv``."""
    folders = {int(f.name[4:6]): f for f in sorted(Path(folder).glob("test[0-9][0-9]_*"))}
    missing = sorted(set(tests) - set(folders))
    if missing:
        raise FileNotFoundError(f"{folder}: no trace of test(s) {missing}")
    return {n: Trace.read(n, folders[n] / "trace.csv") for n in tests}


def load_seeded_traces(runs_dir: Path, traces: dict[int, Trace]) -> dict[int, dict[int, Trace]]:
    """``{seed: {test: Trace}}`` of ``SEEDED_TESTS``: seed 1 from ``traces``, the others from
    ``runs_dir/seed<N>/`` where ``hookload validate`` ran them."""
    seeded = {SEEDS[0]: {n: traces[n] for n in SEEDED_TESTS}}
    for seed in SEEDS[1:]:
        seeded[seed] = traces_in(Path(runs_dir) / f"seed{seed}", SEEDED_TESTS)
    return seeded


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


def _fmt(values, unit="N", digits=1) -> str:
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
    rows.append(Row("T1", "mean steady hook load, tests 1, 2, 3", "140 N each", _fmt(dry), "+/- 5 N",
                    all(abs(m - 140.0) <= 5.0 for m in dry), "calibration (test 1)",
                    "tests 2 and 3 differ from test 1 only by the viscous friction of the BHA in the 52 mm "
                    "section (T9's calibration)"))
    rows.append(Row("T2", "mean steady hook load, test 4", "125-130 N", _fmt([mean[4]]), "+/- 3 N",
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
                    f"tests 1-3: {_fmt([spread[1], spread[2], spread[3]])}; 7-9: {_fmt([spread[7], spread[8], spread[9]])}",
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
                    _fmt(short), "3 N", all(abs(d) <= 3.0 for d in short)))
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


def failure_reasons(t: dict[int, Trace], rig: Rig) -> dict[str, str]:
    """Why each row the model may fail fails, with the numbers behind it (shown for failing rows)."""
    mean = {n: tr.steady_mean() for n, tr in t.items()}
    pressure = {n: float(t[n].pressure[t[n].steady].mean()) for n in (4, 5, 6)}
    spread, _ = ringing(t)
    mid = {n: t[n].travel_mean(*WASHOUT_TRAVEL_M) for n in (1, 2, 3, 7, 8, 9)}
    _, drag, _ = drag_small(t[4])
    lowest = {n: float(t[n].hook_load[t[n].steady].min()) for n in SLACK_SHOWN}
    slack = max(t[n].longest_slack() for n in SLACK_SHOWN)
    reasons = {
        "T4": "circulation's lowering fades with speed (T3: " + ", ".join(
            f"{d}->{c}: {mean[c] - mean[d]:+.1f} N" for d, c in CIRCULATION_PAIRS[:3]) + ") because the flow "
            "force follows the mud's velocity relative to the string: over the steady window it is "
            f"{pressure[4]:+.1f}, {pressure[5]:+.1f}, {pressure[6]:+.1f} N in tests 4, 5, 6 (negative: toward the "
            "exit); at 60 Hz the string displaces more water than the pump delivers and the force turns "
            f"down-hole. Test 6 therefore lies {mean[6] - mean[5]:+.1f} N above test 5, where the thesis saw "
            "about the same mean.",
        "T7": f"in the model the ringing after peak 4 is the string on the top spring (damping {rig.damping:g} "
              f"N s/m) released from the restriction of peak 4 ({rig.restriction_heights[-1]:g} N, "
              f"assumed); its spread at seed 1 is {_fmt([spread[1], spread[2], spread[3]])} for tests "
              "1-3 and the same with the washout (tests 7-9), which the BHA has left by then; for how many seeds it "
              "grows with speed at this and other dampings, and how less damping moves the peaks of T5: \"The "
              "damping: T5 against T7\" above.",
        "T8": f"the model's lowest full-speed hook loads (test 4: {lowest[4]:.0f} N, test 5: {lowest[5]:.0f} N) "
              "are the ringing after a restriction lets go, below "
              f"{SLACK_LOW_N:g} N for at most {slack:.2f} s. The flow force on the BHA in the 52 mm section "
              f"(turbulent: Blasius on the 1.5 mm gap, times {rig.turbulent_eccentric_factor:.3f} for the annulus's "
              f"eccentricity {rig.eccentricity:g}) is {rig.flow_force_at_rest:.1f} N at rest and "
              f"{rig.flow_force_moving:.1f} N at {rig.cruise_velocity:g} m/s, against its friction of "
              f"{rig.bha_kinetic_friction:.1f} N (static equal to kinetic): it lowers the mean but cannot carry "
              "the string ahead of the block on its own. Missing is a force that, once the string runs ahead, holds the "
              "tension some 35-40 N down for a second or more and then lets it build again, such as the pressure "
              "below the BHA as a state fed by the pump through a compliance (Merritt 1967), within the "
              "continuity bound of \"The slack wire\" above.",
        "T9": "the long washout replaces the 52 mm section, which in a dry test acts only through the BHA's "
              f"viscous friction there (beta = {rig.section_friction_per_speed:g} s/m, calibrated on the 20 Hz pair "
              "of seed 1), so the lowering over 1.5-2.6 m grows with speed (" + ", ".join(
              f"{w}-{d}: {mid[w] - mid[d]:+.1f} N" for w, d in ((7, 1), (8, 2), (9, 3))) + "); with another seed of "
              "the friction fluctuation the lowering at 20 Hz leaves the 3 N of \"nearly no difference\" or that "
              "at 40 or 60 Hz vanishes.",
        "T11": f"the drag ({DRAG_MODEL_NAMES[rig.drag_model]}) with the rig's stated numbers gives {drag:.3f} N "
               "over test 4's steady window (the kernel's drag is checked by hand in tests/test_physics.py); "
               "the thesis quotes about -0.6 N from eq. 9 without stating all its inputs, so the difference "
               "cannot be traced.",
    }
    for observation, target in (("O3", "T7"), ("O4", "T4"), ("O5", "T8"), ("O7", "T9"), ("O9", "T11")):
        reasons[observation] = f"see {target}."
    return reasons


def hydraulics_section(t: dict[int, Trace], rig: Rig) -> str:
    """The annulus hydraulics of the circulating tests and what they do to T4 and T11 (Markdown)."""
    mean = {n: tr.steady_mean() for n, tr in t.items()}
    pressure = {n: float(t[n].pressure[t[n].steady].mean()) for n in (4, 5, 6)}
    _, drag, friction = drag_small(t[4])
    rows = "\n".join(
        f"| {h.speed:g} | {h.section_concentric:.2f} / {h.section_eccentric:.2f} | "
        f"{h.annulus_concentric:.2f} / {h.annulus_eccentric:.2f} | {h.drag_eq9:.3f} / {h.drag_wall_shear:.3f} |"
        for h in rig.hydraulics)
    cruise = {round(h.speed / rig.cruise_velocity): h for h in rig.hydraulics}
    fade_concentric = cruise[2].section_concentric - cruise[3].section_concentric
    fade_eccentric = cruise[2].section_eccentric - cruise[3].section_eccentric
    ratio = cruise[1].drag_wall_shear / cruise[1].drag_eq9
    return f"""The circulating tests take the BHA as lying on the low side of the inclined hole, its axis offset
by the whole radial clearance (`annulus_eccentricity` = {rig.eccentricity:g}, from the geometry), and the
mud's drag on the string as {DRAG_MODEL_NAMES[rig.drag_model]} (`drag_model` = {rig.drag_model}): tau_w =
f rho u|u| / 8 on the wetted surface, with the Darcy friction factor f of the same pressure drop
(Darcy-Weisbach), in place of eq. 9's Couette estimate mu u / (d_h - d_s). Both are set, with
their sources, in `scenarios/common/lab_rig.toml`; with a concentric annulus and eq. 9
(`annulus_eccentricity` = 0, `drag_model` = 1, the model's defaults) T4, and with it O4, and T11,
and with it O9, failed. The eccentric annulus lowers the gap flow's pressure drop at a given flow,
in laminar flow by 1 / (1 + 1.5 e^2) (Piercy, Hooper & Winny 1933; Bourgoyne et al. 1986) and in
turbulent flow by Haciislamoglu & Cartalos's correlation (1994, for a Newtonian mud), a factor
{rig.turbulent_eccentric_factor:.3f} round the BHA in the 52 mm section; that correlation is fitted up to
e = 0.95 and a diameter ratio of 0.9, the BHA's is 0.94 there and 0.90 in the annulus. The wet
friction of the BHA is fitted again on test 4 ({rig.mu_bha_wet:.3f}); the hydraulics do not act on the dry
one (no mud acts in a dry test), which is fitted on test 1 after the 52 mm section's viscous friction.

The BHA's mud forces toward the exit with test 4's flow (N), from the model's element loads:

| BHA speed, m/s | pressure force, 52 mm section: concentric / eccentric | pressure force, 54.5 mm annulus: concentric / eccentric | drag, 52 mm section: eq. 9 / wall shear |
|---|---|---|---|
{rows}

- **T4**: circulation's lowering fades with speed, because the flow force follows the mud's
  velocity relative to the string: over the steady window it is {pressure[4]:+.1f}, {pressure[5]:+.1f} and
  {pressure[6]:+.1f} N in tests 4, 5, 6 (negative: toward the exit). From 40 to 60 Hz the pressure force on
  the BHA in the 52 mm section falls by {fade_concentric:.1f} N in a concentric annulus and by
  {fade_eccentric:.1f} N in the eccentric one, so test 6 now lies {mean[6] - mean[5]:+.1f} N from test 5 (within
  3 N) and test 5 {mean[5] - mean[4]:+.1f} N above test 4.
- **T11**: the drag over test 4's steady window is {drag:.3f} N (friction {friction:.1f} N; negative: toward
  the exit): the wall shear is
  {ratio:.0f} times eq. 9's estimate at {rig.cruise_velocity:g} m/s in the 52 mm section. The thesis's "about
  -0.6 N" is eq. 9 with inputs it does not all state; the row compares sizes, and that the wall
  shear comes near the thesis's number is no evidence for how the thesis computed it."""


def damping_runs(runs_dir: Path, seeded: dict[int, dict[int, Trace]]) -> dict[str, dict[int, dict[int, Trace]]]:
    """``{variant: {seed: {test: Trace}}}`` of ``DAMPING_TESTS``: "shipped" from ``seeded``, each of
    ``DAMPING_VARIANTS`` from ``runs_dir/<variant>/seed<N>/``."""
    runs = {"shipped": {seed: {n: traces[n] for n in DAMPING_TESTS} for seed, traces in seeded.items()}}
    for name in DAMPING_VARIANTS:
        runs[name] = {seed: traces_in(Path(runs_dir) / name / f"seed{seed}", DAMPING_TESTS) for seed in SEEDS}
    return runs


def damping_section(runs: dict[str, dict[int, dict[int, Trace]]], rig: Rig) -> str:
    """T5 against T7 over the top-spring damping and the friction fluctuation's kind, each variant
    at every seed (``damping_runs``): the values of seed 1 and for how many seeds each holds."""
    settings = {"shipped": {}, **DAMPING_VARIANTS}
    rows = ["| damping [N s/m] | damping ratio | friction fluctuation | T5: largest peak offset, seed 1 | T5 holds for "
            "| T7: spread after peak 4, tests 1-3; 7-9, seed 1 | T7 holds for |",
            "|---|---|---|---|---|---|---|"]
    counts = {}
    for name, by_seed in runs.items():
        damping = settings[name].get("top_spring_damping", rig.damping)
        length = settings[name].get("friction_noise_length", rig.noise_length)
        kind = (f"rough wall, a draw per {1000 * length:g} mm of hole" if length > 0 else
                f"drawn in time, every {settings[name]['friction_noise_interval']:g} s")
        measured = {seed: (peak_placement(t), ringing(t)) for seed, t in by_seed.items()}
        counts[name] = (sum(peaks_placed(*placement) for placement, _ in measured.values()),
                        sum(growing for _, (_, growing) in measured.values()))
        (offset, prominent, total), (spread, _) = measured[SEEDS[0]]
        rows.append(f"| {damping:g}{' (shipped)' if name == 'shipped' else ''} | {damping / rig.critical_damping:.3f} "
                    f"| {kind} | {offset:.3f} m ({prominent} of {total} peaks prominent) | {counts[name][0]} of {len(measured)} "
                    f"| {_fmt([spread[n] for n in (1, 2, 3)])}; {_fmt([spread[n] for n in (7, 8, 9)])} "
                    f"| {counts[name][1]} of {len(measured)} |")
    table = "\n".join(rows)
    both = [name for name, (placed, growing) in counts.items() if placed == growing == len(SEEDS)]
    shipped_both = "shipped" in both
    return f"""The thesis gives no damping of the spring and wire, and no ring-down to measure it on: its
figures are not published as data (`docs/lab_facts.md`), and its text describes the oscillation
after the peaks only in words ("the higher the velocity, the more oscillation after peaks",
figure 20). The damping is therefore chosen, with T5 and T7 in view, which makes T7 and O3
calibration rows; this table shows what the choice decides. The damping ratio is
c / (2 sqrt(k m)) of the string (m = {rig.string_mass:.1f} kg) on the top spring (k = {rig.top_spring:g} N/m), the
rig's {rig.mode_frequency:.1f} Hz mode. Measured on tests {", ".join(str(n) for n in DAMPING_TESTS)} (T5 here on these six tests
only) with each of the {len(SEEDS)} seeds:

{table}

Both hold for every seed on {len(both)} of the {len(rows) - 2} lines{" (the shipped one among them)" if shipped_both else "; the shipped one is not among them"}.
How the two pull apart: a ringing whose velocity amplitude exceeds the block's speed stops the
string, which then sticks (Den Hartog 1931), so a faster pull keeps more of its ringing and,
lightly damped, the spread after peak 4 grows with speed as the thesis saw; but then, in the
faster pulls, the ringing after one restriction tops the next peak and the highest load near a
table-6 position moves off it. Less damping favours T7 and costs T5, more damping the reverse.
The friction fluctuation decides where the window between them lies. Drawn anew in time, every
element's friction changes every 0.1 s whether it slides or not, and a stuck string is shaken
loose as often at 20 Hz as at 60 Hz. On a rough wall (the fluctuation belongs to the place in the
hole, `friction_noise_length`), a stuck element keeps its friction, and a faster pull meets new
wall faster, so the faster pulls' ringing is renewed more often. The rough wall is an
assumption: the thesis shows the scatter of the friction (Appendix A), not what it depends on.
Its length, {1000 * rig.noise_length:g} mm, is the travel at 20 Hz in the 0.1 s after which the fluctuation was
renewed in time, so that the 20 Hz tests meet new friction as often as before."""


def slack_section(t: dict[int, Trace], flow: float, limits: dict[str, tuple[float, float]]) -> str:
    """The reasoning behind target 8, with the continuity bound of :func:`outrun_limits` against
    the block's full speed in tests 4-6 (Markdown)."""
    speed = {n: float(t[n].block_velocity.max()) for n in (4, 5, 6, 10, 11, 12)}
    bound = {name: v for name, (_, v) in limits.items()}
    tight = min(bound["annulus"], bound["52 mm section"])
    met = [str(n) for n in (4, 5, 6) if speed[n] < tight]
    unmet = [str(n) for n in (4, 5, 6) if speed[n] >= tight]
    partly = [str(n) for n in (10, 11, 12) if bound["washout"] <= speed[n] < bound["annulus"]]
    nowhere = [str(n) for n in (10, 11, 12) if speed[n] >= bound["annulus"]]
    return f"""What the thesis shows (`docs/lab_facts.md`): in tests 4 and 5 a hook load "much lower than
the average value, and it is constant" (5.3.2, figures 21, 22), which the thesis's code sets to
{SLACK_PLATEAU_N:g} N (Appendix A, `sum_HKL = 90`), 35-40 N below the circulating mean of 125-130 N. The
load cell is in series with the spring and the wire (5.1, figure 14): a truly slack wire would
read the cell's zero, 0 N under the thesis's conversion of the logged signal (a factor of -50 and
no offset, Appendix A). The thesis reports no such reading, nor any zero reading of the cell: the
slack was seen on the rig and in the 1 Hz string velocity, while the trace shows a plateau. The
cell reads the spring's tension: with k = 2730 N/m (table 2) the drop to 90 N is 13-15 mm less
stretch, and a constant reading after it means the string moves with the block at the lower
tension; a slack wire needs the string to gain the whole stretch, 46-48 mm, on the block. T8
therefore looks for a plateau, not a zero: at full speed, a run of at least {SLACK_MIN_S:g} s (the plateau
spans at least two of the thesis's 1 Hz samples, Appendix A's `posMax` to `posMin`) with the hook
load at or below {SLACK_LOW_N:g} N, midway between the plateau's {SLACK_PLATEAU_N:g} N and the mean's lower end of
{CIRCULATING_MEAN_LOW_N:g} N, during which the string's top runs ahead of the block at least once. Expected in
tests 4 and 5; not in test 6 (figure 23), test 10 (figure 28; 11 and 12 taken alike, 5.3.3) or
the dry tests. Tests 16-18 are not reported by the thesis and are not judged.

A necessary condition, informational (continuity; `outrun_limits`): moving at v toward the exit,
the BHA leaves A_hole v of room behind it each second; of the pump's q = {flow:g} m3/s (5.1) the
rest, q - A_hole v, passes its gap relative to it, and the flow can push only while that rest
flows toward the exit. The string can therefore run ahead of the block only if v_block < q / A_hole:
{bound["annulus"]:.3f} m/s in the {1e3 * limits["annulus"][0]:g} mm annulus, {bound["52 mm section"]:.3f} m/s in the {1e3 * limits["52 mm section"][0]:g} mm section, {bound["washout"]:.3f} m/s in the
{1e3 * limits["washout"][0]:g} mm washout. The block's full speed in tests 4, 5, 6 is {_fmt([speed[4], speed[5], speed[6]], "m/s", 2)}: the
condition holds in test(s) {", ".join(met) or "none"} and not in {", ".join(unmet) or "none"}, as the thesis reads test 6 ("Most likely
the block velocity has increased past the mud velocity", figure 23). In test(s) {", ".join(partly) or "none"} it fails
along the part of the BHA inside the washout but holds along the part in the annulus, so by
itself it does not exclude a plateau there and O6 rests on the force balance; test(s)
{", ".join(nowhere) or "none"} fail(s) it everywhere. The bound neglects the hole wall's drag on the gap flow,
which raises it by a few per cent in the 52 mm section."""


def field_signature(path: Path) -> tuple[Row, dict]:
    """Figure 10 of the thesis (Mme et al. 2012): low initial, first high peak, low after, steady."""
    frame = pd.read_csv(path, comment="#")
    time = frame["time_s"].to_numpy()
    load = frame["hook_load_N"].to_numpy()
    velocity = frame["block_velocity_m_per_s"].to_numpy()
    moving = np.flatnonzero(velocity > 0)
    start, cruise = moving[0], velocity.max()
    at_cruise = np.flatnonzero(velocity >= 0.999 * cruise)
    initial = float(np.median(load[time < time[start] - 0.1]))
    peak_index = start + int(np.argmax(load[start:at_cruise[0] + int(5.0 / np.median(np.diff(time)))]))
    low = float(load[peak_index:at_cruise[-1]].min())
    steady = float(load[at_cruise[len(at_cruise) // 2:]].mean())
    numbers = dict(initial_kN=initial / 1e3, first_peak_kN=float(load[peak_index]) / 1e3,
                   low_after_kN=low / 1e3, steady_kN=steady / 1e3, peak_time_s=float(time[peak_index]))
    passed = initial < steady < load[peak_index] and low < steady
    row = Row("F1", "field: low initial, first high peak, low after, steady state", "figure 10",
              f"{initial / 1e3:.0f} kN -> peak {load[peak_index] / 1e3:.0f} kN -> low {low / 1e3:.0f} kN -> "
              f"steady {steady / 1e3:.0f} kN", "order as in figure 10", bool(passed))
    return row, numbers


def field_budget(scenario_path: Path) -> dict:
    """The sizes behind figure 10's features, from the field scenario's parameters, kN.

    At rest (friction-free equilibrium) the hook carries the buoyed weight along the hole plus
    the block, W0 = sum w cos(theta) + m_block g.  Sliding adds the kinetic friction
    mu_k sum F_n, with F_n the soft-string normal force (eq. 12) at the hanging tension (in the
    build section tension presses the string to the high side); breaking the string free needs
    mu_s sum F_n instead, so the first peak exceeds the steady load by about (mu_s - mu_k)
    sum F_n, plus (string + block mass) x block acceleration while the block speeds up (eq. 20).
    While hoisting, the deadline reads the load times n r^n / sum r^i (sheave losses)."""
    data = parse(scenario_path).document.data
    parameters = data["components"]["hookload"]["parameters"]
    block = data["components"]["block"]["parameters"]
    model = HookLoadModel(parameters)
    zero = np.zeros(model.string.count)
    loads = model.element_loads(zero, zero)
    normal = float(np.sum(loads.normal))
    axial = float(np.sum(loads.axial_weight))
    block_weight = parameters["block_mass"] * parameters.get("gravity", 9.81)
    masses = float(model.string.mass.sum()) + parameters["block_mass"]
    mu_s, mu_k = parameters["mu_static_pipe"], parameters["mu_kinetic_pipe"]
    lines = parameters["number_of_lines"]
    hoisting = drawworks.indicated_hook_load(
        drawworks.deadline_tension(1.0, lines, parameters["sheave_efficiency"], 1.0), lines)
    return {"at_rest_kN": (axial + block_weight) / 1e3,
            "kinetic_friction_kN": mu_k * normal / 1e3,
            "hoisting_factor": hoisting,
            "steady_estimate_kN": hoisting * (axial + block_weight + mu_k * normal) / 1e3,
            "static_minus_kinetic_kN": (mu_s - mu_k) * normal / 1e3,
            "mass_times_acceleration_kN": masses * block["acceleration"] / 1e3}


def _figures(t: dict[int, Trace], out_dir: Path) -> list[str]:
    names = []
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    for axis, (dry, wet) in zip(axes, ((1, 4), (2, 5), (3, 6))):
        for n, colour in ((dry, "tab:blue"), (wet, "tab:orange")):
            axis.plot(t[n].travel, t[n].hook_load, color=colour, lw=0.8,
                      label=f"test {n} ({'circulating' if n == wet else 'dry'})")
        for position in PEAK_POSITIONS_M:
            axis.axvline(position, color="grey", lw=0.6, ls="--")
        axis.set_ylabel("hook load [N]")
        axis.set_title(f"{SPEEDS_HZ[dry]} Hz, no expansion")
        axis.legend(loc="lower right", fontsize=8)
    axes[-1].set_xlabel("string travel [m] (dashed: table 6 peak positions)")
    fig.tight_layout()
    fig.savefig(out_dir / "hook_load_vs_travel.png", dpi=90)
    plt.close(fig)
    names.append("hook_load_vs_travel.png")

    fig, axis = plt.subplots(figsize=(10, 4))
    means = [t[n].steady_mean() for n in range(1, 19)]
    axis.bar(range(1, 19), means, color=["tab:orange" if n in (4, 5, 6, 10, 11, 12, 16, 17, 18) else "tab:blue"
                                         for n in range(1, 19)])
    axis.axhspan(135, 145, color="tab:blue", alpha=0.15, label="140 +/- 5 N (dry, target 1)")
    axis.axhspan(122, 133, color="tab:orange", alpha=0.15, label="125-130 +/- 3 N (test 4, target 2)")
    axis.set_xticks(range(1, 19))
    axis.set_xlabel("test (orange: circulating)")
    axis.set_ylabel("mean steady hook load [N]")
    axis.set_ylim(100, 160)
    axis.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out_dir / "mean_hook_load.png", dpi=90)
    plt.close(fig)
    names.append("mean_hook_load.png")
    return names


def _field_figure(path: Path, out_dir: Path) -> str:
    frame = pd.read_csv(path, comment="#")
    fig, axis = plt.subplots(figsize=(10, 4))
    axis.plot(frame["time_s"], frame["hook_load_N"] / 1e3, lw=0.8)
    axis.set_xlabel("time [s]")
    axis.set_ylabel("hook load [kN]")
    twin = axis.twinx()
    twin.plot(frame["time_s"], frame["block_position_m"], color="tab:red", lw=0.8)
    twin.set_ylabel("block position [m]", color="tab:red")
    axis.set_title("field case: pulling one stand (compare Mme et al. 2012, figure 10)")
    fig.tight_layout()
    fig.savefig(out_dir / "field_signature.png", dpi=90)
    plt.close(fig)
    return "field_signature.png"


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _table(rows: list[Row]) -> str:
    lines = ["| # | quantity | thesis | ours | tolerance | result | role |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        cells = (r.key, r.quantity, r.thesis, r.ours, r.tolerance, "pass" if r.passed else "**fail**",
                 r.role + ("; " + r.note if r.note else ""))
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return "\n".join(lines)


def build_report(runs_dir: Path, out_dir: Path, scenarios_dir: Path = Path("scenarios")) -> Report:
    """Measure every row on the traces in ``runs_dir`` and write ``out_dir/README.md`` and figures."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    traces = load_traces(runs_dir)
    targets = numeric_targets(traces)
    field_path = Path(runs_dir) / "field_mme2012_one_stand" / "trace.csv"
    field_row, field_numbers = field_signature(field_path)
    field_numbers.update(field_budget(Path(scenarios_dir) / "field_mme2012_one_stand.toml"))
    rig = Rig.read(scenarios_dir)
    report = Report(observations(traces, targets) + targets + [field_row])
    seeded = load_seeded_traces(runs_dir, traces)
    for key, count in seed_counts({seed: row_verdicts(t) for seed, t in seeded.items()}).items():
        row = report.row(key)
        row.ours += f"; holds for {count} of {len(seeded)} seeds"
        row.passed = count == len(seeded)
    report.reasons = failure_reasons(traces, rig)
    report.damping = damping_section(damping_runs(runs_dir, seeded), rig)
    report.slack = slack_section(traces, *outrun_limits(scenarios_dir))
    report.hydraulics = hydraulics_section(traces, rig)
    report.figures = _figures(traces, out_dir) + [_field_figure(field_path, out_dir)]
    write_text(out_dir / "README.md", render(report, field_numbers, rig))
    return report


def render(report: Report, field_numbers: dict, rig: Rig) -> str:
    """The report as Markdown."""
    validation_rows, calibration_rows = report.validation_rows(), report.calibration_rows()
    failing = [r for r in report.rows if not r.passed]
    reasons = "\n".join(f"- **{r.key}** ({r.quantity}): {report.reasons.get(r.key, 'no reason recorded')}"
                        for r in failing) or "None."
    figures = "\n".join(f"![{name}]({name})" for name in report.figures)
    heights = rig.restriction_heights
    f = field_numbers
    return f"""# Validation against the laboratory (Glomstad 2012)

Made by `hookload validate`, which runs the 18 test scenarios and the field scenario and measures
every row below on their traces. The 18 tests are run with {len(SEEDS)} seeds ({", ".join(str(n) for n in SEEDS)}) of the
friction fluctuation: every row says for how many it holds and passes only if it holds for all
(the numbers shown are seed {SEEDS[0]}'s, the shipped one; the field case has no fluctuation). Validation rows: {sum(r.passed for r in validation_rows)} of {len(validation_rows)} pass.
Calibration rows, counted apart because they are judged on the fitted quantities and are no evidence
({", ".join(r.key for r in calibration_rows)}): {sum(r.passed for r in calibration_rows)} of {len(calibration_rows)} pass. A failing row is a finding about
the physics, not hidden by a forced value: "Why the failing rows fail" gives the reason for
each. The thesis's observations and numbers are collected, with their sources, in
`docs/lab_facts.md`.

Calibrated (fitted, then not counted as evidence), in this order: the BHA's viscous friction in
the 52 mm section (beta = {rig.section_friction_per_speed:.3f} s/m: kinetic friction mu_k N (1 + beta |v|), Coulomb plus
viscous friction after Armstrong-Helouvry 1991 and Olsson et al. 1998, on observation 7: test 1's
mean over travel 1.5-2.6 m 1.5 N above test 7's, the middle of T9's 3 N of "nearly no difference"
at 20 Hz; T9 and O7), in place of the thesis's constant friction scale of 1.0875 there (Appendix A,
from the 20 Hz tests only, which lowered the mean by the same amount at every speed); the BHA's
kinetic friction dry ({rig.mu_bha_dry:.3f}, on test 1's mean of 140 N, T1) and wet
({rig.mu_bha_wet:.3f}, on test 4's mean of 127.5 N, T2); `python -m hookload.validation.calibration` refits all three from scratch
(`tests/test_calibration.py` checks that the refits lie within 0.001 of these values). Chosen
with T5 and T7 in view, before that fit: the top-spring damping ({rig.damping:g} N s/m, T7 and O3; "The damping:
T5 against T7"). Taken from the thesis: pipe friction, the fluctuation amplitude. Assumed: that
the fluctuation belongs to the hole's wall, a draw per {1000 * rig.noise_length:g} mm, and the four restrictions: positions from
table 6, which makes T5 a consistency check rather than a prediction; heights
{", ".join(f"{h:g}" for h in heights[:-1])} and {heights[-1]:g} N, which make T6 (and with T5, O2)
follow from the inputs. All values and their sources are written once in
`scenarios/common/lab_rig.toml` and `scenarios/common/lab_circulating.toml`; this report reads
them from there.

## Observations 1-9 and numeric targets

{_table(report.rows)}

## Field case

Measured on the trace (indicated hook load, n F_dl): low initial {f["initial_kN"]:.0f} kN, first
high peak {f["first_peak_kN"]:.0f} kN at {f["peak_time_s"]:.1f} s, low after it {f["low_after_kN"]:.0f} kN,
steady {f["steady_kN"]:.0f} kN. From the parameters (`field_budget`):

- low initial: buoyed weight along the hole plus the block, {f["at_rest_kN"]:.0f} kN; the string
  hangs in friction-free equilibrium before the pull;
- steady: that plus kinetic friction mu_k sum F_n = {f["kinetic_friction_kN"]:.0f} kN (eqs. 11, 12, with the
  tension pressing the string to the high side of the build section), times the hoisting factor
  {f["hoisting_factor"]:.3f} of the sheaves as the deadline sees it: {f["steady_estimate_kN"]:.0f} kN (at the
  hanging tension; pulling raises the tension and with it the side force in the build, so the
  measured steady load is a little higher);
- first high peak: static instead of kinetic friction, (mu_s - mu_k) sum F_n =
  {f["static_minus_kinetic_kN"]:.0f} kN, plus string and block mass times the block's acceleration,
  {f["mass_times_acceleration_kN"]:.0f} kN (eq. 20), both times the hoisting factor: an upper bound on the
  peak's height above the steady load, reached only if the whole string were at its static limit
  at once; it breaks free from the top down, element by element, so the peak stays below it;
- the low after it: the string, once free, accelerates faster than the block had (its stretch
  relaxes) and the friction drops from static to kinetic.

The well is assumed: see `scenarios/field_mme2012_one_stand.toml`.

## The slack wire (T8)

{report.slack}

## Annulus hydraulics (T4, T11)

{report.hydraulics}

## The damping: T5 against T7

{report.damping}

## Why the failing rows fail

The model has Coulomb friction (with a viscous part for the BHA in the 52 mm section), buoyancy, the mud's drag ({DRAG_MODEL_NAMES[rig.drag_model]}) and the pressure
force of the flow through each element's annular gap (eccentricity {rig.eccentricity:g}); with the calibrated
parameters:

{reasons}

The wet friction fitted to test 4 ({rig.mu_bha_wet:.3f}) is higher than the dry one ({rig.mu_bha_dry:.3f}),
which contradicts the thesis's reading of the mud as a lubricant: buoyancy alone lowers the
friction by {100 * rig.buoyancy_lowering:.0f} %.

## Figures

{figures}
"""
