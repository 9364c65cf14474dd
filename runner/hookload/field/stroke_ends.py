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
stroke of four or five samples the ends move it, on a stand of eight by less, which is why a
fit on one kind of stroke predicts the other better with the ends read as the logger reads them.

The figure the model gives a stroke is the expected median of its logged samples: the two ends at
their learned offsets and the inner samples scattered about the steady load as the strokes already
seen scatter (a normal distribution of the scale their pairwise differences give, robust to the
spikes of stick-slip: Rousseeuw & Croux, J. Am. Stat. Assoc. 88 (1993) 1273).  Two ends below the
inner samples pull the median down on any number of samples (F-4's ends, -10.6 and -35.7 kN beside
an inner scatter of 20.2 kN: by 9.0 kN on five samples, 5.9 on eight); read as though the inner samples did not scatter, the ends move the
median of five or more samples not at all (F-4's five-sample pulls read 10 kN below such figures).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Iterable

import numpy as np

from .pulls import DOWN, UP

MIN_STROKES = 3   # strokes of a direction its ends are learned from; fewer leave the steady model's reading
MIN_MOVING = 3    # moving samples a stroke needs to have ends and inner samples
MIN_INNER = 2     # inner samples a stroke needs to tell their scatter (one pairwise difference)
PAIR_MEDIAN_PER_SIGMA = math.sqrt(2.0) * 0.6744897501960817   # median |X1 - X2| / sigma of two normal samples
GRID_POINTS = 400    # points of the integral of the median's distribution, split at the ends (where it jumps)


@dataclass(frozen=True)
class StrokeEnds:
    """The reading beyond the steady model (N) at the first and the last moving sample of a
    stroke moving up and of one moving down, the number of strokes each was learned from, and the
    scatter (N, up and down) of the inner moving samples about the steady model's shape."""

    up: tuple[float, float] = (0.0, 0.0)
    down: tuple[float, float] = (0.0, 0.0)
    strokes: tuple[int, int] = (0, 0)
    scatter: tuple[float, float] = (0.0, 0.0)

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
        """What the ends move the median of a stroke of ``samples`` moving samples by (N): the
        expected stroke median's offset from the steady load, its inner samples scattered by
        :attr:`scatter` (:func:`expected_median`)."""
        if samples < MIN_MOVING:
            return 0.0
        first, last = self.up if direction == UP else self.down
        return expected_median(first, last, samples, self.scatter[0 if direction == UP else 1])

    def figure_shift(self, compared) -> float:
        """What the ends move the figure of the stroke ``compared`` (:class:`scoring.PullSamples`)
        by (N): :meth:`median_shift` of its moving samples where its figure is taken over them,
        none where it is taken over its steady ones."""
        return self.median_shift(compared.pull.direction, compared.moving.size) if compared.judged_on_moving else 0.0

    def begun(self) -> StrokeEnds:
        """The ends known while a stroke goes on: its first moving sample's; which of its samples
        will be the last is not known until the block stops, so none there."""
        return StrokeEnds((self.up[0], 0.0), (self.down[0], 0.0), self.strokes, self.scatter)

    def as_dict(self) -> dict:
        """The ends in kN (first, last) per direction with their strokes, for the JSON files."""
        return {"up_kN": [value / 1e3 for value in self.up], "down_kN": [value / 1e3 for value in self.down],
                "strokes_up_down": list(self.strokes),
                "inner_scatter_up_down_kN": [value / 1e3 for value in self.scatter]}

    def describe(self) -> str:
        """The ends in kN with the strokes they rest on, for people."""
        parts = [f"{name} first {first / 1e3:+.1f} kN, last {last / 1e3:+.1f} kN, the samples between scattered "
                 f"by {scatter / 1e3:.1f} kN ({count} strokes)"
                 for name, (first, last), count, scatter in (("moving up", self.up, self.strokes[0], self.scatter[0]),
                                                              ("moving down", self.down, self.strokes[1],
                                                               self.scatter[1])) if count]
        return "; ".join(parts) or "none learned (the steady model's reading at every sample)"


NO_ENDS = StrokeEnds()


@lru_cache(maxsize=4096)
def expected_median(first: float, last: float, samples: int, scatter: float) -> float:
    """The expected median (N) of ``samples`` (>= 3) values: ``first``, ``last`` and ``samples - 2``
    drawn from N(0, ``scatter``^2), as numpy.median takes it (the mean of the two middle values of
    an even number).  The j-th smallest value Y_j is at most t when at least j values are: with
    c(t) of the two ends at most t and the inner ones binomial in Phi(t / scatter), P(Y_j <= t) =
    P(B >= j - c(t)) (David & Nagaraja, Order Statistics, 3rd ed., 2.1), and E[Y_j] = L + integral
    from L to U of (1 - P(Y_j <= t)) dt over a range [L, U] that holds the ends and 8 scatters about
    zero (midpoint rule on :data:`GRID_POINTS`, in pieces between the ends, where P jumps).  With no
    scatter, the median of the values as they are."""
    inner = samples - 2
    if scatter <= 0.0:
        return float(np.median([first, last, *(0.0,) * inner]))
    low, high = min(first, last, 0.0) - 8.0 * scatter, max(first, last, 0.0) + 8.0 * scatter
    breaks = sorted({low, min(first, last), max(first, last), high})
    edges = np.unique(np.concatenate([np.linspace(a, b, max(9, round(GRID_POINTS * (b - a) / (high - low))))
                                      for a, b in zip(breaks[:-1], breaks[1:])]))
    t, widths = 0.5 * (edges[1:] + edges[:-1]), np.diff(edges)
    erf = np.fromiter(map(math.erf, (t / (scatter * math.sqrt(2.0))).tolist()), float, t.size)
    p = np.clip(0.5 * (1.0 + erf), 1e-300, 1.0 - 1e-16)
    counts = np.arange(inner + 1)
    log_choose = np.array([math.lgamma(inner + 1) - math.lgamma(k + 1) - math.lgamma(inner - k + 1)
                           for k in counts])
    pmf = np.exp(log_choose + np.outer(np.log(p), counts) + np.outer(np.log1p(-p), inner - counts))
    at_least = np.hstack([np.cumsum(pmf[:, ::-1], axis=1)[:, ::-1], np.zeros((t.size, 1))])   # P(B >= r)
    ends_below = (first <= t).astype(int) + (last <= t).astype(int)
    middle = (samples + 1) // 2, samples // 2 + 1   # the one or two middle ranks (1-based)
    means = []
    for rank in middle:
        needed = np.clip(rank - ends_below, 0, inner + 1)
        below = np.where(needed == 0, 1.0, at_least[np.arange(t.size), needed])
        means.append(low + float((1.0 - below) @ widths))
    return 0.5 * (means[0] + means[1])


def inner_scatter(differences: list[np.ndarray]) -> float:
    """The scatter (N) of samples whose pairwise differences within their strokes are
    ``differences``: their median absolute value over sqrt(2) Phi^-1(3/4), the normal scale of a
    difference of two samples (Rousseeuw & Croux 1993: no centre is estimated, so strokes of two
    inner samples count in full, and stick-slip's spikes do not inflate it); 0 without any."""
    pooled = np.concatenate(differences) if differences else np.empty(0)
    pooled = pooled[np.isfinite(pooled)]
    return float(np.median(np.abs(pooled))) / PAIR_MEDIAN_PER_SIGMA if pooled.size else 0.0


def learned(compared: Iterable) -> StrokeEnds:
    """The ends the strokes ``compared`` (:class:`scoring.PullSamples` compared without ends, at
    any parameter values: the residuals are taken about the stroke's own inner samples) give, per direction: the
    median end residual over the strokes of at least MIN_MOVING moving samples, and the inner samples'
    scatter (:func:`inner_scatter`) over those of MIN_INNER inner samples or more, where a direction
    has MIN_STROKES of them, else none."""
    ends = {UP: ([], [], []), DOWN: ([], [], [])}
    for c in compared:
        if c.moving.size < MIN_MOVING:
            continue
        residual = c.measured_moving - c.predicted_moving
        inner = residual[1:-1]
        level = float(np.median(inner))
        first, last, differences = ends[c.pull.direction]
        first.append(residual[0] - level)
        last.append(residual[-1] - level)
        if inner.size >= MIN_INNER:
            differences.append((inner[:, None] - inner[None, :])[np.triu_indices(inner.size, 1)])
    values, counts, scatters = {}, {}, {}
    for direction, (first, last, differences) in ends.items():
        counts[direction] = len(first) if len(first) >= MIN_STROKES else 0
        values[direction] = (float(np.median(first)), float(np.median(last))) if counts[direction] else (0.0, 0.0)
        scatters[direction] = inner_scatter(differences) if counts[direction] else 0.0
    return StrokeEnds(values[UP], values[DOWN], (counts[UP], counts[DOWN]), (scatters[UP], scatters[DOWN]))
