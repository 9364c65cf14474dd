"""The real-rig-data report: every trip calibrated and replayed, its figures and a Markdown page.

For each trip file: the parameters its ``[calibration]`` names are fitted on its pulls (all,
or the first N), the trip is replayed with them, and the report measures the targets:

* steady pulling load error RMS at most 2 % of the measured load;
* at most a third of the service company's expected load's (TRIPEXPHKLD) RMS error on the same
  pulls, where the trip has it;
* in a vertical hole (inclination below 5 deg wherever the bit goes), every pull not used in
  the fit within 2 %, and the slope of the measured pulling load against bit depth within 5 %
  of the top section's buoyed weight per metre (Archimedes: w (1 - rho_fluid / rho_steel) g).

It also measures, on the log alone, what the model does not explain: the empty block's reading
while it descends against at rest, and its drift with block height.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..atomic import write_with
from .calibration import Calibration, calibrate, write_result
from .model import GRAVITY, STEEL_DENSITY
from .outputs import BROOMSTICK_PLOT, CALIBRATION_PLOT, REPLAY_PLOT, plot_calibration, summary, write_replay
from .pulls import Pull, SlipsPeriod, block_velocity, out_of_slips_level
from .replay import Replay, replay
from .trip import Trip

RMS_LIMIT_PERCENT = 2.0
EXPECTED_RATIO_LIMIT = 1.0 / 3.0
PREDICTED_LIMIT_PERCENT = 2.0
SLOPE_LIMIT_PERCENT = 5.0
VERTICAL_DEG = 5.0
STILL_M_PER_S = 0.005
DESCENDING_M_PER_S = 0.1


@dataclass(frozen=True)
class Target:
    """One measured target: what, the value, the limit and the verdict."""

    name: str
    value: str
    limit: str
    passed: bool


@dataclass(frozen=True)
class TripReport:
    """One trip calibrated and replayed, its targets and the block readings measured on the log."""

    trip: Trip
    calibration: Calibration
    replay: Replay
    targets: list[Target]
    block_at_rest_N: float
    block_descending_N: float
    block_drift_N_per_m: float
    fast_line: Calibration | None
    sheave_efficiency: float
    hoisting_factor: float


def _block_readings(trip: Trip) -> tuple[float, float, float]:
    """Median reading of the empty block at rest and while descending (N), and the slope of
    the at-rest reading against block position (N/m), from the in-slips samples."""
    load, block = trip.log.channels["hook_load"], trip.log.channels["block_position"]
    velocity = block_velocity(trip)
    empty = load < out_of_slips_level(trip)
    still = empty & (np.abs(velocity) < STILL_M_PER_S)
    down = empty & (velocity < -DESCENDING_M_PER_S)
    slope = np.polyfit(block[still], load[still], 1)[0] if still.sum() > 2 else math.nan
    return (float(np.median(load[still])) if still.any() else math.nan,
            float(np.median(load[down])) if down.any() else math.nan, float(slope))


def fast_line_hoisting_factor(descending_ratio: float, lines: int) -> tuple[float, float]:
    """Sheave efficiency K and the hoisting reading factor of a hook-load reading taken on the
    fast-line side, n T_fast / W, from the reading's ratio while the block descends.  Line
    tensions from the fast line fall by r per sheave, r = K hoisting and 1/K lowering, and the n
    supporting lines carry W = T_fast sum_i r^i (Luke & Juvkam-Wold 1993, the source of thesis eq.
    1), so the reading is n / sum_(i=1..n) r^i times W: K solves n / sum K^-i = the descending
    ratio (bisection), and hoisting reads n / sum K^i."""
    def ratio(efficiency: float, exponent: int) -> float:
        return lines / sum(efficiency ** (exponent * i) for i in range(1, lines + 1))

    low, high = 0.5, 1.0
    for _ in range(60):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if ratio(middle, -1) < descending_ratio else (low, middle)
    efficiency = 0.5 * (low + high)
    return efficiency, ratio(efficiency, 1)


def fitted_slope(depths: np.ndarray, loads: np.ndarray) -> tuple[float, float]:
    """Least-squares slope of load (N) against depth (m), N/m, and its standard error (NaN with
    fewer than four points; the residual variance has n - 2 degrees of freedom)."""
    if depths.size < 4:
        return float(np.polyfit(depths, loads, 1)[0]), math.nan
    coefficients, covariance = np.polyfit(depths, loads, 1, cov="unscaled")
    residuals = loads - np.polyval(coefficients, depths)
    variance = float(residuals @ residuals) / (depths.size - 2)
    return float(coefficients[0]), math.sqrt(variance * covariance[0, 0])


def _vertical(trip: Trip) -> bool:
    inside = trip.trajectory.md_m <= trip.deepest_bit_depth
    return bool(np.all(trip.trajectory.inclination_deg[inside] < VERTICAL_DEG))


def _targets(trip: Trip, calibration: Calibration, result: Replay) -> list[Target]:
    facts = summary(result)
    targets = [Target("steady pulling load error RMS", f"{facts['rms_error_percent']:.2f} % "
                      f"({facts['rms_error_kN']:.1f} kN)", f"<= {RMS_LIMIT_PERCENT:g} %",
                      facts["rms_error_percent"] <= RMS_LIMIT_PERCENT)]
    expected = facts["expected_hook_load"]
    if expected["pulls_compared"]:
        ratio = expected["ours_rms_error_kN_on_the_same_pulls"] / expected["rms_error_kN"]
        targets.append(Target(f"RMS error against TRIPEXPHKLD's on the same {expected['pulls_compared']} pulls",
                              f"{expected['ours_rms_error_kN_on_the_same_pulls']:.1f} kN vs "
                              f"{expected['rms_error_kN']:.1f} kN (ratio {ratio:.2f})",
                              f"ratio <= {EXPECTED_RATIO_LIMIT:.2f}", ratio <= EXPECTED_RATIO_LIMIT))
    if _vertical(trip):
        fitted = set(calibration.pulls)
        predicted = [r for r in result.pulls if r.pull.number not in fitted]
        if predicted:
            worst = max(abs(r.error_N) / r.pull.measured_steady_N * 100.0 for r in predicted)
            targets.append(Target(f"largest error of the {len(predicted)} pulls not used in the fit",
                                  f"{worst:.2f} %", f"<= {PREDICTED_LIMIT_PERCENT:g} %",
                                  worst <= PREDICTED_LIMIT_PERCENT))
        depths = np.array([r.pull.bit_depth_start_m for r in result.pulls])
        loads = np.array([r.pull.measured_steady_N for r in result.pulls])
        slope, error = fitted_slope(depths, loads)
        top = trip.string[-1]
        buoyed = top.linear_mass_kg_per_m * GRAVITY * (1.0 - trip.fluid_density / STEEL_DENSITY)
        off = 100.0 * (slope / buoyed - 1.0)
        implied = top.linear_mass_kg_per_m * slope / buoyed
        spread = (f" +/- {error / 1e3:.3f} (standard error over {depths.size} pulls: "
                  f"{100.0 * error / buoyed:.0f} % of the buoyed weight)") if math.isfinite(error) else ""
        targets.append(Target(f"slope of the measured pulling load against bit depth vs the buoyed weight of the "
                              f"{top.name}", f"{slope / 1e3:.3f}{spread} vs {buoyed / 1e3:.3f} kN/m ({off:+.0f} %: "
                              f"the slope implies {implied:.1f} kg/m, the trip file states "
                              f"{top.linear_mass_kg_per_m:g})",
                              f"within {SLOPE_LIMIT_PERCENT:g} %", abs(off) <= SLOPE_LIMIT_PERCENT))
    return targets


def report_trip(trip: Trip, pulls: list[Pull], slips: list[SlipsPeriod], out: Path,
                progress: Callable[[str], None] | None = None) -> TripReport:
    """Calibrate and replay a checked trip (its pulls and in-slips periods) into ``out``;
    raises CalibrationError."""
    used = pulls[:trip.calibration_pulls] if trip.calibration_pulls else pulls
    calibration = calibrate(trip, used, trip.calibrate)
    write_result(out / "calibration.json", calibration)
    plot_calibration(calibration, used, out / CALIBRATION_PLOT)
    if progress:
        progress(f"{trip.name}: calibrated")
    result = replay(calibration.trip, pulls, slips)
    write_replay(result, out)
    if progress:
        progress(f"{trip.name}: replayed")
    at_rest, descending, drift = _block_readings(trip)
    efficiency, factor = fast_line_hoisting_factor(descending / at_rest, trip.number_of_lines)
    fast_line = None
    if set(trip.calibrate) & {"cased_hole", "open_hole"} and 0.5 < efficiency < 1.0:
        fast_line = calibrate(trip, used, trip.calibrate, reading_factor=factor)
    return TripReport(calibration.trip, calibration, result, _targets(calibration.trip, calibration, result),
                      at_rest, descending, drift, fast_line, efficiency, factor)


def _trip_section(report: TripReport, folder: str) -> list[str]:
    trip, calibration, result = report.trip, report.calibration, report.replay
    facts = summary(result)
    used = "all pulls" if len(calibration.pulls) == len(result.pulls) else \
        f"pull(s) {', '.join(map(str, calibration.pulls))} only"
    lines = [f"## {trip.name}: {trip.title}", "", trip.description, "",
             f"- Trip file `scenarios/trips/{trip.path.name}`; {len(result.pulls)} pulls found in the log.",
             f"- Fitted on {used}: {calibration.describe()}; residual RMS of the fit "
             f"{calibration.rms_N / 1e3:.1f} kN.",
             f"- Replayed (dynamic model, measured block motion): steady pulling load error RMS "
             f"{facts['rms_error_kN']:.1f} kN ({facts['rms_error_percent']:.2f} %), mean {facts['mean_error_kN']:+.1f} kN."]
    expected = facts["expected_hook_load"]
    if expected["pulls_compared"]:
        lines.append(f"- The service company's expected load (TRIPEXPHKLD) on {expected['pulls_compared']} of the "
                     f"same pulls: RMS {expected['rms_error_kN']:.1f} kN ({expected['rms_error_percent']:.2f} %), mean "
                     f"{expected['mean_error_kN']:+.1f} kN; ours there {expected['ours_rms_error_kN_on_the_same_pulls']:.1f} kN.")
    flagged = facts["flagged_pulls"]
    lines.append(f"- Overpull threshold {facts['overpull_threshold_kN']:.1f} kN; flagged as possible restrictions: "
                 + (", ".join(f"pull {f['pull']} from {f['bit_depth_start_m']:.1f} m ({f['overpull_kN']:.1f} kN)"
                              for f in flagged) or "none") + ".")
    lines += ["", "| target | ours | limit | verdict |", "|---|---|---|---|"]
    lines += [f"| {t.name} | {t.value} | {t.limit} | {'pass' if t.passed else 'FAIL'} |" for t in report.targets]
    change = 100.0 * (report.block_descending_N / report.block_at_rest_N - 1.0)
    lines += ["", f"Measured on the log, not explained by the model: the empty block reads "
              f"{report.block_at_rest_N / 1e3:.1f} kN at rest and {report.block_descending_N / 1e3:.1f} kN while it "
              f"descends ({change:+.1f} %), and its reading at rest drifts by {report.block_drift_N_per_m / 1e3:+.2f} "
              "kN per metre of block height."]
    if report.fast_line is not None:
        lines[-1] += (f" Were the reading taken on the fast-line side (which reads low while lowering), that "
                      f"drop would mean a sheave efficiency of {report.sheave_efficiency:.4f} for "
                      f"{trip.number_of_lines} lines and pulling loads read {100 * (report.hoisting_factor - 1):+.1f} "
                      f"% high: fitted with that, {report.fast_line.describe()}, residual RMS "
                      f"{report.fast_line.rms_N / 1e3:.1f} kN - the friction factor above absorbs that much if so.")
    lines += ["",
              f"![replay]({folder}/{REPLAY_PLOT})", "", f"![broomstick]({folder}/{BROOMSTICK_PLOT})", "",
              f"![calibration]({folder}/{CALIBRATION_PLOT})", ""]
    return lines


INTRODUCTION = """\
# Real rig data: Volve trips out of the hole

Made by `hookload field --out docs/field` from the trip files in `scenarios/trips/` and the
Volve data in `data/volve/` (Equinor Open Data Licence, see `data/volve/NOTICE`); every number
below is measured by that command. For each trip the parameters its `[calibration]` table
names are fitted by least squares on the steady pulling loads (the model's steady sliding
solution), then every pull is replayed with the dynamic model driven by the measured block
position, and the steady pulling loads, their maxima (overpulls) and the whole trace are
compared with the log. Per trip, `pulls.csv`, `trace.csv`, `summary.json` and
`calibration.json` lie in its folder beside the figures.

What the model leaves out, as the sections below measure it:

- **The block's direction.** The log reads the empty block lower while it descends than at
  rest. A deadline sensor shows sheave friction the other way round: its tension is below the
  static share while hoisting and above it while lowering (Luke & Juvkam-Wold 1993, the source
  of thesis eq. 1; the model's `sheave_efficiency`). The hook-load channel is therefore not the
  bare deadline tension times the lines (the rig's system corrects it, or measures elsewhere),
  and the trips keep ideal sheaves. If the correction also shifts the pulling loads, the
  friction factor absorbs that shift: each section says by how much, were the reading taken on
  the fast-line side, whose tension falls while lowering and rises while hoisting.
- **The drill line's weight.** The empty block's reading falls as the block rises (line reeled
  onto the drum); the model takes the travelling equipment at its median in-slips reading.
- **Sampling.** The logs sample every 10 s (F-4) and 2-3 s (F-9): the steady part of a pull is
  resolved, its break-over peak is not, so the overpull of a pull is its highest sample above
  the model's highest at the same samples.
"""


def write_report(out: Path, reports: list[TripReport]) -> Path:
    """docs/field/README.md: the introduction, then one section per trip."""
    lines = [INTRODUCTION]
    for report in reports:
        lines += _trip_section(report, report.trip.name)
    text = "\n".join(lines).rstrip() + "\n"
    return write_with(Path(out) / "README.md", lambda temporary: temporary.write_text(text))
