"""Forecasts of a trip's pulls: each pull predicted before it is looked at, from what came
before it, with an uncertainty band; the same fit transferred from one trip to another.

**The fit.**  The parameters ``theta`` (the trip's ``[calibration] fit``: friction factors, a
BHA's mass) are the maximum a posteriori estimate of the steady pulling loads: they minimise
sum_k r_k^2 / s^2 + sum_j (theta_j - theta0_j)^2 / sd_j^2, r_k = measured_k - predicted_k, with
a Gaussian prior around the trip file's values (sd :data:`PRIOR_SD`) so that a factor the pulls
cannot see (friction in a vertical hole) stays where the file puts it (Gauss-Newton on the
augmented least-squares problem; Nocedal & Wright, Numerical Optimization, 2nd ed., 10.3;
Gelman et al., Bayesian Data Analysis, 3rd ed., 14.2 for the prior as extra observations).
Earlier trips that the trip file names as priors enter as that prior: their friction factors
fitted on all their pulls, with that fit's variance plus PRIOR_SD^2 for how far a factor may move
from one trip to the next (the factors of two trips of one well differ by several of their
standard errors, docs/field), so that the trip's own pulls take over as they come.  An earlier
window of the same trip (the trip file's own log, where the trip is read from a later one with
``--log``) is no other trip: its pulls are continued, in the fit with every value shared and in the
samples' scatter of the flags, so that a later window is forecast as the whole log would forecast it
(docs/field, "A later window").
``measured_k`` is the median of pull k's moving samples (its steady samples where it has fewer
than three moving ones); ``predicted_k`` the median of the model's steady loads at those samples
(:mod:`scoring`), at the values tried.

**The band.**  The residual scale s^2 = (sum r^2 + nu0 s0^2) / (m - p + nu0), nu0 = 2 pseudo-pulls
of scatter s0 = :data:`PULL_SCATTER_N` (a scale prior, so that two pulls do not give a zero
band); covariance C = (J^T J / s^2 + diag(1 / sd^2))^-1; the forecast's standard deviation
sigma_k = sqrt(g_k C g_k^T + s^2), g_k the forecast pull's sensitivity.  The band is
prediction +/- ``band_sigma`` sigma_k (the trip's ``[forecast] band_sigma``, default 2).

**Flags.**  A pull's offset b from its forecast is N(0, sigma_k^2) before the pull; its steady
samples outside a stretch of :data:`OVERPULL_LENGTH_M` of block travel (m samples, residuals r
about b of scatter e: the earlier pulls' samples about their pull's mean) update it to
b' = v kappa sum(r) / e^2 with variance v = 1 / (1 / sigma_k^2 + kappa m / e^2) (the
normal-normal update, Gelman et al., Bayesian Data Analysis, 3rd ed., 2.5), kappa = e^2 /
(n e_n^2) <= 1 the share of independent samples: e_n is the scatter of the means of n
consecutive samples about their pull's mean on the earlier pulls, which the samples'
correlation (string dynamics at 2-3 s sampling) makes larger than e / sqrt(n).  The stretch's
mean residual over its n samples exceeds b' by x; the pull is flagged as an overpull when
x > FLAG_SIGMA sqrt(v + e_n^2) for any stretch (of one sample up to the n samples in
OVERPULL_LENGTH_M and :data:`flags.LONGER_STRETCHES` more, each with its own e_n; those shorter
than OVERPULL_LENGTH_M with the e_n of the earlier pulls' samples where they lie, in the first
OVERPULL_LENGTH_M of travel or clear of both ends; one that reaches into the last, where the block
stops and the reading rings in spikes, by its lowest sample, :func:`stop_stretch_lows`): the band,
updated with the pull's own other samples, exceeded; or when the mean of all its steady samples
exceeds the forecast by FLAG_SIGMA sigma_k (an anomaly over the whole of a short pull, which leaves no sample to update
the band with).  A lowering stroke is flagged the other way round, for a set-down: the load
below its forecast (weight taken by a ledge or tight spot).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from .flags import LONGER_STRETCHES, SHORTEST_AT_STOP, SHORTEST_STRETCH, overpull_statistic, stretch_zones, window_samples
from .calibration import (BHA_MASS, BOUNDS, FLUID_DENSITY, ITERATIONS, SECTION_MASS, applied, current_value,
                          difference_cell, difference_step)
from .model import steady_pulling_load
from .pulls import Pull, SlipsPeriod, block_velocity
from .scoring import PullSamples, Reading, compare_pull, median, predicted_at, predicted_over, reading_offsets
from .stroke_ends import NO_ENDS, StrokeEnds, learned
from .trip import Trip

PULL_SCATTER_N = 15e3      # N, prior scale of a pull's residual: F-4's fits leave 10-11 kN (docs/field)
PRIOR_SCALE_PULLS = 2.0    # nu0, pseudo-pulls of that scatter
PRIOR_SD = {"cased_hole": 0.1, "open_hole": 0.1, "friction": 0.1,   # sd of a friction factor's prior
            FLUID_DENSITY: 150.0}   # kg/m3, sd of the hole fluid's density: seawater to a light mud
BHA_PRIOR_FRACTION = 0.5   # sd of a BHA mass's prior, as a fraction of the file's value
SECTION_PRIOR_FRACTION = 0.1   # sd of a marked section's mass prior, as a fraction of the file's value: F-4's 7 in
                               # tubing fits 13 % below its plain body (docs/field), beyond API 5CT's -3.5 % mass tolerance
FIRST_SCORED_PULL = 6      # the one-ahead target counts from this pull on
STOP_LOWS_STROKES = FIRST_SCORED_PULL - 1   # earlier strokes before a stroke's last 3 m is judged by short stretches
STEADY_OFFSET_STROKES = 3   # earlier strokes of a direction the steady samples' offset is learned from
TOLERANCE = 0.01   # a step below 1 % of every parameter's standard deviation ends the fit
HALVINGS = 10      # a step that raises the sum of squares is halved up to this many times (backtracking)


class ForecastError(ValueError):
    """A forecast that cannot be made as asked (an injected overpull outside every pull)."""


@dataclass(frozen=True)
class TripData:
    """A trip with its pulls and in-slips periods, each pull compared at the file's values.
    ``key``: what :class:`PullPredictions` knows the pulls by; by default the object itself, and
    for a log that grows (the live monitor) one key for every longer prefix of it, so that a pull
    keeps the predictions it was first given."""

    trip: Trip
    pulls: list[Pull]
    slips: list[SlipsPeriod]
    reading: Reading
    compared: list[PullSamples]
    key: object = None


def prepare(trip: Trip, pulls: list[Pull], slips: list[SlipsPeriod], reading: Reading = Reading(),
            key: object = None) -> TripData:
    """The trip's pulls compared at the file's parameter values (see the module description)."""
    return TripData(trip, pulls, slips, reading, [compare_pull(trip, pull, slips, reading) for pull in pulls], key)


def _known_as(data: TripData) -> object:
    return id(data) if data.key is None else data.key


@dataclass(frozen=True)
class Fit:
    """Fitted parameter values, their covariance, the residual scale s (N) and the pulls used."""

    names: tuple[str, ...]
    values: np.ndarray
    covariance: np.ndarray
    scale_N: float
    pulls_used: int
    iterations: int = 0
    prior_means: np.ndarray | None = None
    prior_sds: np.ndarray | None = None

    def prior(self) -> dict[str, dict[str, float | None]]:
        """The prior the fit was made around: per parameter its mean and standard deviation
        (None: no prior, the values from the strokes alone)."""
        if self.prior_means is None:
            return {}
        return {name: {"mean": float(mean), "sd": float(sd) if math.isfinite(sd) else None}
                for name, mean, sd in zip(self.names, self.prior_means, self.prior_sds)}

    def as_dict(self) -> dict[str, float]:
        return dict(zip(self.names, map(float, self.values)))

    def standard_errors(self) -> dict[str, float]:
        return dict(zip(self.names, map(float, np.sqrt(np.diag(self.covariance)))))


def shared_values(values: dict[str, float]) -> dict[str, float]:
    """The part of ``values`` that applies to another trip of the same well: all but a BHA's mass
    (the friction factors, the hole fluid's density, a marked section's mass)."""
    return {name: value for name, value in values.items() if name != BHA_MASS}


class PullPredictions:
    """Steady predictions of pulls (N) at parameter values, remembered (the fit asks again), the
    strokes' ends read as :attr:`ends` has them (:mod:`stroke_ends`; set by whoever fits: the
    figures are remembered without them, which move them by a constant of each stroke).
    ``learns_ends``: whether the fits that use it learn the ends from the strokes they see, or read
    every sample as the steady model does."""

    def __init__(self, learns_ends: bool = True):
        self.learns_ends = learns_ends
        self.ends: StrokeEnds = NO_ENDS
        self.known: dict = {}
        self.slopes: dict = {}
        self.velocities: dict = {}
        self.offsets: dict = {}

    def learn_ends(self, compared) -> StrokeEnds:
        """Set :attr:`ends` to what the strokes ``compared`` (compared without ends) give, if the
        model learns them; returns them."""
        if self.learns_ends:
            self.ends = learned(compared)
        return self.ends

    def sensitivity(self, data: TripData, index: int, values: dict[str, float], names: tuple[str, ...],
                    own: bool) -> np.ndarray:
        """d prediction / d parameter of pull ``index`` (N per unit), by forward differences at
        the values it is first asked at within a cell of one difference step of every parameter
        (then kept: the loads are nearly linear in the parameters, so the fit's steps use it as a
        chord while they stay in the cell, and a new one beyond it; the fit's residuals are exact)."""
        shared = values if own else shared_values(values)
        cell = tuple(difference_cell(name, shared[name]) if name in shared else 0 for name in names)
        key = (_known_as(data), index, names, own, cell)
        if key not in self.slopes:
            base = self.pull(data, index, shared)
            row = []
            for name in names:
                if name not in shared:
                    row.append(0.0)
                    continue
                value = shared[name]
                step = difference_step(name, value)
                row.append((self.pull(data, index, {**shared, name: value + step}) - base) / step)
            self.slopes[key] = np.array(row)
        return self.slopes[key]

    def sensitivities(self, data: TripData, indices: list[int], values: dict[str, float], names: tuple[str, ...],
                      own: bool) -> list[np.ndarray]:
        """:meth:`sensitivity` of each of ``indices``, the loads the ones not known yet need
        predicted together (:meth:`pulls`): the same numbers."""
        shared = values if own else shared_values(values)
        cell = tuple(difference_cell(name, shared[name]) if name in shared else 0 for name in names)
        known_as = _known_as(data)
        missing = [i for i in indices if (known_as, i, names, own, cell) not in self.slopes]
        if len(missing) > 1:
            self.pulls(data, missing, shared)
            for name in names:
                if name in shared:
                    self.pulls(data, missing, {**shared, name: shared[name] + difference_step(name, shared[name])})
        return [self.sensitivity(data, i, values, names, own) for i in indices]

    def pulls(self, data: TripData, indices: list[int], values: dict[str, float]) -> list[float]:
        """:meth:`pull` of each of ``indices`` at the same ``values``, those not known yet
        predicted in one call into the physics (:func:`scoring.predicted_over`): the same numbers."""
        known_as = _known_as(data)
        items = tuple(sorted(values.items()))
        missing = [i for i in dict.fromkeys(indices) if (known_as, i, items) not in self.known]
        if len(missing) > 1:
            trip = applied(data.trip, values)
            samples = [data.compared[i].judged_samples for i in missing]
            pulls = [data.pulls[i] for i in missing]
            predicted = predicted_over(trip, pulls, samples, self._velocity(data))
            for i, loads in zip(missing, predicted or ()):
                self.known[known_as, i, items] = median(loads + self._offsets(data, i))
        return [self.pull(data, i, values) for i in indices]

    def _offsets(self, data: TripData, index: int) -> np.ndarray:
        """What the trip's reading adds at pull ``index``'s judged samples (:func:`scoring.reading_offsets`),
        kept: it depends on the log and the travelling equipment, which no fitted value moves."""
        key = (_known_as(data), index)
        if key not in self.offsets:
            self.offsets[key] = reading_offsets(data.trip, data.pulls[index], data.slips, data.reading,
                                                data.compared[index].judged_samples)
        return self.offsets[key]

    def _velocity(self, data: TripData) -> np.ndarray:
        rows = (_known_as(data), data.trip.log.time_s.size)   # a growing log's velocity, at its length
        if rows not in self.velocities:
            self.velocities[rows] = block_velocity(data.trip)
        return self.velocities[rows]

    def pull(self, data: TripData, index: int, values: dict[str, float]) -> float:
        """The model's load (N) for pull ``index`` at ``values``: the median of its steady loads at
        the samples the pull's figure is taken over (:attr:`scoring.PullSamples.judged`), moved as
        its ends (:attr:`ends`) move the median of that many moving samples."""
        known_as = _known_as(data)
        key = (known_as, index, tuple(sorted(values.items())))
        if key not in self.known:
            pull, samples = data.pulls[index], data.compared[index].judged_samples
            trip = applied(data.trip, values)
            self.known[key] = median(predicted_at(trip, pull, samples, self._velocity(data))
                                     + self._offsets(data, index))
        return self.known[key] + self.ends.figure_shift(data.compared[index])


def _prior(trip: Trip, names: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    means = np.array([current_value(trip, name) for name in names], dtype=float)
    fractions = {BHA_MASS: BHA_PRIOR_FRACTION, SECTION_MASS: SECTION_PRIOR_FRACTION}
    sds = np.array([fractions[name] * means[i] if name in fractions else PRIOR_SD[name]
                    for i, name in enumerate(names)])
    return means, sds


def fit(target: TripData, used: int, priors: list[TripData], names: tuple[str, ...], model: PullPredictions,
        start: np.ndarray | None = None, prior: tuple[np.ndarray, np.ndarray] | None = None,
        progress: Callable[[int], None] | None = None, continued: list[TripData] = ()) -> Fit:
    """The MAP fit of ``names`` on the first ``used`` pulls of ``target``, every pull of the
    earlier windows of the same trip it ``continued`` (which share every value) and every pull of
    ``priors`` (which share all but a BHA's mass), around ``prior`` (means, standard deviations;
    default the trip file's values and :data:`PRIOR_SD`; an infinite one is no prior), within each
    parameter's bounds (:data:`calibration.BOUNDS`).  Gauss-Newton: the loads are evaluated
    exactly at the values reached, the step and the residual scale are iterated to a standing
    point on the loads linearised there (cheap: no load is computed), and the fit ends where that
    point lies within :data:`TOLERANCE` standard deviations of the values evaluated: the values
    returned are those whose exact loads give the residuals and the scale.  A step whose exact
    loads raise the objective (the sum of squares over the scale plus the prior's, both at the
    scale the step was solved with) is halved until they lower it (backtracking along the
    Gauss-Newton direction, Nocedal & Wright, 3.1 and 10.3): where the loads cannot tell two
    parameters apart (pick-up loads alone, friction and a weight) the linearised step runs far
    along the valley, to loads far worse than the start's."""
    means, sds = prior or _prior(target.trip, names)
    values = means.copy() if start is None else start.copy()
    own = [(target, list(range(used)))] + [(window, list(range(len(window.pulls)))) for window in continued]
    groups = [(data, indices, True) for data, indices in own] + [
        (prior, list(range(len(prior.pulls))), False) for prior in priors]
    rows = [(data, i) for data, indices, _ in groups for i in indices]
    measured = np.array([data.compared[i].measured_N for data, i in rows])
    low, high = (np.array([BOUNDS[name][side] for name in names]) for side in (0, 1))

    def predictions(at: np.ndarray) -> np.ndarray:
        values_at = dict(zip(names, map(float, at)))
        return np.array([load for data, indices, same in groups
                         for load in model.pulls(data, indices, values_at if same else shared_values(values_at))])

    def jacobian(at: np.ndarray) -> np.ndarray:
        values_at = dict(zip(names, map(float, at)))
        return np.array([row for data, indices, same in groups
                         for row in model.sensitivities(data, indices, values_at, names, same)]
                        ).reshape(len(rows), len(names))

    def covariance(jac: np.ndarray, scale: float) -> np.ndarray:
        return np.linalg.inv(jac.T @ jac / scale ** 2 + np.diag(1.0 / sds ** 2))

    def scale_of(residual: np.ndarray) -> float:
        return math.sqrt((float(residual @ residual) + PRIOR_SCALE_PULLS * PULL_SCATTER_N ** 2)
                         / max(len(rows) - len(names) + PRIOR_SCALE_PULLS, 1.0))

    def linearised_solution(values: np.ndarray, predicted: np.ndarray, jac: np.ndarray, scale: float
                            ) -> tuple[np.ndarray, float]:
        """The values and scale at which the Gauss-Newton step and the scale's estimate stand
        still on the loads linearised at ``values`` (their exact loads ``predicted`` and ``jac``)."""
        at = values
        for _ in range(ITERATIONS):
            residual = measured - predicted - jac @ (at - values)
            system = np.vstack([jac / scale, np.diag(1.0 / sds)])
            rhs = np.concatenate([residual / scale, (means - at) / sds])
            change, *_ = np.linalg.lstsq(system, rhs, rcond=None)
            new = np.clip(at + change, low, high)
            moved = np.max(np.abs(new - at) / np.sqrt(np.diag(covariance(jac, scale))))
            at = new
            scale = scale_of(measured - predicted - jac @ (at - values))
            if moved < TOLERANCE:
                break
        return at, scale

    scale = PULL_SCATTER_N
    predicted = predictions(values)
    if not names:   # nothing to fit (a candidate that fixes the one value a trip fits): the trip's values
        return Fit(names, values, np.zeros((0, 0)), scale_of(measured - predicted), len(rows), 0, means, sds)

    def objective(at: np.ndarray, loads: np.ndarray, scale: float) -> float:
        residual = measured - loads
        return float(residual @ residual) / scale ** 2 + float(np.sum(((means - at) / sds) ** 2))

    jac = jacobian(values)
    done = 0
    for done in range(1, ITERATIONS + 1):
        new, new_scale = linearised_solution(values, predicted, jac, scale)
        moved = np.max(np.abs(new - values) / np.sqrt(np.diag(covariance(jac, new_scale))))
        if progress:
            progress(done)
        if moved < TOLERANCE:
            break
        new_predicted = predictions(new)
        before, halvings = objective(values, predicted, new_scale), 0
        while objective(new, new_predicted, new_scale) > before and halvings < HALVINGS:
            new, halvings = values + 0.5 * (new - values), halvings + 1
            new_predicted = predictions(new)
        if halvings:
            if objective(new, new_predicted, new_scale) > before:
                break   # no step along the Gauss-Newton direction lowers the objective: the values stand
            new_scale = scale_of(measured - new_predicted)
        values, scale, predicted = new, new_scale, new_predicted
        jac = jacobian(values)
    scale = scale_of(measured - predicted)
    return Fit(names, values, covariance(jac, scale), scale, len(rows), done, means, sds)


@dataclass(frozen=True)
class PullForecast:
    """One pull forecast before it was looked at: the fit used, the prediction, its standard
    deviation and band (N), what was measured there, the overpull statistic and the strokes' ends
    it was read with."""

    pull: Pull
    fit: Fit
    compared: PullSamples
    sigma_N: float
    band_N: float
    overpull_N: float
    flag_limit_N: float
    scatter_N: tuple[float, ...]
    ends: StrokeEnds = NO_ENDS
    start_scatter_N: tuple[float, ...] = ()
    stop_lows_N: tuple[tuple[float, float], ...] = ()
    steady_offset_N: float = 0.0

    @property
    def predicted_N(self) -> float:
        return self.compared.predicted_N

    @property
    def measured_N(self) -> float:
        return self.compared.measured_N

    @property
    def error_N(self) -> float:
        return self.compared.steady_error_N

    @property
    def flagged(self) -> bool:
        return self.overpull_N > self.flag_limit_N

    @property
    def judged_predicted_N(self) -> np.ndarray:
        """The predictions (N) the flag judges the steady samples against: the model's, moved by the
        steady samples' offset the earlier strokes give (:func:`steady_offset`)."""
        return self.compared.predicted_steady + self.steady_offset_N


def within_pull_scatter(compared: list[PullSamples], window: int = 1, clear: int = 0, start: bool = False,
                        prior: float = PULL_SCATTER_N) -> float:
    """RMS (N) of the means of ``window`` consecutive steady samples about their pull's mean
    residual, over the pulls ``compared`` (e for one sample, e_n for n; only those ``clear`` samples
    or more from either end of the pull's, as the flag judges a stretch shorter than its 3 m, or
    with ``start`` only those that reach into its first ``clear`` samples but not its last), with
    PRIOR_SCALE_PULLS pseudo-values of ``prior`` (PULL_SCATTER_N, or what the earlier trips the file
    names as priors give, :attr:`OnePullAhead.scatter_prior`; for every window: the prior assumes no
    independence between samples) so that few pulls do not give a zero scatter."""
    squares, count = PRIOR_SCALE_PULLS * prior ** 2, PRIOR_SCALE_PULLS
    for c in compared:
        residual = c.measured_steady - c.predicted_steady
        if residual.size <= window:
            continue
        means = np.convolve(residual, np.ones(window) / window, mode="valid") - residual.mean()
        at_start, at_stop = stretch_zones(residual.size, window, clear)
        means = means[at_start] if start else means[~at_start & ~at_stop]
        squares += float(means @ means)
        count += means.size
    return math.sqrt(squares / count)


def stretch_scatter(earlier: list[PullSamples], window: int, prior: float = PULL_SCATTER_N) -> tuple[float, ...]:
    """(e, e_1, e_2, ..., e_window+LONGER_STRETCHES): the scatter of one sample and of the means
    of the stretches the flag judges (:func:`flags.overpull_statistic`, from SHORTEST_STRETCH
    sample on; those shorter than the ``window`` clear of the stroke's break-over and stop, as it
    judges them), from the ``earlier`` pulls and the ``prior`` scale."""
    return (within_pull_scatter(earlier, prior=prior),
            *(within_pull_scatter(earlier, length, window if length < window else 0, prior=prior)
              for length in range(SHORTEST_STRETCH, window + LONGER_STRETCHES + 1)))


def start_stretch_scatter(earlier: list[PullSamples], window: int, prior: float = PULL_SCATTER_N
                          ) -> tuple[float, ...]:
    """(e_1, e_2, ..., e_window-1) of the stretches shorter than the ``window`` that reach into the
    stroke's first ``window`` samples (its break-over) but not its last, from the ``earlier``
    pulls' samples there: the flag judges those stretches against it (:func:`flags.highest_stretch`);
    those in the stroke's last ``window`` samples, where the block stops and the reading rings in
    spikes the samples' scatter does not bound, by their lowest sample (:func:`stop_stretch_lows`)."""
    return tuple(within_pull_scatter(earlier, length, window, start=True, prior=prior)
                 for length in range(SHORTEST_STRETCH, window))


def stop_stretch_lows(earlier: list[PullSamples], window: int) -> tuple[tuple[float, float], ...]:
    """For stretches of SHORTEST_AT_STOP up to ``window`` - 1 samples that reach into the stroke's
    last ``window`` samples (where the block stops): the mean c_n and the RMS about it s_n (N) of
    the lowest sample of such a stretch, about its pull's mean residual (taken the other way on a
    lowering stroke, as the flag takes it), over the ``earlier`` pulls, with PRIOR_SCALE_PULLS
    pseudo-values of 0 and PULL_SCATTER_N.  The flag judges a
    stretch there by its lowest sample against them (:func:`flags.highest_stretch`): the reading
    rings there in spikes, mostly of one sample, which an anomaly over the whole stretch is not
    (docs/field).  None before STOP_LOWS_STROKES earlier strokes: the spikes' tail is the earlier
    strokes' to tell, not the prior's (F-9_tubing's second pull stops in two samples 60 kN high)."""
    if len(earlier) < STOP_LOWS_STROKES:
        return ()
    found = []
    for length in range(SHORTEST_AT_STOP, window):
        lows = []
        for c in earlier:
            residual = c.pull.direction * (c.measured_steady - c.predicted_steady)   # as the flag takes it
            if residual.size <= length:
                continue
            lowest = sliding_window_view(residual - residual.mean(), length).min(axis=1)
            lows.append(lowest[stretch_zones(residual.size, length, window)[1]])
        lows = np.concatenate(lows) if lows else np.empty(0)
        center = float(lows.sum()) / (PRIOR_SCALE_PULLS + lows.size)
        squares = PRIOR_SCALE_PULLS * (PULL_SCATTER_N ** 2 + center ** 2) + float(((lows - center) ** 2).sum())
        found.append((center, math.sqrt(squares / (PRIOR_SCALE_PULLS + lows.size))))
    return tuple(found)


def steady_offset(earlier: list[PullSamples], direction: int) -> float:
    """How far (N) a stroke's steady samples lie from their predictions beyond what its figure's
    error gives: the median over the ``earlier`` strokes of ``direction`` of the mean residual of
    their steady samples less their figure's residual (measured - predicted), 0 before
    STEADY_OFFSET_STROKES of them.  The figure is the expected median of the stroke's moving samples
    (:mod:`stroke_ends`), which the fit matches; the samples about it follow the stroke's shape
    within (F-4's single joints read 3.8 kN less per metre of rise, docs/field), which the
    independent scatter of that reading leaves out, so the flag centres the band's offset there."""
    offsets = [float(np.mean(c.measured_steady - c.predicted_steady)) - (c.measured_N - c.predicted_N)
               for c in earlier if c.pull.direction == direction and c.steady.size]
    return float(np.median(offsets)) if len(offsets) >= STEADY_OFFSET_STROKES else 0.0


def forecast_pull(data: TripData, index: int, fitted: Fit, model: PullPredictions,
                  earlier: list[PullSamples], prior: float = PULL_SCATTER_N) -> PullForecast:
    """Pull ``index`` of ``data`` predicted with ``fitted`` (its samples compared at the fitted
    values), the scatter taken from the ``earlier`` pulls' samples around the ``prior`` scale
    (:func:`within_pull_scatter`)."""
    trip, pull = data.trip, data.pulls[index]
    shifted = applied(trip, fitted.as_dict())
    compared = compare_pull(shifted, pull, data.slips, data.reading, model.ends)
    g = model.sensitivity(data, index, fitted.as_dict(), fitted.names, True)
    sigma = math.sqrt(float(g @ fitted.covariance @ g) + fitted.scale_N ** 2)
    window = window_samples(trip, pull)
    unjudged = PullForecast(pull, fitted, compared, sigma, trip.band_sigma * sigma, math.nan, math.nan,
                            stretch_scatter(earlier, window, prior), model.ends,
                            start_stretch_scatter(earlier, window, prior), stop_stretch_lows(earlier, window),
                            steady_offset(earlier, pull.direction))
    return judged_on(trip, unjudged, compared.measured_steady)


def judged_on(trip: Trip, forecast: PullForecast, measured_steady: np.ndarray) -> PullForecast:
    """``forecast`` with its pull's steady samples read as ``measured_steady`` (N: the log's, or
    with an anomaly injected into them) and judged by the flag on them (:func:`flags.overpull_statistic`):
    its fit, band and scatters as they were, made from what came before the pull.  A lowering stroke
    is flagged for weight lost (a set-down): its residuals taken the other way."""
    pull, compared = forecast.pull, forecast.compared
    statistic, limit = overpull_statistic(pull.direction * measured_steady,
                                          pull.direction * forecast.judged_predicted_N,
                                          window_samples(trip, pull), forecast.sigma_N, forecast.scatter_N,
                                          start=forecast.start_scatter_N, stop=forecast.stop_lows_N)
    return replace(forecast, compared=replace(compared, measured_steady=measured_steady), overpull_N=statistic,
                   flag_limit_N=limit)


def trip_prior(data: TripData, priors: list[TripData], names: tuple[str, ...],
               model: PullPredictions) -> tuple[np.ndarray, np.ndarray]:
    """The prior of ``data``'s parameters that earlier trips give: all but a BHA's mass fitted on
    all their pulls together, with their variance plus the trip file's prior variance (PRIOR_SD^2,
    or the mass fraction's: how far a value may move from one trip to the next); the trip file's
    prior for a BHA's mass and without priors."""
    means, sds = _prior(data.trip, names)
    shared = tuple(name for name in names if name != BHA_MASS)
    if not priors or not shared:
        return means, sds
    model.learn_ends(c for prior in priors for c in prior.compared)
    pooled = fit(priors[0], len(priors[0].pulls), priors[1:], shared, model)
    errors = pooled.standard_errors()
    for j, name in enumerate(names):
        if name in shared:
            means[j] = pooled.as_dict()[name]
            sds[j] = math.hypot(errors[name], sds[j])
    return means, sds


def earlier_window(prior: TripData, data: TripData) -> bool:
    """Whether ``prior`` is an earlier window of the trip ``data`` reads (the same trip file, read
    from its own log where ``data`` reads another: :func:`load_priors`): the same string in the
    same hole, whose pulls the forecast continues rather than taking as another trip's prior."""
    return prior.trip.path.resolve() == data.trip.path.resolve() and prior.trip.log.start < data.trip.log.start


class OnePullAhead:
    """The one-pull-ahead forecaster, one pull at a time: :meth:`fit_next` fits what the trip's
    ``[calibration] fit`` names on the pulls forecast so far (warm-started from the last fit),
    :meth:`forecast` predicts the next pull with that fit once its samples are in.  The offline
    forecast (:func:`one_pull_ahead`) and the live monitor both step through it, so that their
    forecasts are the same numbers."""

    def __init__(self, data: TripData, priors: list[TripData], model: PullPredictions | None = None):
        self.model = model or PullPredictions()
        self.names = tuple(data.trip.calibrate)
        self.continued = [prior for prior in priors if earlier_window(prior, data)]
        others = [prior for prior in priors if not earlier_window(prior, data)]
        self.prior = trip_prior(data, others, self.names, self.model)
        self.continued_samples = [c for window in self.continued for c in window.compared]
        self.seen_before = [c for prior in priors for c in prior.compared]
        # the samples' scatter before the trip's own strokes tell it: the earlier trips' (the same rig and
        # logger, as their strokes' ends are taken to be; F-4_stands' first stand, whose samples scatter by
        # 22 kN, was flagged for one of 61 kN at the 15 kN of PULL_SCATTER_N), as the prior's scale
        self.scatter_prior = within_pull_scatter([c for prior in others for c in prior.compared])
        self.forecasts: list[PullForecast] = []
        self.fitted: Fit | None = None

    def fit_next(self, data: TripData) -> Fit:
        """The fit on ``data``'s pulls before the next one and on the earlier windows of the same
        trip (kept until that pull is forecast), the strokes' ends learned from every stroke seen
        before it: the earlier trips', the earlier windows' and the trip's own."""
        self.model.learn_ends([*self.seen_before, *data.compared[:len(self.forecasts)]])
        if self.fitted is None or self.fitted.pulls_used != len(self.continued_samples) + len(self.forecasts):
            start = self.forecasts[-1].fit.values if self.forecasts else None
            self.fitted = fit(data, len(self.forecasts), [], self.names, self.model, start, self.prior,
                              continued=self.continued)
        return self.fitted

    def forecast(self, data: TripData) -> PullForecast:
        """The next pull of ``data`` (its pulls must reach it) forecast from the pulls before it, the
        samples' scatter from those and the earlier windows' pulls (the same logger and string)."""
        fitted = self.fit_next(data)
        earlier = self.continued_samples + [f.compared for f in self.forecasts]
        forecast = forecast_pull(data, len(self.forecasts), fitted, self.model, earlier, self.scatter_prior)
        self.forecasts.append(forecast)
        return forecast


def one_pull_ahead(data: TripData, priors: list[TripData], progress: Callable[[int], None] | None = None,
                   model: PullPredictions | None = None) -> list[PullForecast]:
    """Every pull of ``data`` forecast from the pulls before it, around the prior the ``priors``
    give (:func:`trip_prior`)."""
    forecaster = OnePullAhead(data, priors, model)
    for index in range(len(data.pulls)):
        forecaster.forecast(data)
        if progress:
            progress(index + 1)
    return forecaster.forecasts


def expected_pull(trip: Trip, fitted: Fit, bit_depth_m: float, travel_m: float,
                  speed_m_per_s: float, missing_N: float = 0.0) -> tuple[float, float]:
    """The steady pulling load (N) that ``fitted`` expects ``travel_m`` into a pull from
    ``bit_depth_m`` at ``speed_m_per_s``, less ``missing_N`` (the fluid an unfilled string lacks as
    the sensor reads it, :func:`string_fill.read_missing`), and its standard deviation (N): sigma =
    sqrt(g C g^T + s^2) of the module description, g by forward differences; for a pull whose
    samples are not all in yet (the live monitor's next or present pull)."""
    values = fitted.as_dict()
    base = steady_pulling_load(applied(trip, values), bit_depth_m, travel_m, speed_m_per_s)
    g = []
    for name in fitted.names:
        step = difference_step(name, values[name])
        moved = applied(trip, {**values, name: values[name] + step})
        g.append((steady_pulling_load(moved, bit_depth_m, travel_m, speed_m_per_s) - base) / step)
    g = np.array(g)
    return base - missing_N, math.sqrt(float(g @ fitted.covariance @ g) + fitted.scale_N ** 2)


@dataclass(frozen=True)
class CrossTrip:
    """Trip ``target`` predicted with what was fitted on all of ``source``."""

    source: str
    target: str
    fit: Fit
    compared: list[PullSamples]
    trip: Trip   # the target with what it was predicted with
    together: tuple[str, ...] = ()   # the trips fitted with the source (its [calibration] with)
    ends: StrokeEnds = NO_ENDS   # the strokes' ends the target was read with, learned on the source
    carried: tuple[str, ...] = ()   # the fitted values the target was predicted with (a BHA's mass is the target's)


def cross_trip(source: TripData, target: TripData, model: PullPredictions | None = None,
               together: list[TripData] = ()) -> CrossTrip:
    """Fit the source trip on all its pulls and those of the trips fitted ``together`` with it
    (its ``[calibration] with``: the source's calibration), the strokes' ends learned from theirs
    (the same rig and logger); predict every pull of the target with
    all but a BHA's mass and, unless the target is of the same well and marks a section
    ``fitted_mass``, a section's mass (a BHA mass the target fits is fitted on the target's ``[calibration]
    pulls`` first pulls, which are then not scored)."""
    model = model or PullPredictions()
    model.learn_ends(c for data in (source, *together) for c in data.compared)
    fitted = fit(source, len(source.pulls), list(together), tuple(source.trip.calibrate), model)
    shared = shared_values(fitted.as_dict())
    if not any(section.fitted_mass for section in target.trip.string) or target.trip.well != source.trip.well:
        shared.pop(SECTION_MASS, None)   # a tubular's weight, for the same tubular in the same hole only
    trip = applied(target.trip, shared)
    first = 0
    if BHA_MASS in target.trip.calibrate:
        first = target.trip.calibration_pulls or 1
        local = replace(target, trip=trip)
        local_model = PullPredictions(model.learns_ends)
        local_model.ends = model.ends
        mass = fit(local, first, [], (BHA_MASS,), local_model)
        trip = applied(trip, mass.as_dict())
    compared = [compare_pull(trip, pull, target.slips, target.reading, model.ends) for pull in target.pulls[first:]]
    return CrossTrip(source.trip.name, target.trip.name, fitted, compared, trip,
                     tuple(other.trip.name for other in together), model.ends, tuple(shared))


def prepared(trip: Trip) -> TripData:
    """The trip's strokes found, checked (:func:`model.check_pulls`; raises TripError) and
    compared at the file's values (:func:`prepare`)."""
    from .model import check_pulls
    from .pulls import find_pulls

    pulls, slips = find_pulls(trip)
    check_pulls(trip, pulls)
    return prepare(trip, pulls, slips)


def prepared_priors(trip: Trip) -> list[TripData]:
    """The trips ``trip``'s ``[forecast] priors`` name (:func:`load_priors`), each
    :func:`prepared`; raises TripError naming the item."""
    return [prepared(prior) for prior in load_priors(trip)]


def earlier_windows(trip: Trip) -> list[Trip]:
    """The trip file's own log as a trip of its own, where ``trip`` is read from another log
    (``--log``: a later window of the same trip): the part of it before the other log begins (all
    of it where it ends before; none where that part holds no pull), the same string in the same
    hole with the same drawworks and out-of-slips level (read over both logs, :func:`trip.load_trip`),
    whose pulls a fit continues (:func:`earlier_window`).  A new log that begins inside the file's own, such as one
    of the file's later windows given alone, continues the pulls before it; a window of the file's
    that the new log begins in before that window's first stroke is left out (it holds none to
    continue)."""
    from .later_windows import split_trip
    from .pulls import find_pulls
    from .trip import load_trip

    if not trip.log_replaced:
        return []
    own = load_trip(trip.path)
    begins = (trip.log.start - own.log.start).total_seconds()
    if begins <= 0.0:
        return []
    if begins <= float(own.log.time_s[-1]):
        own = split_trip(own, begins)[0]
        pulls = find_pulls(own)[0]
        while len(own.windows) > 1 and not any(pull.start_time_s >= own.windows[-1] for pull in pulls):
            own = split_trip(own, own.windows[-1])[0]   # a window cut before its first stroke: left out
        if not pulls:
            return []
        own = replace(own, skip={number: reason for number, reason in own.skip.items() if number <= len(pulls)})
    return [replace(own, travelling_weight=trip.travelling_weight, sheave_efficiency=trip.sheave_efficiency,
                    out_of_slips_above=trip.out_of_slips_above)]


def load_priors(trip: Trip) -> list[Trip]:
    """The trips ``trip``'s ``[forecast] priors`` name, read and checked: each of the same well
    (unless ``other_wells = true``) and earlier than ``trip``; raises TripError naming the item.
    A trip read from another log than its file's (``--log``: a later window of the same trip)
    has the file's own log as its first prior where that log ends before the other begins
    (:func:`earlier_windows`), whose pulls the forecast continues (:func:`earlier_window`)."""
    from ..paths import display_path
    from .trip import TripError, load_trip

    file = display_path(trip.path)
    priors, lines = earlier_windows(trip), []
    for index, path in enumerate(trip.priors):
        key = f"{file}: forecast.priors[{index}]"
        try:
            prior = load_trip(path)
        except TripError as error:
            raise TripError([f"{key}: {line}" for line in error.lines]) from None
        if not trip.other_well_priors and (prior.well is None or prior.well != trip.well):
            lines.append(f"{key}: {display_path(path)} is of well {prior.well!r}, this trip of {trip.well!r}; accepted: "
                         "trips of the same well (both with well_name), or forecast.other_wells = true to use "
                         "another well's")
        elif prior.log.start >= trip.log.start:
            lines.append(f"{key}: {display_path(path)} starts at {prior.log.start.isoformat()}, not before this trip "
                         f"({trip.log.start.isoformat()}); accepted: earlier trips")
        priors.append(prior)
    if lines:
        raise TripError(lines)
    return priors
