"""What the logger reads at a stroke's ends: a measurement model of the first and last moving
samples, which the steady model does not give.

A stroke's first moving sample is taken while the string is still being picked up (the slips
released and the string stretched within the log interval before it: the reading lies between the
in-slips load and the sliding one) and its last often after the block has stopped (the block
covers its last metres within the interval and the reading relaxes from the sliding load toward
the string hanging still; the stick-slip of thesis section 2.2).  Both sit below the steady
pulling load on a pull and above the steady slack-off load on a lowering stroke.  How far turns on
where in its interval the start and the stop fell, which a 10 s or 3 s log does not give, so the
model takes for each direction the median over the strokes already seen (the same rig, logger
and driller) of the end sample's residual about the median residual of the stroke's inner moving
samples (its level cancels, and with it the friction and the string's weight), in N.  A stroke's
figure is the median of its moving samples (:mod:`scoring`, the data's stroke medians alike): on a
stroke of four or five samples the ends move it, on a stand of eight they do not, which is why a
fit on one kind of stroke predicts the other better with the ends read as the logger reads them.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

import numpy as np

from .pulls import DOWN, UP

MIN_STROKES = 3   # strokes of a direction its ends are learned from; fewer leave the steady model's reading
MIN_MOVING = 3    # moving samples a stroke needs to have ends and inner samples


@dataclass(frozen=True)
class StrokeEnds:
    """The reading beyond the steady model (N) at the first and the last moving sample of a
    stroke moving up and of one moving down, and the number of strokes each was learned from."""

    up: tuple[float, float] = (0.0, 0.0)
    down: tuple[float, float] = (0.0, 0.0)
    strokes: tuple[int, int] = (0, 0)

    def offsets(self, direction: int, moving: np.ndarray, indices: np.ndarray) -> np.ndarray:
        """What the ends add (N) at the log samples ``indices`` of a stroke in ``direction`` whose
        moving samples are ``moving``: nothing on a stroke of fewer than MIN_MOVING."""
        added = np.zeros(indices.size)
        if moving.size < MIN_MOVING:
            return added
        first, last = self.up if direction == UP else self.down
        added[indices == moving[0]] += first
        added[indices == moving[-1]] += last
        return added

    def median_shift(self, direction: int, samples: int) -> float:
        """What the ends move the median of a stroke of ``samples`` moving samples by (N), its
        inner samples read as the steady model reads them: the expected stroke median's offset
        from the steady load (on four samples half the nearer end's, on five or more none where
        both ends read below it on a pull)."""
        if samples < MIN_MOVING:
            return 0.0
        first, last = self.up if direction == UP else self.down
        return _median_of_ends(first, last, samples)

    def figure_shift(self, compared) -> float:
        """What the ends move the figure of the stroke ``compared`` (:class:`scoring.PullSamples`)
        by (N): :meth:`median_shift` of its moving samples where its figure is taken over them,
        none where it is taken over its steady ones."""
        return self.median_shift(compared.pull.direction, compared.moving.size) if compared.judged_on_moving else 0.0

    def begun(self) -> StrokeEnds:
        """The ends known while a stroke goes on: its first moving sample's; which of its samples
        will be the last is not known until the block stops, so none there."""
        return StrokeEnds((self.up[0], 0.0), (self.down[0], 0.0), self.strokes)

    def as_dict(self) -> dict:
        """The ends in kN (first, last) per direction with their strokes, for the JSON files."""
        return {"up_kN": [value / 1e3 for value in self.up], "down_kN": [value / 1e3 for value in self.down],
                "strokes_up_down": list(self.strokes)}

    def describe(self) -> str:
        """The ends in kN with the strokes they rest on, for people."""
        parts = [f"{name} first {first / 1e3:+.1f} kN, last {last / 1e3:+.1f} kN ({count} strokes)"
                 for name, (first, last), count in (("moving up", self.up, self.strokes[0]),
                                                     ("moving down", self.down, self.strokes[1])) if count]
        return "; ".join(parts) or "none learned (the steady model's reading at every sample)"


NO_ENDS = StrokeEnds()


def _median_of_ends(first: float, last: float, samples: int) -> float:
    """The median of ``samples`` (>= 3) values, ``first``, ``samples - 2`` zeros and ``last``, as
    numpy.median gives it, at a fraction of its cost on the fits' many strokes: from five on the
    middle is a zero whatever the ends."""
    if samples >= 5:
        return 0.0
    values = sorted((first, last, *(0.0,) * (samples - 2)))
    return values[1] if samples == 3 else 0.5 * (values[1] + values[2])


def learned(compared: Iterable) -> StrokeEnds:
    """The ends the strokes ``compared`` (:class:`scoring.PullSamples` compared without ends, at
    any parameter values: the residuals are taken about the stroke's own inner samples) give, per direction: the
    median end residual over the strokes of at least MIN_MOVING moving samples, where a direction
    has MIN_STROKES of them, else none."""
    ends = {UP: ([], []), DOWN: ([], [])}
    for c in compared:
        if c.moving.size < MIN_MOVING:
            continue
        residual = c.measured_moving - c.predicted_moving
        inner = float(np.median(residual[1:-1]))
        first, last = ends[c.pull.direction]
        first.append(residual[0] - inner)
        last.append(residual[-1] - inner)
    values, counts = {}, {}
    for direction, (first, last) in ends.items():
        counts[direction] = len(first) if len(first) >= MIN_STROKES else 0
        values[direction] = (float(np.median(first)), float(np.median(last))) if counts[direction] else (0.0, 0.0)
    return StrokeEnds(values[UP], values[DOWN], (counts[UP], counts[DOWN]))
