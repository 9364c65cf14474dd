"""An independent measure of each stroke: the median hook load over the block's moving samples,
as the data's own quality tables list it (the JSON beside each Volve window:
``quality.string_pull_strokes`` for the strokes that pulled the string, and
``quality.string_lowering_strokes`` for those that lowered it).  The project's own per-pull load
(:mod:`pulls`, :mod:`scoring`) rests on its steady samples, which on a 10 s log can be one or two
taken as the block speeds up or stops; the stroke medians are defined elsewhere and by others,
so a score against them cannot be flattered by the project's choice of samples.

A trip file names the tables in ``[log] stroke_medians``; each stroke is paired with the pull that
starts within :data:`MATCH_DEPTH_M` of it and scored with what was forecast for that pull (its
figure, the expected median of its moving samples, :mod:`stroke_ends`): the data measure the
stroke by their own rule, the forecast is the one a user is given.  Errors are given in % of the
measured hook load and in % of the string's weight as the log reads it (hook load minus the
travelling equipment), which on a light string is the fairer measure.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..paths import display_path
from .sources import FieldDataError

PULL_TABLE, LOWERING_TABLE = "string_pull_strokes", "string_lowering_strokes"
MIN_MOVING_SAMPLES = 3   # a stroke with fewer moving samples has no median worth the name
MATCH_DEPTH_M = 2.0      # m, how far a stroke's start bit depth may lie from a pull's


@dataclass(frozen=True)
class StrokeMedian:
    """One stroke of a data table: start and end bit depth (m), the median hook load while the
    block moved (N), the moving time (s) and the number of moving samples; ``direction`` +1 for
    a pull, -1 for a lowering."""

    bit_depth_from_m: float
    bit_depth_to_m: float
    median_N: float
    moving_s: float
    samples: int
    direction: int

    @property
    def travel_m(self) -> float:
        return self.bit_depth_from_m - self.bit_depth_to_m


def read_stroke_medians(path: Path) -> list[StrokeMedian]:
    """The strokes of one window's quality JSON (both tables, those with at least
    :data:`MIN_MOVING_SAMPLES` moving samples); raises FieldDataError naming the file and item."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise FieldDataError(f"{display_path(path)}: not a readable JSON file ({error}); accepted: a window's "
                             "quality JSON") from None
    quality = data.get("quality") if isinstance(data, dict) else None
    if not isinstance(quality, dict) or not any(key in quality for key in (PULL_TABLE, LOWERING_TABLE)):
        raise FieldDataError(f"{display_path(path)}: no quality.{PULL_TABLE} or quality.{LOWERING_TABLE}; accepted: "
                             "a window's quality JSON listing its strokes")
    strokes = []
    for table, direction in ((PULL_TABLE, 1), (LOWERING_TABLE, -1)):
        for index, entry in enumerate(quality.get(table, [])):
            where = f"{display_path(path)}: quality.{table}[{index}]"
            try:
                values = [float(entry[key]) for key in ("bit_depth_from_m", "bit_depth_to_m",
                                                        "hook_load_moving_median_kN", "moving_duration_s")]
                samples = int(entry["n_moving_samples"])
            except (KeyError, TypeError, ValueError):
                raise FieldDataError(f"{where}: accepted: bit_depth_from_m, bit_depth_to_m, "
                                     "hook_load_moving_median_kN, moving_duration_s and n_moving_samples, "
                                     "numbers") from None
            if not all(math.isfinite(value) for value in values) or values[3] <= 0.0:
                raise FieldDataError(f"{where}: accepted: finite numbers and a moving time > 0 s")
            if samples < MIN_MOVING_SAMPLES:
                continue
            stroke = StrokeMedian(values[0], values[1], values[2] * 1e3, values[3], samples, direction)
            if direction * stroke.travel_m > 0.0:
                strokes.append(stroke)
    return strokes


def matching(strokes: list[StrokeMedian], bit_depth_m: float, direction: int) -> StrokeMedian | None:
    """The stroke of ``direction`` that starts within :data:`MATCH_DEPTH_M` of ``bit_depth_m``."""
    near = [s for s in strokes if s.direction == direction and abs(s.bit_depth_from_m - bit_depth_m) <= MATCH_DEPTH_M]
    return min(near, key=lambda s: abs(s.bit_depth_from_m - bit_depth_m)) if near else None


@dataclass(frozen=True)
class StrokeScore:
    """Predicted against the stroke medians: how many, RMS in kN, in % of the hook load and in %
    of the string's weight as read (hook load minus travelling equipment)."""

    strokes: int
    rms_N: float
    rms_percent: float
    rms_percent_of_string: float

    def as_dict(self) -> dict:
        return {"strokes": self.strokes, "rms_kN": self.rms_N / 1e3, "rms_percent": self.rms_percent,
                "rms_percent_of_string_weight": self.rms_percent_of_string}


def stroke_score(pairs: list[tuple[StrokeMedian, float]], travelling_weight_N: float) -> StrokeScore:
    """The score of ``pairs`` (a stroke and its prediction, N)."""
    if not pairs:
        return StrokeScore(0, math.nan, math.nan, math.nan)
    measured = np.array([stroke.median_N for stroke, _ in pairs])
    errors = np.array([predicted for _, predicted in pairs]) - measured
    rms = lambda values: float(np.sqrt(np.mean(values ** 2)))  # noqa: E731
    return StrokeScore(len(pairs), rms(errors), 100.0 * rms(errors / measured),
                       100.0 * rms(errors / (measured - travelling_weight_N)))


def forecast_strokes(trip, forecasts: list[tuple]) -> list[tuple[StrokeMedian, float]]:
    """The trip's stroke medians (``trip.stroke_medians``) that match the pulls of ``forecasts`` (a
    pull and what was forecast for it, N), each with that forecast."""
    pairs = []
    for pull, predicted_N in forecasts:
        stroke = matching(trip.stroke_medians, pull.bit_depth_start_m, pull.direction)
        if stroke is not None:
            pairs.append((stroke, predicted_N))
    return pairs
