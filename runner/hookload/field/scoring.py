"""Measured and predicted hook loads compared at the same samples: the one place where a trip's
errors are defined (calibration, replay report, forecasts and the field report use it).

Per pull, two sets of log samples:

- the *steady* samples (:class:`pulls.Pull`'s ``steady``: moving at no less than half the
  median block speed, break-over left out);
- the *moving* samples: every sample from the pull's first to its last with the block moving up
  (down, for a lowering stroke) and the string on the hook, break-over included, so that no
  choice of samples can flatter.

At each sample the prediction is the model's steady sliding load (thesis eqs. 29-32 at zero
acceleration, :func:`model.steady_pulling_load`) with the bit where the pull began, the string
``travel`` above it (the block's rise since the sample before the pull), the block's speed
there and, on a trip that models strokes while pumping, the logged flow, as the rig's sensor
reads it, less the fluid an unfilled string lacks (:mod:`string_fill`), plus the reading's
corrections (:class:`Reading`).  The
steady error of a pull is the mean of (predicted - measured) over its steady samples; a trip's
steady error is the RMS of those means, its moving error the RMS over every moving sample of
every pull.  Percentages are of the measured load at the same samples.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from fmu_base import ParameterError
from hookload_physics.linear import OperatingPointError

from .drawworks import at_rest_in_slips, median_error
from .model import hole_length, steady_model, steady_pulling_loads
from .pulls import Pull, SlipsPeriod, block_velocity
from .stroke_ends import NO_ENDS, StrokeEnds
from .string_fill import read_missing
from .trip import Trip

JUDGED_SAMPLES = 3      # moving samples a pull's figure needs to be their median rather than its steady samples


@dataclass(frozen=True)
class Reading:
    """How the rig's reading differs from the load on the hook beyond the drawworks sub-model.

    ``tare``: the travelling equipment's weight for a pull is the empty block's reading at rest
    in the slips period just before it (a reading taken before the pull, as a driller tares a
    weight indicator at each connection), instead of the trip's one value; it follows the
    load cell's drift in time (temperature, the drill line slipping and cutting).
    ``window_tare``: the travelling equipment's weight for a pull is the empty block's reading at
    rest in the slips over the pull's own window of the log (a trip logged in several windows,
    hours apart), instead of the trip's one value over all of them.
    ``drift_N_per_m``: the change of the reading with block height (N/m; the drill line's
    weight between crown and block, measured on the empty block in the slips,
    :func:`drawworks.empty_block`), added as drift x (block height - the block's height where
    the travelling equipment was read)."""

    tare: bool = False
    drift_N_per_m: float = 0.0
    window_tare: bool = False


def median(values: np.ndarray) -> float:
    """numpy.median of a 1-D array, the same number (its middle value, or the mean of the two
    middle ones as numpy takes it, (a + b) / 2), at a tenth of its cost on the few dozen values of
    a stroke, which the fits take a median of thousands of times; NaN if the array is empty or
    holds a NaN (sorted last)."""
    ordered = np.sort(values, axis=None)
    count = ordered.size
    if count == 0 or math.isnan(ordered[-1]):
        return math.nan
    half = count // 2
    return float(ordered[half]) if count % 2 else 0.5 * (float(ordered[half - 1]) + float(ordered[half]))


@dataclass(frozen=True)
class PullSamples:
    """One pull's samples compared: indices into the log, measured and predicted loads (N), and
    the model's figure for the pull where the stroke's ends move it (N, :func:`compare_pull`; the
    predicted loads at the samples carry the ends themselves)."""

    pull: Pull
    steady: np.ndarray
    moving: np.ndarray
    measured_steady: np.ndarray
    predicted_steady: np.ndarray
    measured_moving: np.ndarray
    predicted_moving: np.ndarray
    figure_N: float | None = None

    @property
    def judged_on_moving(self) -> bool:
        return self.moving.size >= JUDGED_SAMPLES

    @property
    def judged_samples(self) -> np.ndarray:
        """The log samples a pull's figure is taken over: its moving samples where it has at
        least :data:`JUDGED_SAMPLES`, else its steady ones."""
        return self.moving if self.judged_on_moving else self.steady

    @property
    def judged(self) -> tuple[np.ndarray, np.ndarray]:
        """The measured and predicted loads (N) at :attr:`judged_samples`."""
        if self.judged_on_moving:
            return self.measured_moving, self.predicted_moving
        return self.measured_steady, self.predicted_steady

    @property
    def samples(self) -> int:
        """How many samples the pull's figure rests on."""
        return self.judged[0].size

    @property
    def uncertainty_N(self) -> float:
        """The uncertainty (N) the log's sampling leaves in the pull's figure, whatever the model:
        the figure is the median of :attr:`samples` judged samples, whose scatter about the
        model's shape within the pull (measured - predicted, taken robustly: a sample taken as the
        string leaves the slips) makes it uncertain by :func:`drawworks.median_error`.  NaN below
        three samples, whose scatter says nothing."""
        measured, predicted = self.judged
        return median_error(measured - predicted) if measured.size >= 3 else math.nan

    @property
    def steady_error_N(self) -> float:
        """The pull's error (N): :attr:`predicted_N` - :attr:`measured_N`."""
        return self.predicted_N - self.measured_N

    @property
    def measured_N(self) -> float:
        """The pull's measured load (N): the median over :attr:`judged`, as the data's stroke
        medians are taken, so that one or two samples taken as the block speeds up or stops do not
        make it."""
        return median(self.judged[0])

    @property
    def predicted_N(self) -> float:
        """The model's load for the pull (N): the median of its predictions at the same samples,
        or :attr:`figure_N` where the stroke's ends move it."""
        return median(self.judged[1]) if self.figure_N is None else self.figure_N


def moving_samples(trip: Trip, pull: Pull, velocity: np.ndarray) -> np.ndarray:
    """Indices of the stroke's samples with the block moving its way (up for a pull, down for a
    lowering stroke; ``velocity``: the block's, m/s, at every log sample) and a hook-load value."""
    indices = np.arange(pull.start, pull.end + 1)
    load = trip.log.channels["hook_load"][indices]
    return indices[(pull.direction * velocity[indices] > trip.min_speed) & np.isfinite(load)]


def _tare(trip: Trip, pull: Pull, slips: list[SlipsPeriod]) -> tuple[float, float] | None:
    """The empty block's reading at rest (N) in the slips period before ``pull`` and the block's
    height there (m), or None if that period has no such samples."""
    before = [period for period in slips if period.end < pull.start]
    return _at_rest(trip, slice(before[-1].start, before[-1].end + 1)) if before else None


def _at_rest(trip: Trip, window: slice) -> tuple[float, float] | None:
    """The empty block's median reading at rest in the slips (N) over the samples ``window`` and
    the block's median height there (m), or None if the window has no such samples."""
    still = at_rest_in_slips(trip)[window]
    if not still.any():
        return None
    return (float(np.median(trip.log.channels["hook_load"][window][still])),
            float(np.median(trip.log.channels["block_position"][window][still])))


def reading_offsets(trip: Trip, pull: Pull, slips: list[SlipsPeriod], reading: Reading,
                    indices: np.ndarray) -> np.ndarray:
    """What the reading adds to the steady model's at the log samples ``indices`` (N): less the
    fluid an unfilled string lacks (:func:`string_fill.read_missing`), and as :class:`Reading` has
    it the tare's difference from the trip's travelling equipment weight and the drift from the
    block height where that weight was read (for the trip's one value, the median height of the
    block at rest in the slips)."""
    offsets = -read_missing(trip, indices, pull.direction)
    if reading.window_tare:
        starts = np.searchsorted(trip.log.time_s, np.array([*trip.windows, math.inf]))
        window = int(np.searchsorted(starts, pull.start, side="right")) - 1
        at_rest = _at_rest(trip, slice(int(starts[window]), int(starts[window + 1])))
        if at_rest is not None:
            offsets += at_rest[0] - trip.travelling_weight
    if not reading.tare and not reading.drift_N_per_m:
        return offsets
    block = trip.log.channels["block_position"]
    tare = _tare(trip, pull, slips) if reading.tare else None
    if tare is not None:
        offsets += tare[0] - trip.travelling_weight
        reference = tare[1]
    else:
        still = at_rest_in_slips(trip)
        reference = float(np.median(block[still])) if still.any() else float(block[max(pull.start - 1, 0)])
    if reading.drift_N_per_m:
        offsets += reading.drift_N_per_m * (block[indices] - reference)
    return offsets


def _operating_points(trip: Trip, pull: Pull, indices: np.ndarray, velocity: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray | float]:
    """The steady model's travel (m, from where the pull began), speed (m/s, at least the trip's
    slowest in the pull's direction) and pump flow (m3/s) at the log samples ``indices`` of ``pull``."""
    block = trip.log.channels["block_position"]
    speeds = pull.direction * np.maximum(pull.direction * velocity[indices], trip.min_speed)
    return block[indices] - block[max(pull.start - 1, 0)], speeds, pumped(trip, indices)


def predicted_at(trip: Trip, pull: Pull, indices: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """The model's steady sliding reading (N) at the log samples ``indices`` of ``pull``
    (``velocity``: the block's, m/s, at every log sample)."""
    travels, speeds, flow = _operating_points(trip, pull, indices, velocity)
    return steady_pulling_loads(trip, pull.bit_depth_start_m, travels, speeds, flow=flow)


def predicted_over(trip: Trip, pulls: list[Pull], samples: list[np.ndarray], velocity: np.ndarray
                   ) -> list[np.ndarray] | None:
    """:func:`predicted_at` of each of ``pulls`` at its ``samples``, in one call into the physics
    (the same numbers: each point's steady state is solved on its own); None where the pulls'
    models differ or a point has no steady sliding state or no string (:func:`predicted_at` then
    says which)."""
    if len({hole_length(trip, pull.bit_depth_start_m) for pull in pulls}) != 1:
        return None
    depths, travels, speeds, flows = [], [], [], []
    for pull, indices in zip(pulls, samples):
        travel, speed, flow = _operating_points(trip, pull, indices, velocity)
        depths.append(np.full(indices.size, pull.bit_depth_start_m))
        travels.append(travel)
        speeds.append(speed)
        flows.append(np.broadcast_to(flow, indices.shape))
    try:
        loads = steady_model(trip, pulls[0].bit_depth_start_m).hook_loads(
            np.concatenate(depths), np.concatenate(travels), np.concatenate(speeds), trip.friction,
            np.concatenate(flows))
    except (OperatingPointError, ParameterError):
        return None
    return np.split(loads, np.cumsum([indices.size for indices in samples])[:-1])


def pumped(trip: Trip, indices: np.ndarray) -> np.ndarray | float:
    """The pumps' flow (m3/s) at the log samples ``indices`` for a trip that models strokes
    while pumping (``[pulls] pumping = true``; an empty cell: no flow), else 0."""
    flow = trip.log.channels.get("flow_in")
    if not trip.pumping or flow is None:
        return 0.0
    return np.nan_to_num(flow[indices], nan=0.0)


def compare_pull(trip: Trip, pull: Pull, slips: list[SlipsPeriod], reading: Reading = Reading(),
                 ends: StrokeEnds = NO_ENDS) -> PullSamples:
    """Measured against predicted at the pull's steady and moving samples, the stroke's ends read
    as ``ends`` has them (:mod:`stroke_ends`): added at its samples, and moving its figure as a
    constant of the stroke (:meth:`stroke_ends.StrokeEnds.figure_shift`, so that the figure moves
    smoothly with the fitted values)."""
    load = trip.log.channels["hook_load"]
    velocity = block_velocity(trip)
    steady = pull.steady[np.isfinite(load[pull.steady])]
    every = moving_samples(trip, pull, velocity)
    indices = np.union1d(steady, every)
    predicted = predicted_at(trip, pull, indices, velocity) + reading_offsets(trip, pull, slips, reading, indices)
    at_steady, at_moving = np.searchsorted(indices, steady), np.searchsorted(indices, every)
    plain = PullSamples(pull, steady, every, load[steady], predicted[at_steady], load[every], predicted[at_moving])
    if ends == NO_ENDS:
        return plain
    added = ends.offsets(pull.direction, every, indices)
    return replace(plain, predicted_steady=plain.predicted_steady + added[at_steady],
                   predicted_moving=plain.predicted_moving + added[at_moving],
                   figure_N=plain.predicted_N + ends.figure_shift(plain))


@dataclass(frozen=True)
class Score:
    """A trip's errors over a set of pulls (N and % of the measured load at the same samples)."""

    pulls: int
    steady_rms_N: float
    steady_mean_N: float
    steady_rms_percent: float
    moving_rms_N: float
    moving_rms_percent: float
    moving_samples: int


def _rms(values) -> float:
    values = np.asarray(values, dtype=float)
    return float(np.sqrt(np.mean(values ** 2))) if values.size else math.nan


def score(compared: list[PullSamples]) -> Score:
    """Steady and moving errors of the pulls ``compared`` (see the module description)."""
    errors = np.array([c.steady_error_N for c in compared])
    measured = np.array([c.measured_N for c in compared])
    moving_errors = np.concatenate([c.predicted_moving - c.measured_moving for c in compared]) if compared \
        else np.array([])
    moving_measured = np.concatenate([c.measured_moving for c in compared]) if compared else np.array([])
    return Score(len(compared), _rms(errors), float(np.mean(errors)) if errors.size else math.nan,
                 100.0 * _rms(errors / measured) if errors.size else math.nan,
                 _rms(moving_errors), 100.0 * _rms(moving_errors / moving_measured) if moving_errors.size else math.nan,
                 int(moving_errors.size))


def sampling_floor_percent(compared: list[PullSamples]) -> float:
    """The error (RMS, % of the measured load) that the log's sampling alone gives the pulls'
    figures, whatever the model: the RMS of each pull's :attr:`PullSamples.uncertainty_N` over
    its figure, pulls with fewer than three judged samples left out; NaN if none is left."""
    relative = [c.uncertainty_N / c.measured_N for c in compared if math.isfinite(c.uncertainty_N)]
    return 100.0 * _rms(relative) if relative else math.nan


PAIR_DEPTH_M = 2.0   # m, how far a record's bit depth may lie from its pull's start or end depth


@dataclass(frozen=True)
class ExpectedPair:
    """A connection record of the service company's trip monitor paired with a pull: its expected
    load (N) and its own pulling median (N, NaN where absent)."""

    pull: Pull
    expected_N: float
    pulling_median_N: float


@dataclass(frozen=True)
class Pairing:
    """The records paired with pulls, the side of its pull a record lies on for this trip
    ("before": written as the pull starts, "after": once it has ended), and the votes that chose
    it: on how many records with both candidates the record's own pulling median lies nearer
    the measured load of the pull on that side."""

    pairs: list[ExpectedPair]
    side: str
    votes: dict[str, int]

    def describe(self) -> str:
        if not self.pairs:
            return "no record paired"
        voted = sum(self.votes.values())
        when = {"before": "as their pull starts", "after": "after their pull has ended"}
        tie = " (a tie: taken as the records' times lie at the pulls' starts)" \
            if self.votes.get("before") == self.votes.get("after") else ""
        return (f"records written {when[self.side]}: on {self.votes.get(self.side, 0)} of {voted} records with "
                f"a candidate pull on both sides, the record's own pulling median lies nearer that pull's measured "
                f"load{tie}; {len(self.pairs)} pulls paired")


def expected_pairs(trip: Trip, pulls: list[Pull], measured: dict[int, float]) -> Pairing:
    """The service company's records paired with ``pulls`` (``measured``: pull number -> its
    measured steady load, N).

    The rule, checked on the data rather than assumed: a record is written in the slips between
    two pulls, at the bit depth where one ended and the next begins, so it may belong to either
    (on F-4's tubing trip the records are written as a pull starts, on F-7's after it ends).  Its
    candidates are the pull that ended last before it, if the record's bit depth is that pull's
    end depth (within :data:`PAIR_DEPTH_M`), and the pull that starts after it or is under way,
    if it is that pull's start depth.  Each record votes for the candidate whose measured steady
    load its own pulling median lies nearest to; the side with most votes is the trip's, and
    every record is paired with its candidate on that side (none if it has none there).  A
    record whose expected load is not a pulling load (below 1.05 times the travelling equipment
    alone) is not paired; a pull takes at most one record, the last."""
    expected = trip.expected
    if expected is None:
        return Pairing([], "before", {})
    from .model import in_slips_load

    empty = 1.05 * in_slips_load(trip)
    bit = trip.log.channels["bit_depth"]
    records, votes = [], {"before": 0, "after": 0}
    for time, value, depth, median in zip(expected.time_s, expected.hook_load, expected.bit_depth,
                                          expected.pulling_median):
        if not value > empty:
            continue
        ended = [p for p in pulls if p.end_time_s <= time]
        coming = [p for p in pulls if p.end_time_s > time]
        candidates = {}
        if ended:
            end_depth = float(bit[min(ended[-1].end + 1, bit.size - 1)])
            if not math.isfinite(depth) or abs(depth - end_depth) <= PAIR_DEPTH_M:
                candidates["after"] = ended[-1]
        if coming and (not math.isfinite(depth) or abs(depth - coming[0].bit_depth_start_m) <= PAIR_DEPTH_M):
            candidates["before"] = coming[0]
        if len(candidates) == 2 and math.isfinite(median):
            nearer = min(candidates, key=lambda side: abs(median - measured[candidates[side].number]))
            votes[nearer] += 1
        records.append((candidates, float(value), float(median)))
    side = "after" if votes["after"] > votes["before"] else "before"
    paired: dict[int, ExpectedPair] = {}
    for candidates, value, median in records:
        if side in candidates:
            paired[candidates[side].number] = ExpectedPair(candidates[side], value, median)
    return Pairing([paired[number] for number in sorted(paired)], side, votes)


def expected_rms(pairing: Pairing, compared: list[PullSamples]) -> tuple[float, float, int]:
    """TRIPEXPHKLD's RMS error and ours (% of the measured load at our steady samples) on the
    pulls of ``compared`` that have a paired record, and how many those are."""
    ours = {c.pull.number: c for c in compared}
    both = [pair for pair in pairing.pairs if pair.pull.number in ours]
    if not both:
        return math.nan, math.nan, 0
    measured = np.array([ours[p.pull.number].measured_N for p in both])
    theirs = np.array([p.expected_N for p in both]) - measured
    mine = np.array([ours[p.pull.number].steady_error_N for p in both])
    return (100.0 * float(np.sqrt(np.mean((theirs / measured) ** 2))),
            100.0 * float(np.sqrt(np.mean((mine / measured) ** 2))), len(both))
