"""A rig's time log as it grows: a CSV file that is appended to, or a folder into which WITSML
1.4.1.1 ``<logs>`` chunks arrive, read a little at a time into one :class:`LiveLog`.

Rows are read with the trip tools' own readers (:func:`hookload.field.logs.read_time_log`), so
a row has the same numbers live as in the finished file.  What a live log does to a reader is
said, not raised: a half-written last line waits for its end, a row not after the last one read
(late, or sent twice) is left out, a file truncated or rewritten is read again from its start, a
row or chunk that does not read is left out with the reason, and a gap of minutes is noted.
"""
from __future__ import annotations

import datetime
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..field.logs import REQUIRED, TimeLog, read_time_log
from ..field.sources import FieldDataError

GAP_NOTE_S = 120.0            # s of log time without a row that is reported as a gap
CHUNK_SETTLE_S = 2.0          # s a chunk that does not read is given to be finished being written
MAX_READ_BYTES = 16 * 2 ** 20  # bytes of a growing CSV read at one look (the rest at the next)


@dataclass
class Arrived:
    """What one look at a growing log brought: rows (a TimeLog of them, or None) and notes."""

    rows: list[TimeLog] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def _us(span: datetime.timedelta) -> int:
    return span // datetime.timedelta(microseconds=1)


class LiveLog:
    """The rows of a growing log so far, in the units of :data:`CHANNEL_UNITS`, strictly
    increasing in time; rows outside the trip's ``log.start``/``log.end`` are left out."""

    def __init__(self, source: str, start: datetime.datetime | None = None, end: datetime.datetime | None = None):
        self.source = source
        self.start, self.end = start, end
        self.origin: datetime.datetime | None = None
        self._us: list[np.ndarray] = []
        self._channels: dict[str, list[np.ndarray]] = {}
        self._rows = 0
        self.last_us: int | None = None
        self.mnemonics: dict[str, str] = {}
        self._cache: TimeLog | None = None

    def __len__(self) -> int:
        return self._rows

    def add(self, rows: TimeLog) -> list[str]:
        """Append ``rows``; returns notes on rows left out and on gaps."""
        notes = []
        moments = [rows.start + datetime.timedelta(microseconds=round(t * 1e6)) for t in rows.time_s]
        keep = np.array([(self.start is None or m >= self.start) and (self.end is None or m <= self.end)
                         for m in moments], dtype=bool)
        if not keep.any():
            return notes
        if self.origin is None:
            self.origin = moments[int(np.flatnonzero(keep)[0])]
            self.mnemonics = dict(rows.mnemonics)
        elapsed = np.array([_us(m - self.origin) for m in moments], dtype=np.int64)
        taken = []
        last = self.last_us
        for index in np.flatnonzero(keep):
            if last is not None and elapsed[index] <= last:
                continue
            if last is not None and (elapsed[index] - last) / 1e6 >= GAP_NOTE_S:
                notes.append(f"gap in the log: no row for {(elapsed[index] - last) / 60e6:.1f} min before "
                             f"{moments[index].isoformat()}")
            taken.append(index)
            last = int(elapsed[index])
        late = int(keep.sum()) - len(taken)
        if late:
            notes.append(f"{late} row(s) not after the last row read (late, or sent twice) left out")
        if not taken:
            return notes
        taken = np.array(taken)
        self._us.append(elapsed[taken])
        names = set(self._channels) | set(rows.channels)
        for name in names:
            values = rows.channels[name][taken] if name in rows.channels else np.full(taken.size, np.nan)
            if name not in self._channels:
                self._channels[name] = [np.full(self._rows, np.nan)] if self._rows else []
            self._channels[name].append(np.asarray(values, dtype=float))
        self._rows += taken.size
        self.last_us = last
        self._cache = None
        return notes

    def time_log(self) -> TimeLog:
        """The rows so far as a TimeLog (seconds since the first row, read-only arrays)."""
        if self._cache is None:
            elapsed = np.concatenate(self._us)
            self._us = [elapsed]
            time_s = elapsed / 1e6
            time_s.setflags(write=False)
            channels = {}
            for name, parts in self._channels.items():
                values = np.concatenate(parts)
                self._channels[name] = [values]
                view = values.view()
                view.setflags(write=False)
                channels[name] = view
            self._cache = TimeLog(self.source, self.origin, time_s, channels, dict(self.mnemonics))
        return self._cache

    def seconds_of(self, moment: datetime.datetime) -> float:
        return (moment - self.origin).total_seconds()


class CsvFollower:
    """A CSV log that is appended to: the complete lines added since the last look."""

    def __init__(self, path: Path, mnemonics=None):
        self.path = Path(path)
        self.mnemonics = mnemonics
        self.offset = 0
        self.header: bytes | None = None
        self.partial = b""
        self.lines = 0   # complete lines read, the header's included

    def _restart(self, why: str) -> str:
        self.offset, self.header, self.partial, self.lines = 0, None, b"", 0
        return f"{self.path.name} {why}: read again from its start (rows already read are kept)"

    def look(self) -> Arrived:
        arrived = Arrived()
        try:
            size = self.path.stat().st_size
            if not self.path.is_file():
                arrived.notes.append(f"{self.path.name} is not a regular file; waiting for the log file")
                return arrived
            with self.path.open("rb") as handle:
                if self.header is not None:
                    head = handle.read(len(self.header))
                    if size < self.offset:
                        arrived.notes.append(self._restart("was truncated"))
                    elif head != self.header:
                        arrived.notes.append(self._restart("was rewritten"))
                handle.seek(self.offset)
                data = handle.read(MAX_READ_BYTES)
        except FileNotFoundError:
            return arrived
        except OSError as error:
            arrived.notes.append(f"{self.path.name} cannot be read ({error.strerror or error}); trying again")
            return arrived
        data = self.partial + data
        self.offset += len(data) - len(self.partial)
        end = data.rfind(b"\n")
        if end < 0:
            self.partial = data
            return arrived
        complete, self.partial = data[:end + 1], data[end + 1:]
        lines = complete.split(b"\n")[:-1]
        first = self.lines + 1
        self.lines += len(lines)
        if self.header is None:
            self.header, lines, first = lines[0] + b"\n", lines[1:], first + 1
        body = [(number, line + b"\n") for number, line in enumerate(lines, start=first) if line.strip()]
        if body:
            self._parse(body, arrived)
        return arrived

    def _read(self, lines: list[bytes]) -> TimeLog:
        text = (self.header + b"".join(lines)).decode("utf-8-sig")
        return read_time_log(self.path, self.mnemonics, required=(), text=text)

    def _parse(self, lines: list[tuple[int, bytes]], arrived: Arrived) -> None:
        """Read the numbered ``lines``; a line that does not read is left out, the note names it."""
        try:
            arrived.rows.append(self._read([line for _, line in lines]))
            return
        except (FieldDataError, UnicodeDecodeError):
            pass
        bad = []
        for number, line in lines:
            try:
                arrived.rows.append(self._read([line]))
            except FieldDataError as error:
                bad.append(str(error).replace(" line 2", f" line {number}"))
            except UnicodeDecodeError:
                bad.append(f"{self.path.name}: line {number} is not UTF-8")
        if bad:
            more = f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""
            arrived.notes.append(f"{len(bad)} row(s) left out: {bad[0]}{more}")


class ChunkFollower:
    """A folder into which WITSML 1.4.1.1 ``<logs>`` chunk files arrive (``*.xml``), read in
    the order of their names; a chunk that does not read is retried while it changes."""

    def __init__(self, folder: Path, mnemonics=None):
        self.folder = Path(folder)
        self.mnemonics = mnemonics
        self.read: set[str] = set()
        self.failed: dict[str, tuple[int, int]] = {}

    def look(self) -> Arrived:
        arrived = Arrived()
        try:
            names = sorted(entry.name for entry in os.scandir(self.folder)
                           if entry.name.endswith(".xml") and entry.is_file())
        except OSError as error:
            arrived.notes.append(f"{self.folder.name} cannot be listed ({error.strerror or error}); trying again")
            return arrived
        for name in names:
            if name in self.read:
                continue
            path = self.folder / name
            try:
                status = path.stat()
            except OSError:
                continue
            stamp = (status.st_size, status.st_mtime_ns)
            if self.failed.get(name) == stamp:
                continue
            try:
                arrived.rows.append(read_time_log(path, self.mnemonics, required=()))
                self.read.add(name)
                self.failed.pop(name, None)
            except FieldDataError as error:
                settled = datetime.datetime.now().timestamp() - status.st_mtime >= CHUNK_SETTLE_S
                if settled:
                    self.failed[name] = stamp
                    arrived.notes.append(f"chunk {name} left out: {error}")
        return arrived


def follower(path: Path, mnemonics=None) -> CsvFollower | ChunkFollower:
    """The follower of ``path``: a folder of WITSML chunks, else a CSV file."""
    return ChunkFollower(path, mnemonics) if Path(path).is_dir() else CsvFollower(path, mnemonics)


def missing_channels(log: TimeLog) -> list[str]:
    """The required channels (:data:`REQUIRED`) the log's rows do not have."""
    return [channel for channel in REQUIRED if channel not in log.channels]
