"""A recorded trip played back as if it were arriving: the rows of a CSV log written one by one
into a growing file, ``speed`` times faster than they were recorded (``hookload monitor
--replay-speed``; the tests feed the monitor with it)."""
from __future__ import annotations

import csv
import datetime
import io
import threading
import time
from pathlib import Path

import numpy as np

from ..field.logs import TIME_COLUMN
from ..field.sources import FieldDataError, file_format, read_text


class FeedError(ValueError):
    """A recorded log that cannot be played back; the message names the file and what is accepted."""


class Feed:
    """The recorded CSV log ``source`` written row by row to ``target`` at ``speed`` times its
    own pace (the first row at once).  ``written[i]`` is the wall time row i was written."""

    def __init__(self, source: Path, target: Path, speed: float):
        if not (speed > 0 and np.isfinite(speed)):
            raise FeedError(f"--replay-speed {speed}: accepted: a finite number > 0 (e.g. 60 for a minute a second)")
        try:
            if file_format(Path(source)) != "csv":
                raise FeedError(f"{source}: a replay plays back the project's CSV logs; accepted: a CSV log with a "
                                f"{TIME_COLUMN!r} column")
            lines = read_text(Path(source)).splitlines(keepends=True)
        except FieldDataError as error:
            raise FeedError(str(error)) from None
        if not lines:
            raise FeedError(f"{source}: the file is empty; accepted: a CSV log with a header row")
        self.header, self.rows = lines[0], [line if line.endswith("\n") else line + "\n" for line in lines[1:]
                                            if line.strip()]
        names = next(csv.reader([self.header]))
        names = [name.strip() for name in names]
        if TIME_COLUMN not in names:
            raise FeedError(f"{source}: has no column {TIME_COLUMN!r}; accepted: a CSV log with one")
        self.time_column = names.index(TIME_COLUMN)
        self.load_column = next((i for i, name in enumerate(names) if name.startswith("hook_load")), None)
        self.moments = []
        for number, row in enumerate(self.rows, start=2):
            cells = next(csv.reader([row]))
            try:
                moment = datetime.datetime.fromisoformat(cells[self.time_column].strip().replace("Z", "+00:00"))
            except (ValueError, IndexError):
                raise FeedError(f"{source}: line {number}: no ISO 8601 time in column {TIME_COLUMN!r}") from None
            self.moments.append(moment)
        self.source, self.target, self.speed = Path(source), Path(target), float(speed)
        self.written: list[float] = []
        self.stop = threading.Event()
        self.done = threading.Event()

    def add_to_hook_load(self, extra_kN: dict[int, float]) -> None:
        """Add ``extra_kN`` (row index -> kN, a synthetic overpull) to the hook load of those rows."""
        for index, kn in extra_kN.items():
            cells = next(csv.reader([self.rows[index]]))
            cells[self.load_column] = repr(float(cells[self.load_column]) + kn)
            out = io.StringIO()
            csv.writer(out, lineterminator="\n").writerow(cells)
            self.rows[index] = out.getvalue()

    def offsets_s(self) -> list[float]:
        """Seconds of log time of every row after the first."""
        return [(moment - self.moments[0]).total_seconds() for moment in self.moments]

    def run(self) -> None:
        """Write the rows at their time (returns when all are written or :attr:`stop` is set)."""
        self.target.parent.mkdir(parents=True, exist_ok=True)
        offsets = self.offsets_s()
        with self.target.open("w", encoding="utf-8") as handle:
            handle.write(self.header)
            handle.flush()
            begun = time.time()
            for row, offset in zip(self.rows, offsets):
                wait = begun + offset / self.speed - time.time()
                if wait > 0 and self.stop.wait(wait):
                    break
                handle.write(row)
                handle.flush()
                self.written.append(time.time())
        self.done.set()

    def start(self) -> threading.Thread:
        thread = threading.Thread(target=self.run, name="replay", daemon=True)
        thread.start()
        return thread
