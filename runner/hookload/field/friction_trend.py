"""The friction factor's trend along a trip: the factor fitted on each pull alone, its band, and
an alarm when it rises beyond its scatter.

"The purpose of friction analysis is to determine whether borehole conditions are improving or
deteriorating": an increasing friction factor suggests that restrictions are created (the
thesis, section 2.3.5, after Bible, Hedayati & Choo, SPE 22551, 1991).  Each pull's factor is the
forecaster's MAP fit (:func:`forecast.fit`) on that pull alone, around the trip file's value with
the forecaster's prior (:data:`forecast.PRIOR_SD`), the other fitted parameters (a BHA's mass)
held at the forecaster's last fit; its standard deviation is the fit's.

**The alarm.**  The factors of the first :data:`BASELINE_PULLS` pulls give the baseline: their
mean m0 and standard deviation s0, at least the median of their fits' own standard deviations:
each factor is known to its fit's standard deviation only (a pull's figure rests on a few log
samples, whose scatter the sampling floor of docs/field measures), so that a few pulls alike at
the start give neither a zero scale nor one below what a single pull's factor can be told to
(F-4's first six scatter 0.0091 about 0.197, its fits' standard deviations are 0.018).  From the next pull on, the one-sided
CUSUM of z_k = (mu_k - m0) / s0, S_k = max(0, S_(k-1) + z_k - k_ref), alarms at the first pull
with S_k > h (Page, Biometrika 41, 1954; Montgomery, Introduction to Statistical Quality Control,
6th ed., 2009, section 9.1: k_ref = 0.5 and h = 5 keep the in-control run length near 465 pulls
for a normal z).  Across the trips of a well: :mod:`.well_friction`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .calibration import applied, current_value
from .forecast import PRIOR_SD, PullForecast, PullPredictions, TripData, fit
from .trip import FRICTION_FACTORS

BASELINE_PULLS = 6
CUSUM_K = 0.5
CUSUM_H = 5.0
ONE_FACTOR = "friction"


@dataclass(frozen=True)
class PullFriction:
    """One pull's friction factor: the pull's number, its start time (s from the log's start) and
    bit depth (m MD), the factor and its standard deviation, and whether the stroke lowered."""

    number: int
    time_s: float
    bit_depth_m: float
    factor: float
    sd: float
    lowering: bool = False


@dataclass(frozen=True)
class FrictionTrend:
    """The factors of a trip's pulls, the baseline (mean, standard deviation), the CUSUM after
    each pull (NaN over the baseline) and the pull that alarms (None: none)."""

    parameter: str
    pulls: list[PullFriction]
    baseline: tuple[float, float]
    cusum: np.ndarray
    alarm: int | None

    def as_dict(self) -> dict:
        return {"parameter": self.parameter, "baseline_mean": self.baseline[0], "baseline_sd": self.baseline[1],
                "baseline_pulls": min(BASELINE_PULLS, len(self.pulls)), "cusum_k": CUSUM_K, "cusum_h": CUSUM_H,
                "alarm_pull": self.alarm,
                "pulls": [{"pull": p.number, "time_s": p.time_s, "bit_depth_m": p.bit_depth_m, "factor": p.factor,
                           "sd": p.sd, "lowering": p.lowering, "cusum": None if not math.isfinite(s) else float(s)}
                          for p, s in zip(self.pulls, self.cusum)]}


def trend_parameter(data: TripData) -> str:
    """The friction factor the trip's ``[calibration] fit`` names first (one factor for both
    where it names none)."""
    return next((name for name in data.trip.calibrate if name in (*FRICTION_FACTORS, ONE_FACTOR)), ONE_FACTOR)


def pull_factors(data: TripData, forecasts: list[PullForecast] = (), model: PullPredictions | None = None
                 ) -> tuple[str, list[PullFriction]]:
    """The friction factor fitted on each pull of ``data`` alone (module description)."""
    model = model or PullPredictions()
    model.learn_ends(data.compared)
    held = forecasts[-1].fit.as_dict() if forecasts else {}
    return trend_parameter(data), [pull_factor(data, index, held, model) for index in range(len(data.pulls))]


def pull_factor(data: TripData, index: int, held: dict[str, float], model: PullPredictions) -> PullFriction:
    """The trend's factor fitted on pull ``index`` of ``data`` alone, the other fitted parameters
    of ``held`` (all but the friction factors: a BHA's or a section's mass) applied first."""
    name = trend_parameter(data)
    others = {key: value for key, value in held.items() if key != name and key not in (*FRICTION_FACTORS, ONE_FACTOR)}
    trip = applied(data.trip, others)
    prior = (np.array([current_value(trip, name)]), np.array([PRIOR_SD[name]]))
    pull = data.pulls[index]
    single = TripData(trip, [pull], data.slips, data.reading, [data.compared[index]],
                      key=("pull friction", _known(data), index, tuple(sorted(others.items()))))
    fitted = fit(single, 1, [], (name,), model, prior=prior)
    return PullFriction(pull.number, pull.start_time_s, pull.bit_depth_start_m, float(fitted.values[0]),
                        float(math.sqrt(fitted.covariance[0, 0])), bool(pull.lowering))


def _known(data: TripData) -> object:
    return id(data) if data.key is None else data.key


def baseline(pulls: list[PullFriction]) -> tuple[float, float]:
    """The mean of the pulls' factors and their scale: the factors' standard deviation, at least
    the median of their fits' standard deviations (module description)."""
    factors = np.array([p.factor for p in pulls])
    sds = np.array([p.sd for p in pulls])
    mean = float(factors.mean()) if factors.size else math.nan
    spread = float(factors.std(ddof=1)) if factors.size > 1 else 0.0
    return mean, (max(spread, float(np.median(sds))) if sds.size else math.nan)


def cusum(pulls: list[PullFriction], mean: float, scale: float) -> tuple[np.ndarray, int | None]:
    """The one-sided CUSUM of the pulls' factors' rise over ``mean`` in units of ``scale`` after
    each pull, and the number of the first pull at which it passes :data:`CUSUM_H` (None: none)."""
    found, alarm, total = np.empty(len(pulls)), None, 0.0
    for k, pull in enumerate(pulls):
        total = max(0.0, total + (pull.factor - mean) / scale - CUSUM_K)
        found[k] = total
        if alarm is None and total > CUSUM_H:
            alarm = pull.number
    return found, alarm


def trend(parameter: str, pulls: list[PullFriction]) -> FrictionTrend:
    """The baseline, CUSUM and alarm of the pulls' factors (module description)."""
    mean, scale = baseline(pulls[:BASELINE_PULLS])
    after, alarm = cusum(pulls[BASELINE_PULLS:], mean, scale)
    return FrictionTrend(parameter, pulls, (mean, scale), np.concatenate([np.full(min(BASELINE_PULLS, len(pulls)),
                                                                                  np.nan), after]), alarm)


def friction_trend(data: TripData, forecasts: list[PullForecast] = (),
                   model: PullPredictions | None = None) -> FrictionTrend:
    """The trip's friction trend: :func:`pull_factors` and :func:`trend`."""
    return trend(*pull_factors(data, forecasts, model))


def best_detection(base: float, scale: float, rise: float, over: int, within: int, false_alarm: float) -> float:
    """The probability that any test finds, by the ``within``-th pull of its start, a rise of the
    factor from ``base`` by ``rise`` (a fraction) spread linearly over ``over`` pulls (as
    :func:`friction_rise` makes it), alarming on a trip without it with probability
    ``false_alarm``, where each pull's factor scatters normally by ``scale``: the Neyman-Pearson
    test of that known signal, its start known too, detects it with P_D = Phi(d - Phi^-1(1 - P_FA)),
    d = sqrt(sum of the rise's squares over those pulls) / scale (Kay, Fundamentals of Statistical
    Signal Processing II: Detection Theory, 1998, section 4.3, the replica-correlator).  No test
    that must also find the start does better: the bound the trend target is measured against."""
    from statistics import NormalDist

    pulls = np.arange(1, within + 1)
    lifted = base * rise * np.minimum(1.0, pulls / over)
    normal = NormalDist()
    return normal.cdf(math.sqrt(float(lifted @ lifted)) / scale - normal.inv_cdf(1.0 - false_alarm))


def friction_rise(data: TripData, start: int, rise: float, over: int, value: float,
                  model: PullPredictions | None = None) -> dict[int, float]:
    """The load (N) the model adds to each pull from position ``start`` on when the trend's factor
    grows from ``value`` by ``rise`` (a fraction) over ``over`` pulls (linearly, then held): the
    difference of its loads at the two factors, by pull position."""
    model = model or PullPredictions()
    name = trend_parameter(data)
    lifts = {}
    for index in range(start, len(data.pulls)):
        grown = value * (1.0 + rise * min(1.0, (index - start + 1) / over))
        lifts[index] = model.pull(data, index, {name: grown}) - model.pull(data, index, {name: value})
    return lifts


def with_friction_rise(data: TripData, start: int, rise: float, over: int, value: float,
                       model: PullPredictions | None = None) -> TripData:
    """``data`` with the measured loads of the pulls raised by :func:`friction_rise` (the same
    load added to every sample of a pull)."""
    compared = list(data.compared)
    for index, lift in friction_rise(data, start, rise, over, value, model).items():
        c = compared[index]
        compared[index] = replace(c, measured_steady=c.measured_steady + lift, measured_moving=c.measured_moving + lift)
    return replace(data, compared=compared, key=("friction rise", _known(data), start, rise, over))
