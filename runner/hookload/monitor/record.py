"""What the monitor writes as it goes, so that nothing is lost when the page is closed: every
event a line of ``events.jsonl`` (appended and flushed to disk as it happens), the pulls table
``pulls.csv`` (the columns of ``hookload forecast``'s ``forecast.csv``) and ``monitor.json`` (the
trip, the log and the set-up it was followed with).  A monitor started again on the same
folder takes the set-up from ``monitor.json`` and writes no event twice (events are known by
their ``id``).  When the outputs cannot be written (a full disk) the events are held in memory
and written when they can be; :attr:`Record.problem` says why meanwhile."""
from __future__ import annotations

import datetime
import json
import os
import time
from collections import deque
from pathlib import Path

from ..atomic import write_json
from ..field.forecast_outputs import forecast_columns
from ..field.outputs import _write_csv
from .live import Event, Monitor

EVENTS, PULLS, STATE = "events.jsonl", "pulls.csv", "monitor.json"
CUT = EVENTS + ".cut"   # where a last line of events.jsonl cut short by a crash is set aside
SHOWN_EVENTS = 200   # events the page lists


def _utc(wall: float) -> str:
    return datetime.datetime.fromtimestamp(wall, datetime.timezone.utc).isoformat(timespec="seconds")


class RecordError(ValueError):
    """An output folder the monitor cannot use (it holds another trip's monitor)."""


class Record:
    """The monitor's output folder ``out`` (see the module description)."""

    def __init__(self, out: Path, trip_path: Path):
        self.out = Path(out)
        self.trip = str(Path(trip_path).resolve())
        self.seen: set[str] = set()
        self.recent: deque = deque(maxlen=SHOWN_EVENTS)
        self.pending: list[str] = []
        self.problem: str | None = None
        self.settings: list[str] | None = None
        self._pulls_written: tuple | None = None
        self._state_written: dict | None = None
        self._failed: tuple | None = None
        state = self.out / STATE
        if state.is_file():
            try:
                saved = json.loads(state.read_text(encoding="utf-8"))
            except (OSError, ValueError) as error:
                raise RecordError(f"{state}: cannot be read as the monitor's state ({error}); accepted: a folder "
                                  "a monitor wrote, or an empty one") from None
            if not isinstance(saved, dict) or saved.get("trip") != self.trip:
                raise RecordError(f"{self.out}: holds the monitor of another trip "
                                  f"({saved.get('trip') if isinstance(saved, dict) else '?'}); accepted: an empty "
                                  f"folder or one of {self.trip}")
            settings = saved.get("settings")
            self.settings = settings if isinstance(settings, list) and all(isinstance(s, str) for s in settings) \
                else None
        self._cut: tuple[int, bytes] | None = None
        events = self.out / EVENTS
        if events.is_file():
            data = events.read_bytes()
            whole = data.rfind(b"\n") + 1
            if whole < len(data):   # a last line cut short by a crash: set aside at the first flush
                self._cut = (whole, data[whole:])
            for line in data[:whole].decode("utf-8", errors="replace").splitlines():
                try:
                    event = json.loads(line)
                except ValueError:
                    continue
                if isinstance(event, dict) and isinstance(event.get("id"), str):
                    self.seen.add(event["id"])
                    self.recent.append(event)

    @property
    def resumed(self) -> bool:
        return bool(self.seen)

    def add(self, events: list[Event], wall: float | None = None) -> list[dict]:
        """The events not written before, queued to be written; returns them."""
        wall = time.time() if wall is None else wall
        new = []
        for event in events:
            if event.id in self.seen:
                continue
            self.seen.add(event.id)
            self.pending.append(self._line(event, wall))
            new.append(self.recent[-1])
        return new

    def _append(self, text: str) -> None:
        """Append whole lines to events.jsonl, or nothing: a write cut short is taken back."""
        data = memoryview(text.encode("utf-8"))
        handle = os.open(self.out / EVENTS, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            size = os.fstat(handle).st_size
            try:
                while data:
                    data = data[os.write(handle, data):]
                os.fsync(handle)
            except OSError:
                try:
                    os.ftruncate(handle, size)
                except OSError:
                    pass
                raise
        finally:
            os.close(handle)

    def _set_aside_cut_line(self, monitor: Monitor) -> None:
        """A last line of events.jsonl cut short (a crash): moved to events.jsonl.cut, said in a note,
        so that the next event starts a line of its own."""
        whole, tail = self._cut
        with open(self.out / CUT, "ab") as handle:
            handle.write(tail + b"\n")
            handle.flush()
            os.fsync(handle.fileno())
        os.truncate(self.out / EVENTS, whole)
        self._cut = None
        note = Event("note", f"cut-{whole}-{len(tail)}", monitor.latest_moment(),
                     f"{EVENTS}: its last line was cut short ({len(tail)} bytes, a crash or a full disk); set aside "
                     f"in {CUT}", {})
        if note.id not in self.seen:
            self.seen.add(note.id)
            self.pending.insert(0, self._line(note, time.time()))

    def _line(self, event: Event, wall: float) -> str:
        entry = event.as_dict(wall)
        self.recent.append(entry)
        return json.dumps(entry, default=str, allow_nan=False) + "\n"

    def flush(self, monitor: Monitor) -> None:
        """Write what is queued, the pulls table if it grew and the state; on failure keep it."""
        try:
            self.out.mkdir(parents=True, exist_ok=True)
            if self._cut is not None:
                self._set_aside_cut_line(monitor)
            text, resumed = "".join(self.pending), None
            if self._failed is not None:   # a note of the outage, kept only once written: "to" is when it ended
                since, why = self._failed
                now = time.time()
                resumed = Event("note", f"outputs-{since:.3f}", monitor.latest_moment(),
                                f"{why.split(';')[0]} from {_utc(since)} to {_utc(now)}; the "
                                f"{len(self.pending)} event(s) held meanwhile are written now", {}).as_dict(now)
                text += json.dumps(resumed, default=str, allow_nan=False) + "\n"
            if text:
                self._append(text)
                self.pending = []
            if resumed is not None:
                self.seen.add(resumed["id"])
                self.recent.append(resumed)
            forecasts = monitor.forecaster.forecasts if monitor.forecaster else []
            if (len(forecasts), monitor.settings) != self._pulls_written:
                _write_csv(self.out / PULLS, forecast_columns(forecasts))
                self._pulls_written = (len(forecasts), monitor.settings)
            state = {"trip": self.trip, "log": str(monitor.log_path.resolve()), "settings": monitor.settings,
                     "pulls": len(forecasts), "rows_read": monitor.rows_read}
            if state != self._state_written:
                write_json(self.out / STATE, state)
                self._state_written = state
            self.problem = self._failed = None
        except OSError as error:
            self.problem = (f"the outputs in {self.out} cannot be written ({error.strerror or error}); "
                            f"{len(self.pending)} event(s) held until they can")
            if self._failed is None:
                self._failed = (time.time(), self.problem)
