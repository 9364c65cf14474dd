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
from dataclasses import dataclass

import numpy as np
from hookload_physics import drawworks

from .pulls import block_velocity, out_of_slips_level

STILL_M_PER_S = 0.005   # block speed below which the block counts as at rest
MOVING_M_PER_S = 0.1    # block speed above which it counts as descending
SENSORS = {"deadline": drawworks.DEADLINE, "fast_line": drawworks.FAST_LINE}
FROM_EMPTY_BLOCK = "from_empty_block"   # the trip file's sheave_efficiency measured on its log
LOWEST_EFFICIENCY = 0.5


def sensor_name(sensor: int) -> str:
    """The trip file's name of a ``hook_load_sensor`` value."""
    return next(name for name, value in SENSORS.items() if value == sensor)


@dataclass(frozen=True)
class EmptyBlock:
    """Median readings (N) of the travelling equipment alone at rest and descending (NaN where the
    log has no such samples), and the drift of the reading at rest with block height (N/m, the
    slope of a straight line through it).  A trip out hoists the block only with the string on
    it, so the log has no hoisting reading of the empty block (the in-slips samples with the block
    rising are the string being picked up)."""

    at_rest_N: float
    descending_N: float
    drift_N_per_m: float


def _median(values: np.ndarray) -> float:
    return float(np.median(values)) if values.size else math.nan


def empty_block(trip) -> EmptyBlock:
    """The trip's in-slips samples (hook load below the out-of-slips level) read at rest and
    descending."""
    load, block = trip.log.channels["hook_load"], trip.log.channels["block_position"]
    velocity = np.nan_to_num(block_velocity(trip))
    empty = np.nan_to_num(load, nan=np.inf) < out_of_slips_level(trip)
    still = empty & (np.abs(velocity) < STILL_M_PER_S) & np.isfinite(block)
    drift = float(np.polyfit(block[still], load[still], 1)[0]) if still.sum() > 2 else math.nan
    return EmptyBlock(_median(load[still]), _median(load[empty & (velocity < -MOVING_M_PER_S)]), drift)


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
