"""Synthetic anomalies injected into real logs, and the flags scored on them: how many of the
injected overpulls (set-downs, on a lowering stroke) the forecaster's flag finds, and how often it
flags the logs as they are.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .flags import OVERPULL_LENGTH_M
from .forecast import FIRST_SCORED_PULL, ForecastError, PullForecast, judged_on
from .pulls import Pull, bit_depths_along, travel_along
from .trip import Trip

OVERPULL_SIZES_N = (50e3, 100e3, 150e3)   # the synthetic anomalies injected to measure the flags
SPANS = (1, 2, 3)            # log samples an injected anomaly covers (3: three or more)
INJECTIONS_PER_SIZE = 40     # per size and span


@dataclass(frozen=True)
class Injection:
    """A synthetic anomaly of ``size_N`` on the steady samples ``first`` .. ``first + samples - 1``
    of the pull at ``index``: added to the hook load of a pull (an overpull), taken from that of a
    lowering stroke (a set-down, weight lost)."""

    index: int
    first: int
    samples: int
    size_N: float


def injected_samples(trip: Trip, pull: Pull, travel_m: float) -> np.ndarray:
    """Positions among the pull's steady samples whose block travel lies in [travel_m,
    travel_m + OVERPULL_LENGTH_M] (the one nearest travel_m if none does)."""
    travel = travel_along(trip, pull, pull.steady)
    inside = np.flatnonzero((travel >= travel_m) & (travel <= travel_m + OVERPULL_LENGTH_M))
    return inside if inside.size else np.array([int(np.argmin(np.abs(travel - travel_m)))])


def with_overpull(forecast: PullForecast, trip: Trip, injection: Injection) -> PullForecast:
    """The forecast of a pull judged on its log with ``injection`` added (the fit, the band and
    the flag's scatters were made before the pull, so they are unchanged: :func:`forecast.judged_on`)."""
    measured = forecast.compared.measured_steady.copy()
    measured[injection.first:injection.first + injection.samples] += forecast.pull.direction * injection.size_N
    return judged_on(trip, forecast, measured)


def random_injections(forecasts: list[PullForecast], size_N: float, samples: int, count: int,
                      seed: int, first: int = FIRST_SCORED_PULL) -> list[Injection]:
    """``count`` anomalies of ``size_N`` over ``samples`` consecutive steady samples, at random pulls
    from the ``first``-th on that have that many, and random places along them (numpy's PCG64 with
    ``seed``)."""
    generator = np.random.default_rng(seed)
    candidates = [i for i in range(first - 1, len(forecasts))
                  if forecasts[i].compared.measured_steady.size >= samples]
    if not candidates:
        return []
    injections = []
    for _ in range(count):
        index = int(generator.choice(candidates))
        room = forecasts[index].compared.measured_steady.size - samples
        injections.append(Injection(index, int(generator.integers(0, room + 1)), samples, size_N))
    return injections


@dataclass(frozen=True)
class FlagScore:
    """Detection rate (%) per injected size and span (log samples covered), and false alarms per
    100 un-injected strokes."""

    detected: dict[tuple[float, int], float]
    injections: int
    false_alarms_per_100: float
    pulls: int

    @property
    def detected_percent(self) -> dict[float, float]:
        """Detection rate (%) per size over every span."""
        return {size: float(np.nanmean([value for (s, _), value in self.detected.items() if s == size]))
                for size in OVERPULL_SIZES_N}

    def spanning(self, size_N: float, at_least: int) -> float:
        """Detection rate (%) of anomalies of ``size_N`` covering at least ``at_least`` samples."""
        values = [value for (s, span), value in self.detected.items() if s == size_N and span >= at_least]
        return float(np.nanmean(values)) if values and np.isfinite(values).any() else math.nan


def flag_score(trip: Trip, forecasts: list[PullForecast], seed: int = 1, first: int = FIRST_SCORED_PULL
               ) -> FlagScore:
    """The flags measured on a trip: synthetic anomalies of OVERPULL_SIZES_N over each of SPANS
    samples injected one at a time (INJECTIONS_PER_SIZE each), and the flags raised on the log as
    it is, from its ``first``-th pull on (the FIRST_SCORED_PULL-th for a trip forecast from its own
    pulls; the first for a later window that continues its trip's earlier ones, whose first pull
    is forecast from theirs)."""
    detected = {}
    for number, size in enumerate(OVERPULL_SIZES_N):
        for span in SPANS:
            injections = random_injections(forecasts, size, span, INJECTIONS_PER_SIZE, seed + 10 * number + span,
                                           first)
            found = [with_overpull(forecasts[i.index], trip, i).flagged for i in injections]
            detected[size, span] = 100.0 * float(np.mean(found)) if found else math.nan
    scored = forecasts[first - 1:]
    alarms = sum(f.flagged for f in scored)
    return FlagScore(detected, INJECTIONS_PER_SIZE, 100.0 * alarms / len(scored) if scored else math.nan, len(scored))


def inject(trip: Trip, pulls: list[Pull], size_N: float, bit_depth_m: float) -> Trip:
    """The trip with a synthetic overpull of ``size_N`` in its log: added to the hook load over
    OVERPULL_LENGTH_M of block travel from where the bit passes ``bit_depth_m`` (m MD) in a pull's
    steady part (taken from it, a set-down, on a lowering stroke); raises ForecastError if no pull's steady part passes that depth."""
    block = trip.log.channels["block_position"]
    for pull in pulls:
        depths = bit_depths_along(trip, pull, pull.steady)
        if depths.size and depths.min() <= bit_depth_m <= depths.max():
            load = trip.log.channels["hook_load"].copy()
            start = pull.direction * (pull.bit_depth_start_m - bit_depth_m)
            load[pull.steady[injected_samples(trip, pull, start)]] += pull.direction * size_N
            load.setflags(write=False)
            log = replace(trip.log, channels={**trip.log.channels, "hook_load": load})
            return replace(trip, log=log)
    spans = ", ".join(f"{p.bit_depth_start_m - float(np.ptp(block[p.steady]) if p.steady.size else 0):.1f}-"
                      f"{p.bit_depth_start_m:.1f}" for p in pulls[:3])
    raise ForecastError(f"{bit_depth_m:g} m: no pull's steady part passes that bit depth; accepted: a depth "
                        f"inside a pull's steady travel (the first: {spans} m ...)")
