"""A later window of a trip forecast as a user's new log would be (``hookload forecast TRIP
--log LATER``): the trip's log cut in two, the earlier part as the trip file's own log and the
later as the new one, and the later part's pulls forecast one ahead from what the earlier part
gave, then compared with the same pulls forecast within the whole log.

The earlier part is continued, not taken as another trip's prior (:func:`forecast.earlier_window`):
its pulls stay in the fit with every value shared and in the samples' scatter, and both parts are
read with the drawworks the whole log gives (:func:`trip.drawworks_log`) - the same string, hole,
block and sheaves, hours apart.  Where the trip's log is several windows it is cut at its last
window (a later window as the data hold it); a single window of at least twice
:data:`MIN_LATER_PULLS` pulls at the slips period in the middle of its pulls.  A trip that leaves
pulls out by number (``[pulls] skip``) is not cut: its numbers would not carry over to the parts.
"""
from __future__ import annotations

import datetime
import math
from dataclasses import dataclass, replace

import numpy as np

from .forecast import FIRST_SCORED_PULL, PullForecast, TripData, one_pull_ahead, prepare
from .forecast_outputs import forecast_summary
from .injections import flag_score
from .logs import log_rows
from .pulls import Pull, find_pulls, out_of_slips_level
from .trip import Trip

MIN_LATER_PULLS = 15   # a single window is cut only where both parts keep this many pulls
SAME_PULL_S = 60.0     # s: a pull of the later window is the whole log's pull that starts this near it (a start
                       # read off the window's own first samples may move by a 10 s sample or two)


def split_trip(trip: Trip, at_s: float) -> tuple[Trip, Trip]:
    """The trip's log cut at ``at_s`` (s from its start): the samples before as the earlier
    window and those from it on as the later one, each a trip of the same file with the
    drawworks and the out-of-slips level the whole log gives; the service company's records follow
    their times."""
    rows = int(np.searchsorted(trip.log.time_s, at_s))
    if trip.out_of_slips_above is None:   # both parts tell the string on the hook by the whole log's level, too
        trip = replace(trip, out_of_slips_above=out_of_slips_level(trip))
    parts = []
    for keep in (slice(0, rows), slice(rows, None)):
        log = log_rows(trip.log, keep)
        shift = (log.start - trip.log.start).total_seconds()
        expected = trip.expected
        if expected is not None:
            inside = (expected.time_s - shift >= 0.0) & (expected.time_s - shift <= log.time_s[-1])
            expected = replace(expected, time_s=expected.time_s[inside] - shift,
                               hook_load=expected.hook_load[inside], bit_depth=expected.bit_depth[inside],
                               pulling_median=expected.pulling_median[inside])
        windows = tuple(w - shift for w in trip.windows if 0.0 <= w - shift <= log.time_s[-1]) or (0.0,)
        parts.append(replace(trip, log=log, expected=expected, windows=windows))
    return parts[0], parts[1]


def split_time(trip: Trip, pulls: list[Pull]) -> float | None:
    """Where :func:`split_trip` cuts the trip of ``pulls`` (module description), or None where it
    is not cut."""
    if trip.skip:
        return None
    if len(trip.windows) > 1:
        return trip.windows[-1]
    if len(pulls) < 2 * MIN_LATER_PULLS:
        return None
    return cut_before(pulls, len(pulls) // 2)


def cut_before(pulls: list[Pull], index: int) -> float:
    """A time (s from the log's start) to cut a log at before pull ``index``: the middle of the
    slips period between it and the pull before it."""
    return 0.5 * (pulls[index - 1].end_time_s + pulls[index].start_time_s)


@dataclass(frozen=True)
class LaterWindow:
    """A trip's later window forecast from its earlier one, beside the same pulls forecast within
    the whole log."""

    trip: str
    cut_at: datetime.datetime
    earlier_pulls: int
    forecasts: list[PullForecast]
    within: list[PullForecast]   # the same pulls, forecast within the whole log
    later: Trip

    def summary(self) -> dict:
        return forecast_summary(self.trip, self.forecasts, self.later)

    def within_summary(self) -> dict:
        return forecast_summary(self.trip, self.within, self.later)

    def first_pulls(self) -> tuple[float, float]:
        """RMS error (kN) and median band half-width (kN) over the later window's pulls before the
        FIRST_SCORED_PULL-th: what the earlier window alone predicts."""
        first = self.forecasts[:FIRST_SCORED_PULL - 1]
        if not first:
            return math.nan, math.nan
        return (math.sqrt(float(np.mean([f.error_N ** 2 for f in first]))) / 1e3,
                float(np.median([f.band_N for f in first])) / 1e3)


def later_window(data: TripData, priors: list[TripData], within: list[PullForecast]) -> LaterWindow | None:
    """The trip's later window (:func:`split_time`) forecast one pull ahead from its earlier window
    and ``priors`` (the trip's other priors); ``within``: the trip's own forecasts over its whole log.
    None where the trip is not cut."""
    trip = data.trip
    at = split_time(trip, data.pulls)
    if at is None:
        return None
    earlier, later = split_trip(trip, at)
    earlier_data, later_data = (prepare(part, *find_pulls(part)) for part in (earlier, later))
    if not later_data.pulls or not earlier_data.pulls:
        return None
    forecasts = one_pull_ahead(later_data, [earlier_data, *priors])
    shift = (later.log.start - trip.log.start).total_seconds()
    starts = np.array([f.pull.start_time_s - shift for f in within])
    same = []
    for forecast in forecasts:   # the window found alone may start a pull a sample or two apart
        nearest = int(np.argmin(np.abs(starts - forecast.pull.start_time_s)))
        if abs(starts[nearest] - forecast.pull.start_time_s) > SAME_PULL_S:
            return None
        same.append(within[nearest])
    return LaterWindow(trip.name, later.log.start, len(earlier_data.pulls), forecasts, same, later)


def flags_of(window: LaterWindow) -> tuple[float, float, float]:
    """The later window's flags measured as the trips' are (:func:`injections.flag_score`), from
    its first pull (forecast from the earlier window's pulls): found 100 kN overpulls spanning two
    or more samples, 50 kN spanning three or more (%), false alarms per 100 strokes."""
    score = flag_score(window.later, window.forecasts, first=1)
    return score.spanning(100e3, 2), score.spanning(50e3, 3), score.false_alarms_per_100


def _percent(block: dict, key: str = "steady_rms_percent") -> str:
    value = block.get(key, math.nan) if block else math.nan
    return "-" if value is None or not math.isfinite(value) else f"{value:.2f} %"


def section(windows: list[LaterWindow]) -> list[str]:
    """The report's part on later windows: one row a trip that is cut (module description)."""
    from .forecast_report import (DETECT_50_PERCENT, DETECT_100_PERCENT, FALSE_ALARMS_PER_100,
                                  ONE_AHEAD_LIMIT_PERCENT, ONE_AHEAD_MIN_PULLS)

    later_key = f"from_the_{FIRST_SCORED_PULL}th_pull"
    lines = ["## A later window, forecast as a new log", "",
             "What a user's new window of a known trip gets (`hookload forecast TRIP --log LATER`, and the "
             "monitor following it): each trip's log cut in two (at its last window, or a single window of "
             f"at least {2 * MIN_LATER_PULLS} pulls at the slips period in the middle of its pulls; "
             "`runner/hookload/field/later_windows.py`), the earlier part taken as the trip file's log, "
             "the later part's pulls forecast one ahead from what the earlier part gave: its pulls continued "
             "in the fit and in the samples' scatter, both parts read with the drawworks their empty block "
             "gives together. Its flags are measured from its first pull (injected overpulls and false alarms "
             "alike), which the earlier part's pulls forecast. Beside it, the same pulls forecast within the "
             "whole log.", "",
             f"| trip | cut at | pulls before, after | one ahead from its {FIRST_SCORED_PULL}th pull: per pull | "
             f"against the stroke medians | within the whole log: per pull | against the stroke medians | "
             f"its first {FIRST_SCORED_PULL - 1} pulls: RMS error, median band | 100 kN over 2+ / 50 kN over 3+ "
             "found | false alarms per 100 strokes | target |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for window in windows:
        summary, within = window.summary(), window.within_summary()
        strokes = summary.get("stroke_medians", {}).get(later_key, {})
        within_strokes = within.get("stroke_medians", {}).get(later_key, {})
        error, band = window.first_pulls()
        found_100, found_50, alarms = flags_of(window)
        scored = strokes.get("strokes", 0) if strokes else 0
        target = "-"
        if scored >= ONE_AHEAD_MIN_PULLS:
            passed = (strokes["rms_percent"] <= ONE_AHEAD_LIMIT_PERCENT and found_100 >= DETECT_100_PERCENT
                      and found_50 >= DETECT_50_PERCENT and alarms <= FALSE_ALARMS_PER_100)
            target = (f"<= {ONE_AHEAD_LIMIT_PERCENT:g} % of the stroke medians, >= {DETECT_100_PERCENT:g} / "
                      f">= {DETECT_50_PERCENT:g} % found, <= {FALSE_ALARMS_PER_100:g}: "
                      f"{'pass' if passed else 'FAIL'}")
        found = "-" if not math.isfinite(found_100) else (
            f"{found_100:.0f} / {found_50:.0f} %" if math.isfinite(found_50) else f"{found_100:.0f} / - %")
        lines.append(f"| {window.trip} | {window.cut_at.strftime('%Y-%m-%d %H:%M')} UTC | {window.earlier_pulls}, "
                     f"{len(window.forecasts)} | {_percent(summary[later_key])} | "
                     f"{_percent(strokes, 'rms_percent')} ({scored} strokes) | {_percent(within[later_key])} | "
                     f"{_percent(within_strokes, 'rms_percent')} | "
                     + ("- | " if not math.isfinite(error) else f"{error:.1f} kN, +/- {band:.0f} kN | ")
                     + f"{found} | " + ("-" if not math.isfinite(alarms) else f"{alarms:.1f}") + f" | {target} |")
    lines += ["", "Where the later window scores as the whole log does on the same pulls, the earlier window "
              "carried over what the whole log knows; its first pulls, before the window has any of its own, "
              "are forecast from the earlier window alone.", ""]
    return lines
