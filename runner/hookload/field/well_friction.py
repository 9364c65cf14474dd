"""The friction factor's trend across the trips of a well: each trip's factors fitted per pull
(:mod:`.friction_trend`) placed after the well's earlier trips, in log time, and the trend test
applied from one trip to the next.

"The purpose of friction analysis is to determine whether borehole conditions are improving or
deteriorating" from one trip to the next as along one (the thesis, section 2.3.5, after Bible,
Hedayati & Choo, SPE 22551, 1991).  A trip is compared with the latest earlier trip of the well
that fits the same factor on strokes of the same direction: pick-up (pulling) and slack-off
(lowering) factors back-calculated in the same hole differ as the model's two branches do
(F-4's tubing pulled and the string run in the next night, docs/field/README.md), so a trip in
after a trip out would read a "rise" that is no change of the hole.  The earlier trip's factors of that direction give
the baseline (:func:`.friction_trend.baseline`: their mean, their scale at least the median of
their fits' standard deviations), and the one-sided CUSUM of the later trip's factors over it
(:func:`.friction_trend.cusum`, k = 0.5, h = 5: Page 1954, Montgomery 2009, section 9.1) alarms at
the first of its pulls where the rise is beyond the earlier trip's scatter.  Where a pull alone
does not inform the factor (its fit's standard deviation near the prior's, :data:`UNINFORMED`:
a shallow or near-vertical string, whose load friction hardly changes), the comparison is made
but said to be uninformative.
"""
from __future__ import annotations

import datetime
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .forecast import PRIOR_SD, TripData, load_priors, one_pull_ahead, prepared
from .friction_trend import CUSUM_K, FrictionTrend, PullFriction, baseline, cusum, friction_trend
from .trip import Trip

BRANCHES = {False: "pulling", True: "lowering"}
UNINFORMED = 0.9   # a median fit standard deviation above this fraction of the prior's: the pulls do not tell it


@dataclass(frozen=True)
class TripFactors:
    """One trip's factors per pull: its name, its log's start (UTC), its friction trend and the
    width of its bands in standard deviations (the trip's ``[forecast] band_sigma``)."""

    name: str
    start: datetime.datetime
    trend: FrictionTrend
    band_sigma: float = 2.0

    def branch(self, lowering: bool) -> list[PullFriction]:
        return [p for p in self.trend.pulls if p.lowering == lowering]

    def moment(self, pull: PullFriction) -> datetime.datetime:
        return self.start + datetime.timedelta(seconds=pull.time_s)


@dataclass(frozen=True)
class TripStep:
    """A trip's strokes of one direction against the latest earlier trip's of the same: the
    earlier trip's baseline (mean, scale), the later trip's mean, its rise in units of the scale,
    the CUSUM after each of its pulls, the pull that alarms (None: none) and whether the pulls
    inform the factor at all."""

    branch: str
    before: str
    after: str
    baseline: tuple[float, float]
    mean: float
    cusum: np.ndarray
    alarm: int | None
    informative: bool

    @property
    def rise(self) -> float:
        return (self.mean - self.baseline[0]) / self.baseline[1]

    def as_dict(self) -> dict:
        return {"branch": self.branch, "before": self.before, "after": self.after, "baseline_mean": self.baseline[0],
                "baseline_scale": self.baseline[1], "mean": self.mean, "rise_in_scales": self.rise,
                "alarm_pull": self.alarm, "cusum": [float(v) for v in self.cusum], "informative": self.informative}


@dataclass(frozen=True)
class WellFriction:
    """The trips of one well in log time, each with its factors, and the steps between them."""

    well: str
    trips: list[TripFactors]
    steps: list[TripStep]

    def opposed(self) -> list[tuple[TripStep, TripStep]]:
        """The trips whose pulling and lowering factors moved apart from the earlier trips' beyond
        :data:`CUSUM_K` scales each: friction raises the pick-up load and lowers the slack-off load
        (the hook load is the string's weight plus or minus its drag: the thesis, section 2.3), so
        its rise raises the factors of both directions; one up and one down is a load shift on both
        branches (the string's weight, the pumps), not friction."""
        pairs = []
        for trip in self.trips:
            both = {s.branch: s for s in self.steps if s.after == trip.name}
            if len(both) == 2 and both["pulling"].rise * both["lowering"].rise < 0 and \
                    min(abs(both["pulling"].rise), abs(both["lowering"].rise)) > CUSUM_K:
                pairs.append((both["pulling"], both["lowering"]))
        return pairs

    def as_dict(self) -> dict:
        return {"well": self.well, "trips": [{"trip": t.name, "start_utc": t.start.isoformat(),
                                              "parameter": t.trend.parameter,
                                              "pulls": [{"pull": p.number, "time_utc": t.moment(p).isoformat(),
                                                         "bit_depth_m": p.bit_depth_m, "factor": p.factor, "sd": p.sd,
                                                         "lowering": p.lowering} for p in t.trend.pulls]}
                                             for t in self.trips],
                "steps": [s.as_dict() for s in self.steps],
                "opposed": [pulling.after for pulling, _ in self.opposed()]}


def _informative(pulls: list[PullFriction], parameter: str) -> bool:
    return bool(pulls) and float(np.median([p.sd for p in pulls])) < UNINFORMED * PRIOR_SD[parameter]


def well_friction(well: str, trips: list[tuple[Trip, FrictionTrend]]) -> WellFriction:
    """The trips (of one well) in the order of their logs, and each trip's strokes of each
    direction against the latest earlier trip with strokes of that direction fitting the same
    factor (module description)."""
    ordered = sorted((TripFactors(trip.name, trip.log.start, found, trip.band_sigma) for trip, found in trips),
                     key=lambda t: t.start)
    steps = []
    for at, later in enumerate(ordered):
        for lowering, branch in BRANCHES.items():
            pulls = later.branch(lowering)
            earlier = next((t for t in reversed(ordered[:at])
                            if t.trend.parameter == later.trend.parameter and t.branch(lowering)), None)
            if not pulls or earlier is None:
                continue
            before = earlier.branch(lowering)
            mean, scale = baseline(before)
            found, alarm = cusum(pulls, mean, scale)
            informative = _informative(before, later.trend.parameter) and _informative(pulls, later.trend.parameter)
            steps.append(TripStep(branch, earlier.name, later.name, (mean, scale),
                                  float(np.mean([p.factor for p in pulls])), found, alarm, informative))
    return WellFriction(well, ordered, steps)


def earlier_trends(trip: Trip, priors: list[TripData]) -> list[tuple[Trip, FrictionTrend]]:
    """The friction trend of each of ``trip``'s ``priors`` (its ``[forecast] priors``, prepared)
    of its own well, as ``hookload diagnose`` makes it on that trip: forecast one pull ahead around
    its own priors (the ones among ``priors`` reused, others read; raises TripError naming the
    item)."""
    known = {data.trip.path.resolve(): data for data in priors}
    found = []
    for data in (p for p in priors if p.trip.well == trip.well):
        own = [known.get(path.resolve()) for path in data.trip.priors]
        if None in own:
            own = [known.get(p.path.resolve()) or prepared(p) for p in load_priors(data.trip)]
        found.append((data.trip, friction_trend(data, one_pull_ahead(data, own))))
    return found


def wells(trips: list[tuple[Trip, FrictionTrend]]) -> list[WellFriction]:
    """:func:`well_friction` for each well of ``trips`` (by the trip files' ``well_name``; a trip
    that names none is a well of its own), in the order the wells first appear."""
    grouped: dict[str, list] = {}
    for trip, found in trips:
        grouped.setdefault(trip.well or trip.name, []).append((trip, found))
    return [well_friction(well, members) for well, members in grouped.items()]


def file_name(well: str) -> str:
    """The well's name as a file name: '15/9-F-9 A' -> '15-9-F-9_A'."""
    return re.sub(r"[^A-Za-z0-9.-]+", lambda m: "-" if "/" in m.group() else "_", well).strip("_-") or "well"


def markdown(found: WellFriction) -> list[str]:
    """The well's trips (pulls, mean factor per direction) and its steps as Markdown lines."""
    lines = ["| trip | log start (UTC) | factor | strokes pulling / lowering | mean pulling | mean lowering "
             "| a stroke's fit sd (median) |", "|---|---|---|---|---|---|---|"]
    for t in found.trips:
        means = [np.mean([p.factor for p in t.branch(lowering)]) if t.branch(lowering) else math.nan
                 for lowering in BRANCHES]
        sd = float(np.median([p.sd for p in t.trend.pulls])) if t.trend.pulls else math.nan
        told = "" if _informative(t.trend.pulls, t.trend.parameter) else \
            f" (the prior's {PRIOR_SD[t.trend.parameter]:g}: a stroke alone does not tell the factor)"
        lines.append(f"| {t.name} | {t.start:%Y-%m-%d %H:%M} | {t.trend.parameter} | {len(t.branch(False))} / "
                     f"{len(t.branch(True))} | {_number(means[0])} | {_number(means[1])} | {_number(sd)}{told} |")
    lines.append("")
    if not found.steps:
        lines += ["No trip of the well follows an earlier one with strokes of the same direction fitting the same "
                  "factor: nothing to compare.", ""]
        return lines
    lines += ["| from | to | direction | baseline (mean +/- scale) | mean after | rise (scales) | trend alarm |",
              "|---|---|---|---|---|---|---|"]
    for s in found.steps:
        alarm = "none" if s.alarm is None else f"pull {s.alarm}"
        if not s.informative:
            alarm += " (the pulls alone do not tell the factor)"
        lines.append(f"| {s.before} | {s.after} | {s.branch} | {s.baseline[0]:.3f} +/- {s.baseline[1]:.3f} | "
                     f"{s.mean:.3f} | {s.rise:+.2f} | {alarm} |")
    lines.append("")
    for pulling, lowering in found.opposed():
        lines += [f"{pulling.after}: its pulling factor moved {pulling.rise:+.2f} scales and its lowering factor "
                  f"{lowering.rise:+.2f}: a rise of friction raises both, so this is a load shift on both branches "
                  "(the string's weight, the pumps) rather than friction.", ""]
    return lines


def _bands(found: WellFriction) -> str:
    return "/".join(f"{b:g}" for b in dict.fromkeys(t.band_sigma for t in found.trips))


def _number(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{value:.3f}"


COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:olive")


def plot(found: WellFriction, path: Path) -> Path:
    """The factor per pull of every trip of the well against bit depth and against log time, each
    trip its colour (filled: pulling, hollow: lowering), its band the trip's ``band_sigma``
    standard deviations, each step's alarm marked."""
    from .outputs import _figure, _save, finish

    figure, axes = _figure(1, 2, figsize=(11, 4.8), sharey=True)
    alarms = {(s.after, s.alarm) for s in found.steps if s.alarm is not None}
    for colour, t in zip(COLOURS * (1 + len(found.trips) // len(COLOURS)), found.trips):
        for lowering, branch in BRANCHES.items():
            pulls = t.branch(lowering)
            if not pulls:
                continue
            factor = np.array([p.factor for p in pulls])
            band = t.band_sigma * np.array([p.sd for p in pulls])
            depth = np.array([p.bit_depth_m for p in pulls])
            moments = [t.moment(p) for p in pulls]
            for ax, x in ((axes[0], depth), (axes[1], moments)):
                ax.errorbar(x, factor, yerr=band, fmt="o", ms=4, capsize=2, color=colour,
                            mfc="none" if lowering else colour, lw=0.8,
                            label=f"{t.name}, {branch}" if ax is axes[0] else None)
            marked = [i for i, p in enumerate(pulls) if (t.name, p.number) in alarms]
            for i in marked:
                axes[0].plot(depth[i], factor[i], "r^", ms=10)
                axes[1].plot(moments[i], factor[i], "r^", ms=10)
    if alarms:
        axes[0].plot([], [], "r^", ms=10, label="trend alarm across trips")
    axes[0].invert_xaxis()
    axes[0].set_xlabel("bit depth at the stroke's start (m MD)")
    axes[1].set_xlabel("log time (UTC)")
    parameters = {t.trend.parameter for t in found.trips}
    axes[0].set_ylabel(f"{parameters.pop() + ' ' if len(parameters) == 1 else ''}friction factor (-)")
    axes[0].set_title(f"well {found.well}", fontsize=9, loc="left")
    axes[1].tick_params(axis="x", labelrotation=30)
    for ax in axes:
        ax.grid(alpha=0.3)
    finish(figure, axes[0], f"Each point: the friction factor fitted on that stroke alone (the forecaster's fit, the "
           f"trip's other fitted values held at its last fit), its band +/- {_bands(found)} sd; a trip's strokes of "
           "each direction are judged against the latest earlier trip's of the same direction (one-sided CUSUM).")
    return _save(figure, path)
