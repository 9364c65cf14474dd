"""The live trip monitor: a growing log read at every look, its pulls found as they end, each
pull forecast before its samples are judged, and alarms raised as the samples come in.

**Set-up.**  What the trip tools take from the whole log - the out-of-slips level (the midpoint
of the load's 10th and 90th percentiles, :func:`hookload.field.pulls.out_of_slips_level`) and the
sheave efficiency read off the descending empty block (``rig.sheave_efficiency =
"from_empty_block"``) and the travelling equipment read at rest in the slips
(``rig.travelling_equipment_weight_kN = "from_log"``) - a live monitor can only take from the log
so far.  Where the trip file does not state them, they are found on the first ``setup_s`` of log
time (longer if the empty block has not descended by then; on the whole log where it ends
before, :meth:`Monitor.close`), rounded (the level to 0.1 kN) and kept for the rest of the
trip; :attr:`Monitor.settings` holds them as ``--set`` overrides, with which the offline
``hookload forecast`` gives the same forecasts.

**Pulls.**  A pull (:func:`hookload.field.pulls.all_pulls`) is complete when a sample after it
has the string off the hook: from then on nothing later in the log changes it.  Each complete
pull is forecast by the one-pull-ahead forecaster (:class:`hookload.field.forecast.OnePullAhead`)
that the offline forecast steps through, on one prediction cache for the whole log.

**Alarms** (each raised once, with the log time of the sample that showed it):
- ``overpull``: the samples of the pull in progress stand above the forecast band (the statistic
  of :func:`hookload.field.flags.overpull_statistic` on the steady samples so far, the band
  of :func:`hookload.field.forecast.expected_pull`), or the complete pull is flagged;
- ``slack_off``: on a pull, weight lost: its samples below the band by SLACK_OFF_MULTIPLE times
  the limit over at least 3 m of travel (lost weight stays lost; a sample's dip as the block
  jerks is not it); on a lowering stroke, a set-down: its samples below the band by the flag
  limit, in progress or when the complete stroke is flagged (the offline flag of a lowering
  stroke, which judges it for weight lost only);
- ``dropout``: a required channel missing in DROPOUT_ROWS rows in a row;
- ``range``: the bit depth read above the rig floor or deeper than the well's trajectory and
  geometry reach (a glitch of the depth register); such samples are read as missing until it
  lies within the well again;
- ``frozen``: the hook load or bit depth the same number in FROZEN_ROWS rows with the string on
  the hook while the block moves more than FROZEN_BLOCK_M (after the set-up, which fixes the
  out-of-slips level);
- ``stalled``: no new row for ``stall_s`` of wall time;
- ``restriction``: a complete stroke's catch joins a diagnosis that names a kind
  (:func:`hookload.field.diagnosis.diagnose` on the strokes forecast so far): the kind, where in
  the hole and the evidence, once for each restriction (its kind and the first stroke it caught);
  where a later stroke makes the diagnosis read otherwise (another kind, or undecided), a note
  says so with the new evidence, and the alarm stays;
- ``friction_trend``: the friction factor fitted on each complete pull alone rises beyond the
  scatter of the first pulls' factors: after every pull, the trend ``hookload diagnose`` finds on
  a whole trip (:func:`hookload.field.friction_trend.friction_trend`: each pull's factor with the
  other fitted parameters held at the latest fit, the CUSUM alarm) on the pulls so far; once a
  trip, never cleared.
"""
from __future__ import annotations

import datetime
import math
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..field.calibration import applied
from ..field.flags import OVERPULL_LENGTH_M, SHORTEST_STRETCH, STRETCH_WORDS, overpull_statistic, window_samples
from ..field.forecast import (Fit, OnePullAhead, PullForecast, TripData, expected_pull, prepared_priors, steady_offset,
                              stretch_scatter)
from ..field.friction_trend import BASELINE_PULLS, CUSUM_H, FrictionTrend, friction_trend
from ..field.model import check_model, steady_pulling_load
from ..field.outputs import _finite_json
from ..field.pulls import Pull, all_pulls, bit_depths_along, hanging_samples, left_out, out_of_slips_level
from ..field.scoring import Reading, compare_pull
from ..field.string_fill import read_missing, stroke_missing
from ..field.trip import (FROM_EMPTY_BLOCK, FROM_LOG, FRICTION_FACTORS, ReadOffLogError, Trip,
                          TripError, load_trip, log_window, rig_description, one_log_problems, trip_table, well_reach)
from ..paths import display_path
from .follow import LiveLog, follower, missing_channels
from .moves import trace_moves
from .view import fitted_factors, readable_setting

SETUP_S = 1800.0          # s of log time on which a level and an efficiency the file leaves open are found
DROPOUT_ROWS = 3          # rows in a row without a required channel that raise a dropout alarm
FROZEN_ROWS = 8           # rows in a row with one value of a channel that raise a frozen-channel alarm
FROZEN_BLOCK_M = 2.0      # m the block must move meanwhile, the string on the hook (in the slips the bit stays)
SLACK_OFF_MULTIPLE = 2.0  # the slack-off limit in overpull flag limits: where each stroke ends and the string
                          # is set down, F-4 reads up to 1.2 flag limits under the forecast (pulls 4, 8, 26)
TRACE_S = 1200.0          # s of log the page's trace shows
FRICTION_CURVES = (0.1, 0.2, 0.3, 0.4)   # friction factors of the broomstick's curves
CURVE_POINTS = 24
NOTED_MOVES = {"hanging, block still": "the string was taken on the hook with the block still",
               "working the pipe": "the string was worked up and down on the hook",
               "pumping": "the pumps ran with the string on the hook",
               "rotating": "the string was rotated on the hook"}   # moves on the hook that are no pull


class MonitorError(ValueError):
    """A trip the monitor cannot follow; ``lines`` name the file, key and what is accepted."""

    def __init__(self, lines: list[str]):
        super().__init__("\n".join(lines))
        self.lines = lines


@dataclass(frozen=True)
class Event:
    """One thing the monitor saw: ``kind`` (setup, pull, alarm, cleared, note), a stable ``id``
    (the same on a resumed run), the log time of the sample it is about, a message and details."""

    kind: str
    id: str
    log_time_utc: str
    message: str
    details: dict

    def as_dict(self, wall: float) -> dict:
        return {"kind": self.kind, "id": self.id, "log_time_utc": self.log_time_utc,
                "wall_time_utc": datetime.datetime.fromtimestamp(wall, datetime.timezone.utc).isoformat(),
                "message": self.message, **self.details}


def _kn(value: float) -> float:
    return round(value / 1e3, 3) if math.isfinite(value) else None


def followed_log(trip_path: Path, data: dict, log_path: Path | None = None) -> Path:
    """The log a monitor of the trip table ``data`` follows: ``log_path``, else its ``log.file``."""
    return Path(log_path) if log_path is not None else Path(trip_path).parent / data["log"]["file"]


def _open_settings(data: dict, trip_path: Path) -> dict[str, bool]:
    """Which log-derived settings the trip file (with its rig's file) leaves open; raises TripError."""
    table = data.get("rig", {})
    rig_file = trip_path.parent / table["file"] if "file" in table else None
    rig = rig_description(table, rig_file, display_path(trip_path))
    return {"level": "out_of_slips_above_kN" not in data.get("pulls", {}),
            "efficiency": rig.get("sheave_efficiency", 1.0) == FROM_EMPTY_BLOCK,
            "tare": table.get("travelling_equipment_weight_kN") == FROM_LOG}


class Monitor:
    """Follows ``log_path`` for the trip file ``trip_path`` (see the module description)."""

    def __init__(self, trip_path: Path, log_path: Path | None = None, overrides: list[str] = (),
                 settings: list[str] | None = None, setup_s: float = SETUP_S, stall_s: float = 60.0):
        self.trip_path = Path(trip_path)
        self.overrides = list(overrides)
        self.log_file = Path(log_path) if log_path is not None else None   # in place of the file's whole log
        try:
            data = trip_table(self.trip_path, self.overrides, self.log_file)
            window = log_window(data, display_path(self.trip_path))
            self.open = _open_settings(data, self.trip_path)
        except TripError as error:
            raise MonitorError(error.lines) from None
        several = one_log_problems(data, display_path(self.trip_path))
        if several:
            raise MonitorError(several)
        self.log_path = followed_log(self.trip_path, data, log_path)
        self.reach_m = well_reach(data, self.trip_path)
        self.mnemonics = data["log"].get("mnemonics")
        self.live = LiveLog(self.log_path.name, window.get("start"), window.get("end"))
        self.follower = follower(self.log_path, self.mnemonics)
        self.settings: list[str] | None = settings if settings is not None else \
            ([] if not any(self.open.values()) else None)
        self.setup_s, self.stall_s = setup_s, stall_s
        self.trip: Trip | None = None
        self.forecaster: OnePullAhead | None = None
        self.priors: list[TripData] = []
        self.key = ("live", str(self.trip_path))
        self.pulls: list[Pull] = []
        self.compared = []
        self.trend: FrictionTrend | None = None
        self.raised: set[str] = set()
        self.named: dict[int, str] = {}   # the kind a restriction alarm named, by its diagnosis's first stroke
        self.active: dict[str, str] = {}
        self.last_row_wall = time.time()
        self.status = f"waiting for the log {self.log_path}"
        self.live_pull: dict | None = None
        self.next_pull: dict | None = None
        self.curves: dict | None = None
        self.found: list[Pull] = []
        self.left_out: dict[int, str] = {}
        self._moves_from = 0
        self._noted: set[str] = set()
        self._checked = 0
        self._missing = dict.fromkeys(("hook_load", "block_position", "bit_depth"), 0)
        self._frozen = dict.fromkeys(("hook_load", "bit_depth"), 1)
        self.ended = False   # the log grows no more (close): every stroke found has ended

    def follow(self, log_path: Path, stall_s: float) -> None:
        """Follow ``log_path`` instead of the trip's log (a replay of it), calling it stalled after
        ``stall_s`` s without a row; before the first look."""
        self.log_path, self.stall_s = Path(log_path), stall_s
        self.live = LiveLog(self.log_path.name, self.live.start, self.live.end)
        self.follower = follower(self.log_path, self.mnemonics)

    # ----------------------------------------------------------------- looking at the log
    def look(self, now: float | None = None) -> list[Event]:
        """Read what the log brought and judge it; the events it gave rise to."""
        now = time.time() if now is None else now
        started = time.time()
        events: list[Event] = []
        arrived = self.follower.look()
        for note in arrived.notes:
            events.append(self._note(note))
        before = len(self.live)
        for rows in arrived.rows:
            for note in self.live.add(rows):
                events.append(self._note(note))
        if len(self.live) > before:
            if "stalled" in self.active:
                events.append(self._clear("stalled", "the log is growing again"))
            events += self._judge()
            self.last_row_wall = now + time.time() - started   # the stall counts from the end of the judging
        elif len(self.live) and now - self.last_row_wall > self.stall_s and "stalled" not in self.active:
            last = self._moment(len(self.live) - 1)
            events.append(self._alarm("stalled", f"stalled-{last}", last,
                                      f"the log stopped growing: no row for {now - self.last_row_wall:.0f} s "
                                      f"(the last at {last})", {}))
        return events

    def close(self) -> list[Event]:
        """The log has ended (a file read to its end, a replay over): a set-up still waiting for
        ``setup_s`` of log takes the log as it is (a window shorter than that is judged too,
        and ``settings`` say what it found), and every stroke found has ended, the last one too
        where the string still hangs on the hook (as ``hookload forecast`` judges the whole log);
        the events that gives."""
        if not len(self.live) or (self.trip is None and self.settings is not None):
            return []
        self.ended = True
        if self.trip is None:
            self.setup_s = min(self.setup_s, float(self.live.time_log().time_s[-1]))
        return self._judge()

    @property
    def rows_read(self) -> int:
        """The rows of the log taken so far."""
        return len(self.live)

    def latest_moment(self) -> str:
        """The log time of the last row read ('' before the first)."""
        return self._moment(len(self.live) - 1) if len(self.live) else ""

    def _time_log(self):
        """The log so far with a bit depth beyond the well (above the rig floor, or deeper than its
        trajectory and geometry reach) read as missing: a glitch of the depth register must not
        stop the monitor (:meth:`_sensors` raises its alarm), as offline such a log is refused."""
        log = self.live.time_log()
        bit = log.channels.get("bit_depth")
        beyond = False if bit is None else (bit < 0.0) | (bit > self.reach_m)
        if not np.any(beyond):
            return log
        return replace(log, channels={**log.channels, "bit_depth": np.where(beyond, np.nan, bit)})

    def _moment(self, index: int) -> str:
        log = self.live.time_log()
        return (log.start + datetime.timedelta(seconds=float(log.time_s[index]))).isoformat()

    def _note(self, message: str) -> Event:
        stamp = self._moment(len(self.live) - 1) if len(self.live) else ""
        return Event("note", f"note-{stamp}-{message}", stamp, message, {})

    def _alarm(self, alarm: str, key: str, moment: str, message: str, details: dict) -> Event:
        self.raised.add(key)
        self.active[alarm] = key
        return Event("alarm", key, moment, message, {"alarm": alarm, **details})

    def _clear(self, alarm: str, message: str, index: int | None = None) -> Event:
        key = self.active.pop(alarm)
        stamp = self._moment(len(self.live) - 1 if index is None else index)
        return Event("cleared", f"cleared-{key}", stamp, message, {"alarm": alarm})

    # ----------------------------------------------------------------- set-up
    def _set_up(self, log) -> list[Event]:
        if self.settings is None:
            if log.time_s[-1] < self.setup_s:
                self.status = f"set-up: {log.time_s[-1] / 60:.0f} of {self.setup_s / 60:.0f} min of log read"
                return []
            first = _prefix(log, int(np.searchsorted(log.time_s, self.setup_s)) + 1)
            try:
                trip = load_trip(self.trip_path, self.overrides, log=first, log_file=self.log_file)
            except ReadOffLogError:
                try:   # the empty block has not descended or rested yet: the whole log so far
                    trip = load_trip(self.trip_path, self.overrides, log=log, log_file=self.log_file)
                except ReadOffLogError as error:
                    self.status = f"set-up: {error.lines[0]}"
                    return []
                except TripError as error:
                    raise MonitorError(error.lines) from None
            except TripError as error:
                raise MonitorError(error.lines) from None
            settings = []
            if self.open["level"]:
                settings.append(f"pulls.out_of_slips_above_kN={round(float(out_of_slips_level(trip)) / 1e3, 1)!r}")
            if self.open["efficiency"]:
                settings.append(f"rig.sheave_efficiency={float(trip.sheave_efficiency)!r}")
            if self.open["tare"]:
                settings.append(f"rig.travelling_equipment_weight_kN={float(trip.travelling_weight) / 1e3!r}")
            self.settings = settings
        try:
            self.trip = load_trip(self.trip_path, [*self.overrides, *self.settings], log=log, log_file=self.log_file)
            check_model(self.trip)
            self.priors = prepared_priors(self.trip)
        except TripError as error:
            raise MonitorError(error.lines) from None
        self.forecaster = OnePullAhead(self._data(self.trip, []), self.priors)
        stamp = self._moment(min(int(np.searchsorted(log.time_s, self.setup_s)), len(self.live) - 1))
        words = [readable_setting(item) for item in self.settings]
        text = (", ".join(f"{w['name']} {w['value']}" for w in words) + " (monitor.json keeps them as --set "
                "overrides)") if words else "none needed"
        return [Event("setup", "setup", stamp, f"set up on the log up to {stamp}: {text}",
                      {"settings": list(self.settings)})]

    def _data(self, trip: Trip, slips) -> TripData:
        return TripData(trip, list(self.pulls), slips, Reading(), list(self.compared), self.key)

    # ----------------------------------------------------------------- judging
    def _judge(self) -> list[Event]:
        raw = self.live.time_log()
        log = self._time_log()
        missing = missing_channels(log)
        if missing:
            raise MonitorError([f"{self.log_path}: has no {', '.join(missing)}; accepted: a log with the channels "
                                f"hook_load, block_position and bit_depth (the trip's log.mnemonics name them)"])
        events = self._set_up(log) if self.trip is None else []
        events += self._sensors(raw)
        if self.trip is None:
            return events
        trip = replace(self.trip, log=log)
        found, slips = all_pulls(trip)
        out = {entry.pull.number: entry.reason for entry in left_out(trip, found)}
        self.found, self.left_out = found, out
        events += self._moves(trip)
        complete = found if self.ended else ended_strokes(trip, found)
        done = {pull.number for pull in complete}
        kept = [pull for pull in complete if pull.number not in out]
        for pull in complete:
            if pull.number in out and f"left-{pull.number}" not in self.raised:
                self.raised.add(f"left-{pull.number}")
                events.append(Event("note", f"left-{pull.number}", self._moment(pull.end),
                                    f"pull {pull.number} left out: {out[pull.number]}", {"pull": pull.number}))
        for pull in kept[len(self.pulls):]:
            self.pulls.append(pull)
            self.compared.append(compare_pull(trip, pull, slips))
            forecast = self.forecaster.forecast(self._data(trip, slips))
            events += self._pull_events(trip, forecast)
            events += self._friction_events(trip, slips, forecast)
        fitted = self.forecaster.fit_next(self._data(trip, slips))
        going = [pull for pull in found if pull.number not in done]
        self.live_pull = None
        if going and going[-1].number not in out:
            events += self._pull_in_progress(trip, going[-1], slips, fitted)
        self._next(trip, fitted)
        self.status = f"following: {len(self.pulls)} pulls forecast, {self.rows_read} rows read"
        return events

    def _moves(self, trip: Trip) -> list[Event]:
        """A note for each time the string was taken out of the slips and set back without a pull
        (it hung with the block still, was worked, pumped through or rotated, in the slips before
        and after), once it is back in the slips: its load has no forecast, and the note says why."""
        moves = trace_moves(trip, self.found, self.left_out, self._moves_from)
        events = []
        for before, move, after in zip(moves, moves[1:], moves[2:]):
            # in the slips on both sides: a move going on as the log grows may yet become a pull
            if move["kind"] not in NOTED_MOVES or before["kind"] != "in slips" or after["kind"] != "in slips":
                continue
            first, last = (int(np.searchsorted(trip.log.time_s, t)) for t in (move["start_s"], move["end_s"]))
            start, end = self._moment(first), self._moment(last)
            if f"move-{start}" in self._noted:
                continue
            self._noted.add(f"move-{start}")
            highest = float(np.nanmax(trip.log.channels["hook_load"][first:last + 1]))
            events.append(Event("note", f"move-{start}", end,
                                f"no pull from {start[11:19]} to {end[11:19]}: {NOTED_MOVES[move['kind']]} and set "
                                f"back, hook load up to {highest / 1e3:.0f} kN; not a pull, so not forecast",
                                {"move": move["kind"], "from_utc": start, "max_kN": _kn(highest)}))
        if len(moves) > 2:
            self._moves_from = int(np.searchsorted(trip.log.time_s, moves[-3]["start_s"]))
        return events

    def _pull_events(self, trip: Trip, forecast: PullForecast) -> list[Event]:
        pull = forecast.pull
        moment = self._moment(pull.end)
        alarm = _JUDGED_FOR[pull.lowering]
        key = f"{alarm}-{pull.number}"
        raised_now = forecast.flagged and key not in self.raised
        lost = None if pull.lowering else _weight_lost(trip, forecast)
        lost_alarm = None
        if lost is not None and lost[0] > lost[1] and f"slack_off-{pull.number}" not in self.raised:
            # weight lost that its latest sample shows, which was not judged while it went on
            under, limit = lost
            lost_alarm = self._alarm("slack_off", f"slack_off-{pull.number}", moment,
                                     f"weight lost on pull {pull.number}: its lowest {LOST_WORDS} stands "
                                     f"{under / 1e3:.1f} kN under the forecast (limit {limit / 1e3:.1f} kN), "
                                     f"from {pull.bit_depth_start_m:.1f} m",
                                     {"pull": pull.number, "size_kN": _kn(-under),
                                      "bit_depth_m": pull.bit_depth_start_m})
        verdict, beyond = self._verdict(forecast, lost)
        details = {"pull": pull.number, "bit_depth_m": pull.bit_depth_start_m,
                   "predicted_kN": _kn(forecast.predicted_N), "band_kN": _kn(forecast.band_N),
                   "measured_kN": _kn(forecast.measured_N), "error_kN": _kn(forecast.error_N),
                   "fitted": forecast.fit.as_dict(), "standard_errors": forecast.fit.standard_errors(),
                   "flagged": forecast.flagged, "beyond_band_kN": _kn(beyond), "verdict": verdict}
        events = [Event("pull", f"pull-{pull.number}", moment,
                        f"{'lowering stroke' if pull.lowering else 'pull'} {pull.number} from "
                        f"{pull.bit_depth_start_m:.1f} m: forecast "
                        f"{forecast.predicted_N / 1e3:.1f} +/- {forecast.band_N / 1e3:.1f} kN, measured "
                        f"{forecast.measured_N / 1e3:.1f} kN ({verdict})", details)]
        if raised_now:
            name, stands = _flag_words(forecast)
            events.append(self._alarm(alarm, key, moment,
                                      f"{name} on {_stroke_words(pull)}: {stands} (limit "
                                      f"{forecast.flag_limit_N / 1e3:.1f} kN), from {pull.bit_depth_start_m:.1f} m",
                                      {"pull": pull.number, "size_kN": _kn(-forecast.overpull_N if pull.lowering
                                                                           else forecast.overpull_N),
                                       "bit_depth_m": pull.bit_depth_start_m}))
        if lost_alarm is not None:
            events.append(lost_alarm)
        self.active.pop("overpull", None)
        self.active.pop("slack_off", None)
        return events + self._restriction_events(trip, forecast, moment)

    def _restriction_events(self, trip: Trip, forecast: PullForecast, moment: str) -> list[Event]:
        """The restriction alarm of a diagnosis that names a kind and that this stroke caught."""
        from ..field.diagnosis import UNDECIDED, diagnose

        events = []
        found = diagnose(trip, self.forecaster.forecasts)
        for diagnosis in found:   # a named restriction that the strokes since read otherwise: said, not cleared
            named = self.named.get(diagnosis.strokes[0])
            if named is not None and named != diagnosis.kind and forecast.pull.number in diagnosis.strokes:
                self.named[diagnosis.strokes[0]] = diagnosis.kind
                strokes = ", ".join(map(str, diagnosis.strokes))
                events.append(Event("note", f"revised-{named}-{diagnosis.strokes[0]}-{forecast.pull.number}", moment,
                                    f"restriction named {named.replace('_', ' ')} on stroke {diagnosis.strokes[0]}, "
                                    f"with stroke {forecast.pull.number} now {diagnosis.kind.replace('_', ' ')} "
                                    f"(strokes {strokes}): {diagnosis.evidence}",
                                    {"named": named, "kind": diagnosis.kind, "strokes": list(diagnosis.strokes),
                                     "evidence": diagnosis.evidence}))
        for diagnosis in found:
            if diagnosis.kind == UNDECIDED or forecast.pull.number not in diagnosis.strokes:
                continue
            key = f"restriction-{diagnosis.kind}-{diagnosis.strokes[0]}"
            if key in self.raised:
                continue
            self.named[diagnosis.strokes[0]] = diagnosis.kind
            count = len(diagnosis.candidates)
            where = "" if not count else f" at {diagnosis.depth_m:.1f} m MD" + \
                (f" (the deepest of {count} candidates one joint apart)" if count > 1 else "")
            strokes = ", ".join(map(str, diagnosis.strokes))
            events.append(self._alarm("restriction", key, moment,
                                      f"restriction: likely {diagnosis.kind.replace('_', ' ')}{where}, caught on "
                                      f"strokes {strokes}: {diagnosis.evidence}",
                                      {"kind": diagnosis.kind, "confidence": diagnosis.confidence,
                                       "pattern": diagnosis.pattern, "strokes": list(diagnosis.strokes),
                                       "depth_m": diagnosis.depth_m if count else None, "candidates": count,
                                       "evidence": diagnosis.evidence}))
            self.active.pop("restriction", None)   # a restriction stays named: nothing clears it
        return events

    def _friction_events(self, trip: Trip, slips, forecast: PullForecast) -> list[Event]:
        """The friction trend on the pulls so far, and its alarm the first time it finds one."""
        self.trend = found = friction_trend(self._data(trip, slips), self.forecaster.forecasts, self.forecaster.model)
        if found.alarm is None or "friction_trend" in self.raised:
            return []
        at = next(i for i, p in enumerate(found.pulls) if p.number == found.alarm)
        pull, (mean, scale) = found.pulls[at], found.baseline
        event = self._alarm("friction_trend", "friction_trend", self._moment(forecast.pull.end),
                            f"friction trend: the {found.parameter} factor fitted on each pull alone rose beyond the "
                            f"scatter of the first {BASELINE_PULLS} pulls' factors ({mean:.3f} +/- {scale:.3f}): pull "
                            f"{pull.number} reads {pull.factor:.3f} +/- {pull.sd:.3f} (CUSUM {found.cusum[at]:.1f} > "
                            f"{CUSUM_H:g}); a rising friction factor suggests restrictions are forming",
                            {"pull": pull.number, "factor": pull.factor, "sd": pull.sd, "parameter": found.parameter,
                             "baseline": [mean, scale], "cusum": float(found.cusum[at])})
        self.active.pop("friction_trend", None)   # a trend stays found: nothing clears it
        return [event]

    def friction(self) -> dict | None:
        """The friction trend so far as the page draws it (None before the first pull): the
        pulls' factors with their log times (UTC) and the band's width in standard deviations."""
        if self.trend is None:
            return None
        start = self.live.time_log().start
        view = self.trend.as_dict()
        for row in view["pulls"]:
            row["time_utc"] = (start + datetime.timedelta(seconds=row["time_s"])).isoformat()
        return _finite_json({**view, "band_sigma": self.trip.band_sigma})

    def _verdict(self, forecast: PullForecast, lost: tuple[float, float] | None) -> tuple[str, float]:
        """Where a complete stroke's steady load fell against its band, and, outside it, by how much
        (N, signed: + above) and which alarm that raised or why none: the words of its pull event.
        A pull is judged for an overpull above the band and for weight lost below it, a lowering
        stroke for a set-down below it (the offline flag's sides); ``lost``: a pull's weight-lost
        statistic and limit (N, :func:`_weight_lost`), None for a lowering stroke."""
        pull, error, band = forecast.pull, forecast.measured_N - forecast.predicted_N, forecast.band_N
        flagged = f"{_JUDGED_FOR[pull.lowering]}-{pull.number}" in self.raised or forecast.flagged
        name, stands = _flag_words(forecast)
        limit = f"the flag limit {forecast.flag_limit_N / 1e3:.1f} kN"
        if abs(error) <= band:
            if flagged:
                return f"inside the band as a whole; {name} alarm: {stands}, over {limit}", 0.0
            return "inside the band", 0.0
        beyond = error - math.copysign(band, error)
        words = f"{abs(beyond) / 1e3:.1f} kN {'above' if error > 0 else 'below'} the band"
        if (error < 0) == pull.lowering:   # the side the stroke's flag judges
            return (f"{words}: {name} alarm", beyond) if flagged else (f"{words}; no alarm: {stands}, under {limit}",
                                                                          beyond)
        if pull.lowering:
            return f"{words}; no alarm: a lowering stroke is judged for weight lost (a set-down) only", beyond
        if f"slack_off-{pull.number}" in self.raised:
            return f"{words}: weight-lost alarm", beyond
        under, limit = lost
        return (f"{words}; no alarm: its lowest {LOST_WORDS} stands {under / 1e3:.1f} kN under the forecast, under "
                f"the weight-lost limit {limit / 1e3:.1f} kN ({SLACK_OFF_MULTIPLE:g} flag limits: where a stroke "
                "ends the string is set in the slips)"), beyond

    def _pull_in_progress(self, trip: Trip, pull: Pull, slips, fitted: Fit) -> list[Event]:
        """The pull still going on judged on its samples so far against the fit before it, its
        ends read as the strokes so far read theirs: its first moving sample's, and its last's once
        a later sample has the block stopped.  Until then the latest sample may be the last (the
        block stopping within its interval reads as a stroke's end does, tens of kN off the steady
        load): the pull is judged as it stood a sample before, whose samples all have a moving one
        after them (:meth:`StrokeEnds.begun`), which delays an alarm by one log interval.  Weight
        lost while pulling (a parted string, a fish dropped) stays lost: on a pull a slack-off is
        judged over stretches of at least 3 m of travel, not on a sample's dip as the block jerks;
        on a lowering stroke a set-down may be short, and is judged as a finished stroke's is.  The
        short stretches that reach into the stroke's first 3 m (its break-over) are left to the
        finished stroke: the band's offset they are judged against is what the stroke's other
        samples give, and those to come can move it (F-9_tubing's pull 7: its first four samples
        stand 1.08 flag limits up on the offset of its first 25 samples, 0.97 on that of all 41)."""
        shifted = applied(trip, fitted.as_dict())
        ends = self.forecaster.model.ends
        if pull.end == trip.log.time_s.size - 1:   # still moving: its latest sample may be its last
            pull, ends = replace(pull, end=pull.end - 1, steady=pull.steady[pull.steady < pull.end]), ends.begun()
        if pull.steady.size == 0:
            return []
        compared = compare_pull(shifted, pull, slips, ends=ends)
        if compared.measured_steady.size == 0:
            return []
        predicted, sigma = expected_pull(trip, fitted, pull.bit_depth_start_m, 0.5 * pull.length_m,
                                         pull.speed_m_per_s, stroke_missing(trip, pull))
        window = window_samples(trip, pull)
        earlier = self.forecaster.continued_samples + [f.compared for f in self.forecaster.forecasts]   # as forecast
        scatter = stretch_scatter(earlier, window, self.forecaster.scatter_prior)
        judged_predicted = compared.predicted_steady + steady_offset(earlier, pull.direction)
        self.live_pull = {"pull": pull.number, "indices": compared.steady.tolist(),
                          "predicted_kN": [v / 1e3 for v in compared.predicted_steady.tolist()],
                          "band_kN": trip.band_sigma * sigma / 1e3, "expected_kN": predicted / 1e3}
        judged = [("slack_off", "set-down", -1.0, 1.0, SHORTEST_STRETCH)] if pull.lowering else \
            [("overpull", "overpull", 1.0, 1.0, SHORTEST_STRETCH),
             ("slack_off", "weight lost", -1.0, SLACK_OFF_MULTIPLE, window)]
        events = []
        for alarm, kind, sign, multiple, shortest in judged:
            key = f"{alarm}-{pull.number}"
            if key in self.raised:
                continue
            excess, limit = overpull_statistic(sign * compared.measured_steady, sign * judged_predicted,
                                               window, sigma, scatter, shortest)
            limit *= multiple
            if excess > limit:
                where = int(compared.steady[-1])
                depth = float(bit_depths_along(trip, pull, np.array([where]))[0])
                events.append(self._alarm(alarm, key, self._moment(where),
                                          f"{kind} on {_stroke_words(pull)} at {depth:.1f} m: {excess / 1e3:.1f} kN "
                                          f"{'over' if sign > 0 else 'under'} the forecast band (limit "
                                          f"{limit / 1e3:.1f} kN)",
                                          {"pull": pull.number, "size_kN": _kn(sign * excess), "bit_depth_m": depth}))
        return events

    def _next(self, trip: Trip, fitted: Fit) -> None:
        """The next pull's expected load from the present bit depth, and the broomstick's curves."""
        bit = trip.log.channels["bit_depth"]
        finite = np.flatnonzero(np.isfinite(bit))
        depth = float(bit[finite[-1]]) if finite.size else math.nan
        self.next_pull = None
        if not self.pulls:
            return
        last = self.pulls[-1]
        if depth > trip.lower_sections_m:   # else no bit depth, or the string's lower sections not all in the hole
            missing = float(read_missing(trip, finite[-1:], last.direction)[0])   # as the string stands now
            predicted, sigma = expected_pull(trip, fitted, depth, 0.5 * last.length_m, last.speed_m_per_s, missing)
            self.next_pull = {"bit_depth_m": depth, "predicted_kN": predicted / 1e3,
                              "band_kN": trip.band_sigma * sigma / 1e3,
                              "fitted": fitted.as_dict(), "standard_errors": fitted.standard_errors(),
                              "pulls_fitted": fitted.pulls_used}
        if self.curves is None or self.curves["pulls"] != len(self.pulls):
            self.curves = self._friction_curves(trip, fitted, last)

    def _friction_curves(self, trip: Trip, fitted: Fit, last: Pull) -> dict:
        """Steady loads (kN) along the trip's bit depths for a few friction factors and the fitted
        ones, pulling and lowering: the broomstick's curves, both branches."""
        deepest = float(np.nanmax(trip.log.channels["bit_depth"]))
        # three strokes above the shallowest so far, but not where the top section would be shorter
        # than a joint beyond the strokes': the model's string ends at the lower sections' top (a
        # string run in over a tubing longer than three strokes crossed it)
        started = min(p.bit_depth_start_m for p in self.pulls)
        shallowest = min(max(started - 3.0 * last.length_m, trip.lower_sections_m + trip.top_joint_m), started)
        depths = np.linspace(deepest, shallowest, CURVE_POINTS)
        speed, travel = float(np.median([p.speed_m_per_s for p in self.pulls])), 0.5 * last.length_m
        factors = [name for name in fitted.names if name in FRICTION_FACTORS] or ["cased_hole"]
        curves = {}
        chosen = [(f"friction {value:g}", {**fitted.as_dict(), **dict.fromkeys(factors, value)})
                  for value in FRICTION_CURVES] + [("fitted", fitted.as_dict())]
        for sign, branch in ((1, ""), (-1, ", lowering")):
            for name, values in chosen:
                shifted = applied(trip, values)
                curves[name + branch] = [steady_pulling_load(shifted, d, sign * travel, sign * speed) / 1e3
                                         for d in depths]
        return {"pulls": len(self.pulls), "depths_m": depths.tolist(), "curves": curves}

    def _sensors(self, log) -> list[Event]:
        """Dropouts and frozen channels in the rows read since the last look, row by row."""
        events = []
        hanging = hanging_samples(replace(self.trip, log=log))[1] if self.trip is not None else None
        block = log.channels["block_position"]
        for index in range(self._checked, len(self.live)):
            for channel in ("hook_load", "block_position", "bit_depth"):
                alarm = f"dropout:{channel}"
                if np.isnan(log.channels[channel][index]):
                    self._missing[channel] += 1
                    if self._missing[channel] == DROPOUT_ROWS and alarm not in self.active:
                        first = self._moment(index - DROPOUT_ROWS + 1)
                        events.append(self._alarm(alarm, f"dropout-{channel}-{first}", first,
                                                  f"sensor dropout: {channel} missing in {DROPOUT_ROWS} rows in a row "
                                                  f"(since {first})", {"channel": channel}))
                else:
                    self._missing[channel] = 0
                    if alarm in self.active:
                        events.append(self._clear(alarm, f"{channel} is read again", index))
            depth = log.channels["bit_depth"][index]
            if (depth < 0.0 or depth > self.reach_m) and "range:bit_depth" not in self.active:
                at = self._moment(index)
                events.append(self._alarm("range:bit_depth", f"range-bit_depth-{at}", at,
                                          f"bit depth reads {depth:g} m at {at}, beyond the well (0 to "
                                          f"{self.reach_m:g} m MD, where its trajectory and geometry end): read as "
                                          "missing", {"channel": "bit_depth", "value_m": float(depth)}))
            elif 0.0 <= depth <= self.reach_m and "range:bit_depth" in self.active:
                events.append(self._clear("range:bit_depth", "the bit depth lies within the well again", index))
            if hanging is None:
                continue
            for channel in ("hook_load", "bit_depth"):
                alarm = f"frozen:{channel}"
                values = log.channels[channel]
                same = index > 0 and values[index] == values[index - 1] and hanging[index]
                run = self._frozen[channel] = self._frozen[channel] + 1 if same else 1
                if not same and alarm in self.active:
                    events.append(self._clear(alarm, f"{channel} changes again", index))
                if run >= FROZEN_ROWS and alarm not in self.active:
                    span = block[index - run + 1:index + 1]
                    moved = float(np.nanmax(span) - np.nanmin(span)) if np.isfinite(span).any() else 0.0
                    if moved > FROZEN_BLOCK_M:
                        first = self._moment(index - run + 1)
                        events.append(self._alarm(alarm, f"frozen-{channel}-{first}", first,
                                                  f"frozen channel: {channel} reads {values[index]:g} in {run} rows "
                                                  f"while the block moved {moved:.1f} m with the string on the hook",
                                                  {"channel": channel}))
        self._checked = len(self.live)
        return events

    # ----------------------------------------------------------------- what the page shows
    def snapshot(self) -> dict:
        """What the page shows, JSON-ready (kN, m, UTC times)."""
        view = {"trip": self.trip_path.stem, "status": self.status, "settings": self.settings,
                "setup": [readable_setting(item) for item in self.settings or []],
                "pulls": [], "trace": None, "next_pull": self.next_pull, "curves": self.curves,
                "live_pull": None, "moves": [], "friction": self.friction(),
                "factors": fitted_factors(self.next_pull["fitted"], self.next_pull["standard_errors"])
                if self.next_pull else []}
        if not len(self.live):
            return view
        log = self._time_log()
        if self.forecaster is not None:
            for f in self.forecaster.forecasts:
                view["pulls"].append({"pull": f.pull.number, "bit_depth_m": f.pull.bit_depth_start_m,
                                      "predicted_kN": f.predicted_N / 1e3, "band_kN": f.band_N / 1e3,
                                      "measured_kN": f.measured_N / 1e3, "flagged": f.flagged})
        recent = np.flatnonzero(log.time_s >= log.time_s[-1] - TRACE_S)
        first = int(recent[0])
        predicted = np.full(recent.size, np.nan)
        for f in self.forecaster.forecasts[-8:] if self.forecaster else []:
            at = f.compared.steady - first
            inside = at >= 0
            predicted[at[inside]] = f.compared.predicted_steady[inside]
        if self.live_pull:
            at = np.array(self.live_pull["indices"], dtype=int) - first
            inside = at >= 0
            predicted[at[inside]] = np.array(self.live_pull["predicted_kN"])[inside] * 1e3
        view["trace"] = {
            "start_utc": log.start.isoformat(), "time_s": log.time_s[recent].tolist(),
            "hook_load_kN": _finite(log.channels["hook_load"][recent] / 1e3),
            "bit_depth_m": _finite(log.channels["bit_depth"][recent]),
            "predicted_kN": _finite(predicted / 1e3)}
        if self.trip is not None:
            view["moves"] = trace_moves(replace(self.trip, log=log), self.found, self.left_out, first)
        if self.live_pull:
            view["live_pull"] = {key: self.live_pull[key] for key in ("pull", "band_kN", "expected_kN")}
        return view


_JUDGED_FOR = {False: "overpull", True: "slack_off"}   # a complete stroke's flag: a pull's overpull, a lowering
                                                      # stroke's set-down (the offline flag, forecast.forecast_pull)
LOST_WORDS = f"stretch of at least {OVERPULL_LENGTH_M:g} m of travel"   # what weight lost while pulling is judged over


def ended_strokes(trip: Trip, found: list[Pull]) -> list[Pull]:
    """The strokes of ``found`` (:func:`all_pulls` of a growing log) that have ended: the string
    set in the slips after it, or the block turned on the hook into another stroke that begins
    before the log's last two samples (whose block speed the next row may still change).  A
    stroke whose string hangs still on the hook after it may yet go on."""
    hanging = hanging_samples(trip)[1]
    edge = trip.log.time_s.size - 2
    return [pull for pull in found if not hanging[pull.end + 1:].all()
            or any(pull.end < other.start < edge for other in found)]


def _weight_lost(trip: Trip, forecast: PullForecast) -> tuple[float, float]:
    """How far (N) a complete pull's lowest stretch of at least 3 m of travel stands under its
    forecast, and the weight-lost limit (N): SLACK_OFF_MULTIPLE flag limits."""
    window = window_samples(trip, forecast.pull)
    under, limit = overpull_statistic(-forecast.compared.measured_steady, -forecast.judged_predicted_N,
                                      window, forecast.sigma_N, forecast.scatter_N, window)
    return under, SLACK_OFF_MULTIPLE * limit


def _stroke_words(pull: Pull) -> str:
    return f"{'lowering stroke' if pull.lowering else 'pull'} {pull.number}"


def _flag_words(forecast: PullForecast) -> tuple[str, str]:
    """The name of what a complete stroke's flag judges and the words of where its statistic stands."""
    if forecast.pull.lowering:
        return "set-down", (f"its lowest {STRETCH_WORDS} stands {forecast.overpull_N / 1e3:.1f} kN under the "
                            "forecast")
    return "overpull", f"its highest {STRETCH_WORDS} stands {forecast.overpull_N / 1e3:.1f} kN over the forecast"


def _prefix(log, rows: int):
    """The first ``rows`` rows of a TimeLog."""
    return replace(log, time_s=log.time_s[:rows], channels={name: values[:rows] for name, values in log.channels.items()})


def _finite(values: np.ndarray) -> list:
    return [float(v) if math.isfinite(v) else None for v in values]
