"""The overpull flag: the rule that judges a pull's steady samples against its forecast band
(the module description of :mod:`forecast` gives its derivation: the band updated with the
pull's other samples by the normal-normal update, Gelman et al., Bayesian Data Analysis, 3rd ed.,
2.5).  A lowering stroke is judged the other way round, for a set-down (its residuals negated by
the caller).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from .pulls import Pull
from .trip import Trip

FLAG_SIGMA = 3.5           # standard deviations above the forecast that flag a pull
OVERPULL_LENGTH_M = 3.0    # m of block travel over which an overpull is averaged
LONGER_STRETCHES = 2       # stretches of one and two samples more are judged too: an anomaly that spans more
                           # samples than OVERPULL_LENGTH_M holds, or straddles it, is then averaged whole
SHORTEST_STRETCH = 1       # and every shorter stretch down to one sample: on a log of 1-3 s, whose 3 m of
                           # travel holds ten samples, an anomaly of two or three would otherwise be averaged
                           # away; clear of the stroke's ends, in its first 3 m (the break-over) against the
                           # scatter the earlier strokes' samples there give, and in its last 3 m (where the
                           # block stops) by the stretch's lowest sample
SHORTEST_AT_STOP = 2       # in the last 3 m stretches of two samples and more: one sample there is the ringing's spike
STRETCH_WORDS = f"stretch of one sample to {OVERPULL_LENGTH_M:g} m of travel"   # what the flag judges, for people


def window_samples(trip: Trip, pull: Pull) -> int:
    """Samples of the pull's steady part in :data:`OVERPULL_LENGTH_M` of block travel (>= 1)."""
    block = trip.log.channels["block_position"][pull.steady]
    if pull.steady.size < 2:
        return 1
    per_sample = abs(float(block[-1] - block[0])) / (pull.steady.size - 1)
    return max(1, min(pull.steady.size, round(OVERPULL_LENGTH_M / per_sample) if per_sample > 0 else 1))


def stretch_zones(size: int, length: int, window: int) -> tuple[np.ndarray, np.ndarray]:
    """Of the stretches of ``length`` consecutive samples among a stroke's ``size`` steady samples,
    by first position: those that reach into its first ``window`` samples but not its last (the
    break-over), and those that reach into its last ``window`` samples (the stop)."""
    firsts = np.arange(size - length + 1)
    at_stop = firsts + length > size - window
    return (firsts < window) & ~at_stop, at_stop


def highest_stretch(measured: np.ndarray, predicted: np.ndarray, window: int, sigma_N: float,
                    scatter: tuple[float, ...], shortest: int = SHORTEST_STRETCH, start: tuple[float, ...] = (),
                    stop: tuple[tuple[float, float], ...] = ()) -> tuple[int, int, float, float, float]:
    """The stretch of consecutive samples that stands highest above the band updated with the
    other samples, over its flag limit: stretches of ``shortest`` samples (at least
    :data:`SHORTEST_STRETCH`) and of one more for each further entry of ``scatter`` (e, e_1, e_2,
    ... from SHORTEST_STRETCH samples on, of the module description of :mod:`forecast`,
    :func:`forecast.stretch_scatter`: up to the ``window`` of 3 m of travel and LONGER_STRETCHES
    more), those shorter than ``window`` clear of the first and the last ``window`` samples (the
    stroke's break-over and stop) and, where ``start`` gives their scatter (e_1, e_2, ... from
    SHORTEST_STRETCH samples on, :func:`forecast.start_stretch_scatter`), those that reach into the
    first ``window`` samples but not the last as well, judged against it, and where ``stop`` gives
    (c_n, s_n) of their lowest sample (from SHORTEST_AT_STOP samples on,
    :func:`forecast.stop_stretch_lows`), those that reach into the last ``window`` samples, judged
    by their lowest sample above b' against c_n + FLAG_SIGMA sqrt(v + s_n^2) (one sample's spike,
    which the reading rings in where the block stops, does not raise it).  Its first position, its
    length, its excess (N: the stretch's mean, or lowest sample, above b'), the flag limit for it
    (N) and the offset b' (N) the other samples give."""
    residual = np.asarray(measured - predicted, dtype=float)
    sums = np.concatenate([[0.0], np.cumsum(residual)])   # the sum of samples [a, b) is sums[b] - sums[a]
    sample = scatter[0]
    best, ratio = (0, 0, -math.inf, math.inf, 0.0), -math.inf
    for length, stretch in enumerate(scatter[1:], start=SHORTEST_STRETCH):
        if length < shortest:
            continue
        if length > residual.size and length > max(window, shortest):
            break
        length = min(length, residual.size)
        share = min(1.0, sample ** 2 / (length * stretch ** 2))
        everywhere = np.arange(residual.size - length + 1)
        if length < window:
            at_start, at_stop = stretch_zones(residual.size, length, window)
            judged = [(everywhere[~at_start & ~at_stop], None, 0.0, stretch)]
            if length - SHORTEST_STRETCH < len(start):
                judged.append((everywhere[at_start], None, 0.0, start[length - SHORTEST_STRETCH]))
            if 0 <= length - SHORTEST_AT_STOP < len(stop):
                judged.append((everywhere[at_stop], sliding_window_view(residual, length).min(axis=1),
                               *stop[length - SHORTEST_AT_STOP]))
        else:
            judged = [(everywhere, None, 0.0, stretch)]
        for firsts, lowest, center, spread in judged:
            if firsts.size == 0:
                continue
            inside = sums[firsts + length] - sums[firsts]
            precision = 1.0 / sigma_N ** 2 + share * (residual.size - length) / sample ** 2
            offsets = share * (sums[-1] - inside) / sample ** 2 / precision
            excesses = (inside / length if lowest is None else lowest[firsts]) - offsets
            limit = center + FLAG_SIGMA * math.sqrt(1.0 / precision + spread ** 2)
            k = int(np.argmax(excesses))
            if excesses[k] / limit > ratio:
                ratio = excesses[k] / limit
                best = (int(firsts[k]), length, float(excesses[k]), limit, float(offsets[k]))
    return best


def overpull_statistic(measured: np.ndarray, predicted: np.ndarray, window: int, sigma_N: float,
                       scatter: tuple[float, ...], shortest: int = SHORTEST_STRETCH, start: tuple[float, ...] = (),
                       stop: tuple[tuple[float, float], ...] = ()) -> tuple[float, float]:
    """The excess (N) of the stretch of consecutive samples that stands highest above the band
    updated with the other samples, over its flag limit, and that limit (N)
    (:func:`highest_stretch`).  The stroke as a whole is a stretch too, judged against the
    forecast's own band (its mean residual over FLAG_SIGMA sigma): an anomaly over every sample
    of a short stroke leaves no sample to update the band with, and would otherwise be taken for
    the stroke's offset."""
    _, _, excess, limit, _ = highest_stretch(measured, predicted, window, sigma_N, scatter, shortest, start, stop)
    whole = (float(np.mean(measured - predicted)), FLAG_SIGMA * sigma_N)
    return whole if whole[0] / whole[1] > excess / limit else (excess, limit)
