"""The forecasts part of the real-rig-data report: every trip in-sample, one pull ahead and
predicted from another trip, side by side, with the service company's expected load on the same
pulls and the overpull flags measured on synthetic overpulls.

Targets (issue-style, in the report, not timed tests):

* one pull ahead, from the trip's FIRST_SCORED_PULL-th pull on: RMS <= 1 % against the stroke
  medians on every trip with at least 15 pulls;
* fitted on one trip and predicting another of the same well and string (their strings share a
  tubular, :func:`shared_tubular`): RMS <= 1.5 % against the stroke medians and <= 0.5 x
  TRIPEXPHKLD's RMS on the same pulls;
* flags: >= 95 % of injected 100 kN overpulls spanning two samples or more found, >= 80 % of
  50 kN spanning three or more, <= 1 false alarm per 100 strokes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .drawworks import empty_block
from .flags import FLAG_SIGMA, OVERPULL_LENGTH_M, SHORTEST_AT_STOP, stretch_zones, window_samples
from .forecast import FIRST_SCORED_PULL, STOP_LOWS_STROKES, CrossTrip, PullForecast, TripData, PullPredictions, cross_trip, one_pull_ahead
from .injections import OVERPULL_SIZES_N, SPANS, FlagScore, flag_score
from .forecast_outputs import FORECAST_PLOT, write_forecast
from .pulls import block_velocity
from .report import _vertical
from .scoring import Pairing, expected_pairs, expected_rms, sampling_floor_percent, score
from .stroke_medians import forecast_strokes, stroke_score
from .trip import FRICTION_FACTORS, Trip

ONE_AHEAD_LIMIT_PERCENT = 1.0   # % of the hook load, against the data's stroke medians
ONE_AHEAD_MIN_PULLS = 15
CROSS_LIMIT_PERCENT = 1.5   # % of the hook load, against the data's stroke medians
CROSS_EXPECTED_RATIO = 0.5
DETECT_100_PERCENT = 95.0
DETECT_50_PERCENT = 80.0
FALSE_ALARMS_PER_100 = 1.0


@dataclass(frozen=True)
class ForecastReport:
    """One trip's forecasts: one pull ahead, its flags, and the expected load's pairing."""

    data: TripData
    forecasts: list[PullForecast]
    flags: FlagScore
    pairing: Pairing


def forecast_trip(data: TripData, priors: list[TripData], out: Path,
                  progress: Callable[[str], None] | None = None) -> ForecastReport:
    """One pull ahead on a trip, written into ``out``, with its flags measured."""
    forecasts = one_pull_ahead(data, priors)
    write_forecast(out, data.trip.name, data.trip.title, forecasts, data.trip)
    if progress:
        progress(f"{data.trip.name}: forecast one pull ahead")
    measured = {c.pull.number: c.measured_N for c in data.compared}
    return ForecastReport(data, forecasts, flag_score(data.trip, forecasts), expected_pairs(data.trip, data.pulls,
                                                                                            measured))


def cross_trips(datas: list[TripData], progress: Callable[[str], None] | None = None,
                together: dict[str, list[TripData]] | None = None) -> list[CrossTrip]:
    """Every trip predicted from every other trip of the same well, and from the first trip of
    each other well if that one fits friction in an inclined hole (friction to transfer); each
    source fitted with the trips ``together`` names for it (its ``[calibration] with``), which it
    does not predict."""
    results, model = [], PullPredictions()   # one cache: each source's fit is computed once, then remembered
    together = together or {}
    for source in datas:
        companions = together.get(source.trip.name, [])
        for target in datas:
            if source is target or target.trip.name in {other.trip.name for other in companions}:
                continue
            same_well = source.trip.well == target.trip.well
            if same_well or (source is _first_of_well(datas, source) and _fits_friction(source)):
                results.append(cross_trip(source, target, model, companions))
                if progress:
                    progress(f"{target.trip.name} predicted from {source.trip.name}")
    return results


def _fits_friction(data: TripData) -> bool:
    """Whether the trip's fit includes a friction factor (a trip in a vertical hole or one that
    fits only a BHA's mass has no friction to transfer to another well)."""
    return any(name in FRICTION_FACTORS for name in data.trip.calibrate) and not _vertical(data.trip)


def _first_of_well(datas: list[TripData], data: TripData) -> TripData:
    return next(d for d in datas if d.trip.well == data.trip.well)


def in_pull_trend(data: TripData) -> dict[str, float]:
    """What the load does within a pull that the model does not: the correlation of the steady
    samples' residuals (measured - predicted, less their pull's mean) with the block's speed over
    the interval before the sample, around it and after it (each less its pull's mean), the
    slope of the pulls' mean residuals against their mean speed (N per m/s), and the slope of the
    residuals against the block's height within the pulls (N/m, ``height``, with its standard error
    ``height_se``): the within-pull least-squares slope, each pull's means taken out, its variance
    the residuals' over their samples less one a pull and one (Wooldridge, Econometric Analysis of
    Cross Section and Panel Data, 2nd ed., 10.5).  The drill line between crown and block weighs on
    the reading less as the block rises (:mod:`drawworks`, the empty block): with the string on the
    hook that weight shows as this slope where the model's own load along the stroke is right."""
    block, time = data.trip.log.channels["block_position"], data.trip.log.time_s
    rate = np.diff(block) / np.diff(time)
    speeds = {"before": np.concatenate([[np.nan], rate]), "around": block_velocity(data.trip),
              "after": np.concatenate([rate, [np.nan]])}
    residuals, chosen, means, mean_speeds, heights = [], {name: [] for name in speeds}, [], [], []
    for compared in data.compared:
        residual = compared.measured_steady - compared.predicted_steady
        residuals.append(residual - residual.mean())
        for name, speed in speeds.items():
            chosen[name].append(speed[compared.steady] - np.mean(speed[compared.steady]))
        means.append(residual.mean())
        mean_speeds.append(float(np.mean(speeds["around"][compared.steady])))
        heights.append(block[compared.steady] - np.mean(block[compared.steady]))
    every = np.concatenate(residuals)
    found = {name: float(np.corrcoef(np.concatenate(values), every)[0, 1]) for name, values in chosen.items()}
    found["across"] = float(np.polyfit(mean_speeds, means, 1)[0]) if len(means) > 2 else math.nan
    height = np.concatenate(heights)
    spread = float(height @ height)
    freedom = every.size - len(residuals) - 1
    found["height"] = float(height @ every) / spread if spread > 0.0 else math.nan
    left = every - found["height"] * height
    found["height_se"] = math.sqrt(float(left @ left) / freedom / spread) if spread > 0.0 and freedom > 0 else math.nan
    return found


def _fmt(value: float, digits: int = 2) -> str:
    return f"{value:.{digits}f}" if math.isfinite(value) else "-"


def _pct(value: float, digits: int = 2) -> str:
    """A percentage, or "none" where there is nothing to measure it on (no pulls)."""
    return f"{value:.{digits}f} %" if math.isfinite(value) else "none"


def section(reports: list[ForecastReport], crosses: list[CrossTrip]) -> list[str]:
    """The Markdown of the forecasts part."""
    lines = ["## Forecasts: each pull predicted before it is looked at", "",
             "Errors are computed at the same log samples for the measurement and the model "
             "(`runner/hookload/field/scoring.py`): the *per-pull* error of a pull is the median of the model's "
             "loads minus the median of the measured ones over its moving samples (block moving its way, string on "
             "the hook; its steady samples where it has fewer than three), a trip's error the RMS of those, in % "
             "of the measured load; the *moving* error is the RMS over every moving sample, break-over included. "
             "The *stroke medians* are an independent measure: the median hook load over each stroke's moving "
             "samples as the data's own quality tables list them (`string_pull_strokes`, "
             "`string_lowering_strokes`; `runner/hookload/field/stroke_medians.py`), each predicted with the fit "
             "the forecast used; their error is also given in % of the string's weight as read (hook load minus "
             "the travelling equipment). "
             "*One pull ahead*: pull k is predicted from a fit on the pulls before it (and on the trips the file "
             "names as `[forecast] priors`), with a Gaussian prior around the trip file's values "
             "(`runner/hookload/field/forecast.py`). *Cross-trip*: fitted on all of one trip (and the trips its "
             "`[calibration] with` names, as `hookload calibrate` fits it: `fitted on` lists them), every pull of "
             "another trip predicted, never one of the fit. TRIPEXPHKLD (the service company's expected hook load: the mnemonic of its trip "
             "monitor's torque-and-drag prediction in the Volve records, one record per connection) is paired with "
             "pulls by the rule in "
             "`scoring.expected_pairs`, checked on each trip's records as stated below.", "",
             f"| trip | pulls | one ahead, from pull {FIRST_SCORED_PULL}: per pull | against the stroke medians | "
             "of the string's weight | moving | inside the band | TRIPEXPHKLD on the same pulls | ours there | "
             "sampling floor | target |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for report in reports:
        later = report.forecasts[FIRST_SCORED_PULL - 1:]
        s = score([f.compared for f in later])
        inside = 100.0 * float(np.mean([abs(f.error_N) <= f.band_N for f in later])) if later else math.nan
        theirs, ours, count = expected_rms(report.pairing, [f.compared for f in later])
        trip = report.data.trip
        strokes = stroke_score(forecast_strokes(trip, [(f.pull, f.predicted_N) for f in later]),
                               trip.travelling_weight)
        floor = sampling_floor_percent([f.compared for f in later])
        target = "-"
        if strokes.strokes and len(report.forecasts) >= ONE_AHEAD_MIN_PULLS:
            verdict = "pass" if strokes.rms_percent <= ONE_AHEAD_LIMIT_PERCENT else "FAIL"
            if verdict == "FAIL" and floor > ONE_AHEAD_LIMIT_PERCENT:
                verdict += " (the target lies below the sampling floor)"
            target = f"<= {ONE_AHEAD_LIMIT_PERCENT:g} % of the stroke medians: {verdict}"
        lines.append(f"| {trip.name} | {len(report.forecasts)} | {_pct(s.steady_rms_percent)} "
                     f"({_fmt(s.steady_rms_N / 1e3, 1)} kN) | {_pct(strokes.rms_percent)} ({strokes.strokes} "
                     f"strokes) | {_pct(strokes.rms_percent_of_string)} | {_pct(s.moving_rms_percent)} | "
                     f"{_pct(inside, 0)} | {_pct(theirs)} ({count} pulls) | {_pct(ours)} | {_pct(floor)} | {target} |")
    lines += ["", "*Sampling floor*: the error the log's sampling alone gives the pulls' figures whatever the model "
              "(`scoring.sampling_floor_percent`): each pull's figure is the median of its few judged samples, "
              "whose scatter about the model's shape within the pull (the string's axial dynamics, which 10 s "
              "samples alias) leaves it uncertain by sqrt(pi/2) times that scatter over the square root of their "
              "number. A target below the floor cannot be met on that log by any model judged on these samples.",
              "", "Pairing of the service company's records with pulls, as the data decide it:", ""]
    lines += [f"- {report.data.trip.name}: {report.pairing.describe()}." for report in reports]
    lines += ["", "The load within a pull: the residuals of the steady samples about their pull's mean, correlated "
              "with the block's speed in the log interval before the sample, around it (the model's speed) and "
              "after it, and the slope of the pulls' mean residuals against the pulls' mean speed. A speed-dependent "
              "drag would show across pulls as well; a reading that runs ahead of the block channel shows as a "
              "correlation with the speed after the sample. Against the block's height, the slope of the residuals "
              "within the pulls (with its standard error), beside the drift of the empty block parked in the slips at "
              "the floor and at the top: a load that changes along the stroke and that the model leaves out shows in "
              "the first, the drill line's weight between crown and block, which the model leaves out too, in both "
              "(`forecast_report.in_pull_trend`, `drawworks.empty_block`).", "",
              "| trip | before | around | after | across pulls (kN per m/s) | against block height within the pulls "
              "(kN per m) | the empty block parked at floor and top (kN per m) |", "|---|---|---|---|---|---|---|"]
    for report in reports:
        trend = in_pull_trend(report.data)
        parked = empty_block(report.data.trip).line_drift_N_per_m
        lines.append(f"| {report.data.trip.name} | {trend['before']:.2f} | {trend['around']:.2f} | "
                     f"{trend['after']:.2f} | {trend['across'] / 1e3:.0f} | {_fmt(trend['height'] / 1e3, 3)} +/- "
                     f"{_fmt(trend['height_se'] / 1e3, 3)} | {_fmt(parked / 1e3, 3)} |")
    lines += ["", "| fitted on | predicted | pulls | fitted | per pull | against the stroke medians | moving | "
              "TRIPEXPHKLD on the same pulls | target (same well and string) |",
              "|---|---|---|---|---|---|---|---|---|"]
    by_name = {report.data.trip.name: report for report in reports}
    for cross in crosses:
        s = score(cross.compared)
        target_report = by_name[cross.target]
        theirs, ours, count = expected_rms(target_report.pairing, cross.compared)
        same = cross_same_well(cross, by_name)
        strokes = stroke_score(forecast_strokes(cross.trip, [(c.pull, c.predicted_N) for c in cross.compared]),
                               cross.trip.travelling_weight)
        verdict = "- (another string)" if same else "-"
        if same and shared_tubular(by_name[cross.source].data.trip, target_report.data.trip):
            judged = strokes.rms_percent if strokes.strokes else s.steady_rms_percent
            passed = judged <= CROSS_LIMIT_PERCENT and (
                not math.isfinite(theirs) or ours <= CROSS_EXPECTED_RATIO * theirs)
            verdict = f"<= {CROSS_LIMIT_PERCENT:g} % and <= {CROSS_EXPECTED_RATIO:g} x TRIPEXPHKLD: " + \
                ("pass" if passed else "FAIL")
        fitted = ", ".join(f"{name} = {value:.3g}" + ("" if name in cross.carried else " (not carried)")
                           for name, value in cross.fit.as_dict().items())
        lines.append(f"| {' + '.join((cross.source, *cross.together))} | {cross.target} | {s.pulls} | {fitted} | {_pct(s.steady_rms_percent)} | "
                     f"{_pct(strokes.rms_percent)} ({strokes.strokes} strokes) | {_pct(s.moving_rms_percent)} | "
                     f"{_pct(theirs)} vs ours {_pct(ours)} ({count} pulls) | {verdict} |")
    lines += ["", "*- (another string)*: trips of one well whose strings share no tubular (`shared_tubular`): a fit "
              "on one carries the hole's friction and the fluid to the other, never a BHA's mass (a target that fits "
              "its own fits it on its first pulls, which are then not scored; *not carried* marks it), so such a row "
              "measures how the target's own first pulls predict the rest, not the transfer the target is about."]
    for cross in crosses:
        split = branch_split(cross.compared)
        if cross_same_well(cross, by_name) and split is not None:
            both, apart, pulls, lowered = split
            lines += ["", f"{' + '.join((cross.source, *cross.together))} predicting {cross.target}, whose strokes "
                      f"go both ways: measured - predicted is {pulls / 1e3:+.0f} kN on its pulls and "
                      f"{lowered / 1e3:+.0f} kN on its lowering strokes (their means): {both / 1e3:+.0f} kN in both "
                      f"directions, and the branches {2.0 * apart / 1e3:+.0f} kN further apart than predicted. "
                      "Friction and the sheaves move the two branches apart; the part in both directions is a load "
                      "neither carries (the string's weight, the fluid in or around it, the reading's tare)."]
    fits = {cross.source: cross.fit for cross in crosses}
    for cross in crosses:
        if not cross_same_well(cross, by_name) or cross.target not in fits or cross.source > cross.target:
            continue
        for name in set(fits[cross.source].names) & set(fits[cross.target].names) & set(FRICTION_FACTORS):
            a, b = fits[cross.source], fits[cross.target]
            va, vb = a.as_dict()[name], b.as_dict()[name]
            sa, sb = a.standard_errors()[name], b.standard_errors()[name]
            apart = abs(va - vb) / math.hypot(sa, sb)
            lines += ["", f"{cross.source} fits {name} = {va:.3g} +/- {sa:.2g}, {cross.target} {vb:.3g} +/- {sb:.2g}: "
                      f"{apart:.1f} standard errors apart. Where they differ by more than a few, one factor cannot "
                      "serve both trips: a load the physics leaves out (of the order of the difference times the "
                      "string's normal force) differs between them, which no friction factor transfers."]
    zones = zone_scatter(reports)
    zone_words = "; ".join(f"{ZONE_WORDS[zone]} {ratio:.2f} times the scatter between the ends and "
                           f"{100.0 * beyond:.2f} % of its {count} samples above {FLAG_SIGMA:g} times its own"
                           for zone, (count, ratio, beyond) in zones.items())
    lines += ["", f"Overpull flags: a pull is flagged when the mean of measured - forecast over any stretch of "
              f"its steady samples, from one sample to {OVERPULL_LENGTH_M:g} m of block travel and two samples more, "
              "exceeds the forecast band updated "
              f"with the pull's other steady samples by {FLAG_SIGMA:g} standard deviations (`flags.py`), the "
              "band centred where the earlier strokes' steady samples lie beside their strokes' figures "
              "(`forecast.steady_offset`: the figure is the expected median of a stroke's samples, which the "
              "shape of the load within a stroke moves the samples from); a "
              "lowering stroke the other way round, for a set-down. A stretch shorter than "
              f"{OVERPULL_LENGTH_M:g} m is judged against the scatter the earlier strokes' samples give where it "
              f"lies: in the stroke's first {OVERPULL_LENGTH_M:g} m (the break-over) against theirs there, between "
              f"the ends against theirs between, and one of {SHORTEST_AT_STOP} samples or more that reaches into its "
              f"last {OVERPULL_LENGTH_M:g} m, where the block stops and the reading rings in spikes that no scatter "
              "bounds, by its lowest sample against the lowest samples' mean and scatter on the earlier strokes there "
              f"(`forecast.stop_stretch_lows`; from the {STOP_LOWS_STROKES + 1}th stroke on): a spike of one sample "
              "does not raise a stretch's lowest sample, an anomaly over the whole stretch does. The steady samples about their "
              "stroke's mean, every trip's in units of its scatter between the ends (measured - forecast, taken "
              f"the other way on a lowering stroke): {zone_words}, against "
              f"{100.0 * GAUSSIAN_BEYOND:.2f} % for a normal scatter. Measured by injecting synthetic anomalies into "
              "the real logs one at a time (`injections.py`: at random strokes from the "
              f"{FIRST_SCORED_PULL}th on, over 1, 2 or 3 consecutive steady samples at a random place; the fit and "
              "band of a stroke come from the strokes before it, so they do not see its anomaly), and false "
              "alarms counted on the logs as they are. Found, by size and by the log samples the anomaly covers:", "",
              "| trip | 50 kN: 1 / 2 / 3 samples | 100 kN: 1 / 2 / 3 | 150 kN: 1 / 2 / 3 | false alarms per 100 "
              f"strokes | median flag limit, samples in {OVERPULL_LENGTH_M:g} m | target |",
              "|---|---|---|---|---|---|---|"]
    for report in reports:
        flags = report.flags
        cells = [" / ".join(f"{_fmt(flags.detected.get((size, span), math.nan), 0)}" for span in SPANS) + " %"
                 if any(math.isfinite(flags.detected.get((size, span), math.nan)) for span in SPANS) else "none"
                 for size in OVERPULL_SIZES_N]
        passed = flags.spanning(100e3, 2) >= DETECT_100_PERCENT and flags.spanning(50e3, 3) >= DETECT_50_PERCENT \
            and flags.false_alarms_per_100 <= FALSE_ALARMS_PER_100
        later = report.forecasts[FIRST_SCORED_PULL - 1:]
        limit = float(np.median([f.flag_limit_N for f in later])) / 1e3 if later else math.nan
        samples = float(np.median([window_samples(report.data.trip, f.pull) for f in later])) if later else math.nan
        lines.append(f"| {report.data.trip.name} | {' | '.join(cells)} | {_fmt(flags.false_alarms_per_100, 1)} "
                     f"({flags.pulls} strokes) | {_fmt(limit, 0)} kN, {_fmt(samples, 0)} | "
                     f">= {DETECT_100_PERCENT:g} % of 100 kN over 2+, >= {DETECT_50_PERCENT:g} % of 50 kN over 3, "
                     f"<= {FALSE_ALARMS_PER_100:g}: {'pass' if passed else 'FAIL'} |")
    lines += ["", "Where a 50 kN overpull is missed, the flag limit lies near or above 50 kN: the forecast's and "
              f"the samples' scatter over the few samples a {OVERPULL_LENGTH_M:g} m stretch holds (at 10 s sampling "
              "one or two) leave no room below it.",
              ""]
    lines += [f"![forecast {report.data.trip.name}]({report.data.trip.name}/{FORECAST_PLOT})" for report in reports]
    return lines + [""]


def branch_split(compared: list) -> tuple[float, float, float, float] | None:
    """A prediction's error split by the strokes' direction, for a trip that pulls and lowers: the
    mean of measured - predicted (N) over its pulls, m_up, and over its lowering strokes, m_down,
    give the part in both directions (m_up + m_down) / 2 and the part that moves the branches
    apart (m_up - m_down) / 2 (a friction factor or a sheave efficiency too small adds to the
    latter, a string too light or a tare too low to the former); with m_up and m_down.  None
    where the strokes go one way only."""
    up = [-c.steady_error_N for c in compared if not c.pull.lowering]
    down = [-c.steady_error_N for c in compared if c.pull.lowering]
    if not up or not down:
        return None
    pulls, lowered = float(np.mean(up)), float(np.mean(down))
    return 0.5 * (pulls + lowered), 0.5 * (pulls - lowered), pulls, lowered


ZONE_WORDS = {"start": f"in the first {OVERPULL_LENGTH_M:g} m", "between": "between the ends",
              "stop": f"in the last {OVERPULL_LENGTH_M:g} m"}
GAUSSIAN_BEYOND = 0.5 * math.erfc(FLAG_SIGMA / math.sqrt(2.0))   # a normal variable's share above FLAG_SIGMA sd


def zone_scatter(reports: list[ForecastReport]) -> dict[str, tuple[int, float, float]]:
    """Per zone of a stroke's steady samples (its first and its last window of 3 m of travel, the
    last taking a sample both hold, and between them, as :func:`flags.highest_stretch` judges
    them): the samples, their RMS about their stroke's mean residual (taken the other way on a
    lowering stroke) over that between the ends, and the share of them above FLAG_SIGMA times
    their own RMS, on the side the flag judges; every trip's residuals in units of its RMS between
    the ends, then pooled."""
    pooled: dict[str, list[float]] = {zone: [] for zone in ZONE_WORDS}
    for report in reports:
        zones: dict[str, list[float]] = {zone: [] for zone in ZONE_WORDS}
        for forecast in report.forecasts:
            c = forecast.compared
            residual = forecast.pull.direction * (c.measured_steady - c.predicted_steady)
            if residual.size < 2:
                continue
            residual = residual - residual.mean()
            start, stop = stretch_zones(residual.size, 1, window_samples(report.data.trip, forecast.pull))
            for zone, where in (("start", start), ("stop", stop), ("between", ~start & ~stop)):
                zones[zone] += residual[where].tolist()
        between = np.asarray(zones["between"])
        if between.size < 2:
            continue
        unit = math.sqrt(float(np.mean(between ** 2)))
        for zone, values in zones.items():
            pooled[zone] += [value / unit for value in values]
    found = {}
    for zone, values in pooled.items():
        values = np.asarray(values)
        if values.size:
            rms = math.sqrt(float(np.mean(values ** 2)))
            found[zone] = (int(values.size), rms, float(np.mean(values > FLAG_SIGMA * rms)))
    return found


def shared_tubular(a: Trip, b: Trip) -> bool:
    """Whether the strings of two trips share a tubular: a section other than a BHA of the same
    outer and inner diameter and mass per metre in both (the cross-trip target's "same string")."""
    def tubulars(trip: Trip) -> set[tuple[float, float, float]]:
        return {(s.od_m, s.id_m, s.linear_mass_kg_per_m) for s in trip.string if not s.bha}
    return bool(tubulars(a) & tubulars(b))


def cross_same_well(cross: CrossTrip, by_name: dict[str, ForecastReport]) -> bool:
    return by_name[cross.source].data.trip.well == by_name[cross.target].data.trip.well
