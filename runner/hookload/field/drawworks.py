"""The travelling equipment alone as a trip's log reads it, and the sheave efficiency that the
drawworks sub-model (:mod:`hookload_physics.drawworks`) needs to read it so.

With the string in the slips the hook carries the travelling equipment only, a weight that does
not depend on the block's direction; what the log reads while the block moves is therefore the
sensor's view of sheave friction (Luke & Juvkam-Wold 1992).  A deadline sensor reads more while
the block descends, a fast-line sensor less (:func:`hookload_physics.drawworks.reading_gain`);
the efficiency K is the one whose reading of the descending empty block over the reading at rest
is the measured ratio.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from hookload_physics import drawworks

from .pulls import block_velocity, out_of_slips_level

STILL_M_PER_S = 0.005   # block speed below which the block counts as at rest
MOVING_M_PER_S = 0.1    # block speed above which it counts as descending
SENSORS = {"deadline": drawworks.DEADLINE, "fast_line": drawworks.FAST_LINE}
FROM_EMPTY_BLOCK = "from_empty_block"   # the trip file's sheave_efficiency measured on its log
LOWEST_EFFICIENCY = 0.5
EFFICIENCY_TOLERANCE = 1e-9   # the sheave efficiency's search stops within this
RATIO_ERRORS = 3.0   # standard errors by which a measured ratio may lie beyond what the sensor reads
RATIO_ERROR_FLOOR = 1e-6   # relative error added to each ratio's in its weight: readings that repeat to the last digit weigh finitely
MOVING_SAMPLES = 3   # samples a moving reading needs to be read: a median of fewer tells nothing of its scatter
FLOOR_M, TOP_M = 5.0, 30.0   # block heights (m) below and above which the block is parked at the floor or the top


def sensor_name(sensor: int) -> str:
    """The trip file's name of a ``hook_load_sensor`` value."""
    return next(name for name, value in SENSORS.items() if value == sensor)


@dataclass(frozen=True)
class EmptyBlock:
    """Median readings (N) of the travelling equipment alone at rest, descending and hoisted (NaN
    where the log has no such samples), the drift of the reading at rest with block height (N/m,
    the slope of a straight line through it: the drill line's weight between crown and block)
    and the median block heights (m) of the descending and hoisted samples and of those at rest.
    ``line_drift_N_per_m``: the same drift from the block parked at the floor and at the top only,
    the difference of the two medians over the difference of their heights (NaN unless the log
    parks it at both, three samples each): the drill line's weight alone, which a straight line
    through every reading at rest mixes with the load cell's drift in time.  The lines between
    crown and block hang from the crown; a line sensor at the floor reads its line's tension less
    the weight of the line above it, so the reading falls by n w g per metre the block rises
    (n lines of w kg/m; the static tension of a hanging line, e.g. Irvine, Cable Structures, ch. 1).
    A trip out hoists the block only with the string on it, so its log has no hoisting reading of
    the empty block (the in-slips samples with the block rising are the string being picked up);
    a trip in hoists it after every stand, with the bit standing still in the slips.
    ``*_se_N``: the standard errors of the three medians (N; :func:`median_error`)."""

    at_rest_N: float
    descending_N: float
    drift_N_per_m: float
    hoisting_N: float = math.nan
    at_rest_height_m: float = math.nan
    descending_height_m: float = math.nan
    hoisting_height_m: float = math.nan
    line_drift_N_per_m: float = math.nan
    at_rest_se_N: float = 0.0
    descending_se_N: float = 0.0
    hoisting_se_N: float = 0.0

    def ratio(self, direction: int) -> float:
        """The moving reading (``direction`` -1 descending, +1 hoisted) over the reading at rest
        at the same block height: the drift from the height at rest taken out, so that the ratio
        is the sheaves' alone."""
        reading, height = ((self.hoisting_N, self.hoisting_height_m) if direction > 0
                           else (self.descending_N, self.descending_height_m))
        drift = self.drift_N_per_m if math.isfinite(self.drift_N_per_m) else 0.0
        return reading / (self.at_rest_N + drift * (height - self.at_rest_height_m))

    def relative_error(self, direction: int) -> float:
        """The relative standard error of a ratio of the moving reading (``direction`` -1
        descending, +1 hoisted) to the reading at rest, from those of their medians (first order)."""
        moving, error = ((self.hoisting_N, self.hoisting_se_N) if direction > 0
                         else (self.descending_N, self.descending_se_N))
        return math.hypot(error / moving, self.at_rest_se_N / self.at_rest_N)


def _median(values: np.ndarray) -> float:
    return float(np.median(values)) if values.size else math.nan


def median_error(values: np.ndarray) -> float:
    """The standard error (N) of the median of ``values``: sqrt(pi / 2) s / sqrt(n), s = 1.4826
    times their median absolute deviation (the asymptotic standard error of a sample median of
    normal data, Kendall & Stuart, The Advanced Theory of Statistics, vol. 1, 10.10); 0 for fewer
    than three.  Consecutive samples of a log are not independent, so it is a lower bound."""
    if values.size < 3:
        return 0.0
    spread = 1.4826 * float(np.median(np.abs(values - np.median(values))))
    return math.sqrt(math.pi / 2.0) * spread / math.sqrt(values.size)


def _mid_stroke(velocity: np.ndarray, direction: int) -> np.ndarray:
    """Mask of the samples moving ``direction`` faster than :data:`MOVING_M_PER_S` between two
    that do too: the block neither starting nor stopping, so that its reading holds no inertia
    or line bounce (a hoisted empty block reads up to 90 kN high as it starts and low as it
    stops on F-4's trip in)."""
    moving = direction * velocity > MOVING_M_PER_S
    middle = np.zeros_like(moving)
    middle[1:-1] = moving[1:-1] & moving[:-2] & moving[2:]
    return middle


def at_rest_in_slips(trip) -> np.ndarray:
    """Mask of the log's samples with the string in the slips (a hook load below the out-of-slips
    level) and the block at rest (slower than :data:`STILL_M_PER_S`, a known position)."""
    return _at_rest(trip, _in_slips(trip), np.nan_to_num(block_velocity(trip)))


def _in_slips(trip) -> np.ndarray:
    return np.nan_to_num(trip.log.channels["hook_load"], nan=np.inf) < out_of_slips_level(trip)


def _at_rest(trip, in_slips: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    return in_slips & (np.abs(velocity) < STILL_M_PER_S) & np.isfinite(trip.log.channels["block_position"])


def empty_block(trip) -> EmptyBlock:
    """The trip's in-slips samples (hook load below the out-of-slips level) read at rest,
    descending and, for a trip that lowers the string on the hook (``lowering``), hoisted, with the
    bit standing still in the slips there, the hoisted ones mid-stroke; the descending ones are every
    such sample whatever the trip, as a trip out's, so that a window's descent reads the same read
    alone or with a later window that lowers the string (mid-stroke descents alone give the trips out
    worse forecasts: F-7 one pull ahead 0.24 -> 1.17 %); a direction with fewer than
    :data:`MOVING_SAMPLES` such samples is not read (NaN): the median of one or two has no
    scatter to weigh it by (F-4's window of 2016-10-05 22:05 hoists its empty block once, on two
    samples 1.2-1.9 m/s fast, one speeding up, one stopping, 0.99 times its reading at rest)."""
    load, block = trip.log.channels["hook_load"], trip.log.channels["block_position"]
    velocity = np.nan_to_num(block_velocity(trip))
    empty = _in_slips(trip)
    still = _at_rest(trip, empty, velocity)
    drift = float(np.polyfit(block[still], load[still], 1)[0]) if still.sum() > 2 else math.nan
    floor, top = still & (block < FLOOR_M), still & (block > TOP_M)
    line = ((_median(load[top]) - _median(load[floor])) / (_median(block[top]) - _median(block[floor]))
            if floor.sum() >= 3 and top.sum() >= 3 else math.nan)
    descending = empty & (velocity < -MOVING_M_PER_S)
    hoisting = np.zeros_like(empty)
    if trip.lowering:
        bit = trip.log.channels["bit_depth"]
        bit_still = np.abs(np.nan_to_num(np.gradient(bit, trip.log.time_s), nan=np.inf)) < STILL_M_PER_S
        hoisting = empty & bit_still & _mid_stroke(velocity, 1)
        descending &= bit_still
    descending, hoisting = (mask if mask.sum() >= MOVING_SAMPLES else np.zeros_like(mask)
                            for mask in (descending, hoisting))
    return EmptyBlock(_median(load[still]), _median(load[descending]), drift, _median(load[hoisting]),
                      _median(block[still]), _median(block[descending]), _median(block[hoisting]), line,
                      median_error(load[still]), median_error(load[descending]), median_error(load[hoisting]))


def efficiency_from_empty_block(block: EmptyBlock, lines: int, sensor: int,
                                line_drift_N_per_m: float | None = None) -> float:
    """The sheave efficiency K in [0.5, 1] at which ``sensor`` reads the empty block moving as
    the log does: from the descending reading over the reading at rest alone where the log has no
    hoisted one (a trip out; bisection on :func:`hookload_physics.drawworks.reading_gain`,
    monotone in K), else the K that fits the ratios (:meth:`EmptyBlock.ratio`, the drill line's
    drift with height taken out) best in the least-squares sense on their logarithms
    (:func:`golden_section`).  With ``line_drift_N_per_m`` (N/m: a rig's drill-line drift) every
    ratio, a trip out's descending one too, is taken against the reading at rest at the moving
    reading's block height with that drift; each ratio's logarithm weighed by the inverse square of its
    relative standard error, so that a hoist read on a few samples does not count as much as a descent
    read on many.  A ratio beyond what the sensor reads for any K by less than
    RATIO_ERRORS of its standard errors (:meth:`EmptyBlock.relative_error`) is taken at the nearest
    it reads: a fast-line sensor's hoisted empty block within its sampling of its reading at rest
    shows no sheave friction the log can resolve, not another sensor.  Raises ValueError if the
    sensor reads no ratio the log shows, beyond that, for any K."""
    if line_drift_N_per_m is not None:
        block = replace(block, drift_N_per_m=line_drift_N_per_m)
    directions = [d for d in (-1, 1) if math.isfinite(block.ratio(d))]
    if not directions:
        raise ValueError(f"with no in-slips sample at rest, or fewer than {MOVING_SAMPLES} moving")
    ratios, weights = {}, {}
    for direction in directions:
        gains = sorted(drawworks.reading_gain(lines, k, float(direction), sensor) for k in (LOWEST_EFFICIENCY, 1.0))
        raw = directions == [-1] and line_drift_N_per_m is None
        ratio = block.descending_N / block.at_rest_N if raw else block.ratio(direction)
        error = abs(ratio) * block.relative_error(direction)
        beyond = max(gains[0] - ratio, ratio - gains[1], 0.0)
        if beyond > RATIO_ERRORS * error:
            moving = "hoisted" if direction > 0 else "descending"
            raise ValueError(f"{moving} at {ratio:.4f} times its reading at rest (standard error {error:.4f}); the "
                             f"sensor reads it {gains[0]:.4f} to {gains[1]:.4f} times for sheave efficiencies "
                             f"{LOWEST_EFFICIENCY:g} to 1")
        ratios[direction] = min(max(ratio, gains[0]), gains[1])
        weights[direction] = 1.0 / (block.relative_error(direction) ** 2 + RATIO_ERROR_FLOOR ** 2)
    if directions == [-1]:
        return efficiency_from_descent(ratios[-1], lines, sensor)

    def misfit(efficiency: float) -> float:
        return sum(weights[d] * math.log(drawworks.reading_gain(lines, efficiency, float(d), sensor) / ratios[d]) ** 2
                   for d in directions)
    return golden_section(misfit, LOWEST_EFFICIENCY, 1.0, EFFICIENCY_TOLERANCE)


def golden_section(function, low: float, high: float, tolerance: float) -> float:
    """The minimum of a unimodal ``function`` on [low, high], to within ``tolerance``: golden-
    section search (Kiefer 1953; Press et al., Numerical Recipes, 3rd ed., 10.2), the interval
    shrunk by 0.618 at each evaluation (a minimum at a bound is approached within ``tolerance``)."""
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    inner, outer = high - ratio * (high - low), low + ratio * (high - low)
    at_inner, at_outer = function(inner), function(outer)
    while high - low > tolerance:
        if at_inner <= at_outer:
            high, outer, at_outer = outer, inner, at_inner
            inner = high - ratio * (high - low)
            at_inner = function(inner)
        else:
            low, inner, at_inner = inner, outer, at_outer
            outer = low + ratio * (high - low)
            at_outer = function(outer)
    return 0.5 * (low + high)


def efficiency_from_descent(ratio: float, lines: int, sensor: int) -> float:
    """The sheave efficiency K in [0.5, 1] at which ``sensor`` reads the descending load
    ``ratio`` times the load at rest (bisection on :func:`hookload_physics.drawworks.reading_gain`,
    which is monotone in K); raises ValueError if no such K exists."""
    def reading(efficiency: float) -> float:
        return drawworks.reading_gain(lines, efficiency, -1.0, sensor)

    ends = sorted((reading(LOWEST_EFFICIENCY), reading(1.0)))
    if not ends[0] <= ratio <= ends[1]:
        raise ValueError(f"descending at {ratio:.4f} times its reading at rest; the sensor reads it "
                         f"{ends[0]:.4f} to {ends[1]:.4f} times for sheave efficiencies {LOWEST_EFFICIENCY:g} to 1")
    low, high = LOWEST_EFFICIENCY, 1.0
    rising = reading(high) > reading(low)
    for _ in range(60):
        middle = 0.5 * (low + high)
        if (reading(middle) < ratio) == rising:
            low = middle
        else:
            high = middle
    return 0.5 * (low + high)
