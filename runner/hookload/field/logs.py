"""Time logs of a rig: the project's trip CSV or a WITSML 1.4.1.1 ``<logs>`` file, as channels in
SI units on seconds since the first row."""
from __future__ import annotations

import datetime
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

import numpy as np

from . import witsml
from .sources import NULL_VALUE, CsvTable, FieldDataError, file_format, to_numbers

# Channel -> its unit in a TimeLog. "rpm" is the string's rotation in revolutions per second.
CHANNEL_UNITS: dict[str, str] = {
    "hook_load": "N", "block_position": "m", "bit_depth": "m", "hole_depth": "m", "flow_in": "m3/s",
    "rpm": "c/s", "standpipe_pressure": "Pa", "rig_activity_code": "1",
}

# Channel -> the WITSML mnemonics or CSV columns (with or without their unit suffix) that hold
# it; the first one the file has is used.
DEFAULT_MNEMONICS: dict[str, tuple[str, ...]] = {
    "hook_load": ("HKLD", "HKLD_AVG", "hook_load"),
    "block_position": ("BLOCKCOMP", "block_position"),
    "bit_depth": ("BITDEP", "bit_depth"),
    "hole_depth": ("Depth", "hole_depth"),
    "flow_in": ("FLOWIN", "flow_in"),
    "rpm": ("SURF_RPM", "rpm"),
    "standpipe_pressure": ("PUMP", "standpipe_pressure"),
    "rig_activity_code": ("RigActivityCode", "rig_activity_code"),
}

REQUIRED: tuple[str, ...] = ("hook_load", "block_position", "bit_depth")

TIME_COLUMN = "datetime"


@dataclass(frozen=True, eq=False)
class TimeLog:
    """A time log: ``time_s`` in s since ``start`` (UTC, the first row), strictly increasing;
    ``channels`` in the units of :data:`CHANNEL_UNITS` (N, m, m3/s, rev/s, Pa, code), NaN where the
    log has no value; ``mnemonics`` the column or mnemonic each channel was read from. The arrays
    are read-only."""

    source: str
    start: datetime.datetime
    time_s: np.ndarray
    channels: dict[str, np.ndarray]
    mnemonics: dict[str, str] = field(default_factory=dict)


@dataclass
class _Table:
    """Rows of a log: their UTC times; per label (a mnemonic, or a column with and without its unit
    suffix) its unit, null value and cells for a range of rows."""

    source: str
    kind: str
    times: list[datetime.datetime]
    units: dict[str, str]
    names: dict[str, str]
    null_values: dict[str, float]
    cells: Callable[[str, int, int], list[str]]
    row_name: Callable[[int], str]


def _utc(text: str, where: Callable[[], str]) -> datetime.datetime:
    """An ISO 8601 date and time with a UTC offset (``Z`` or ``+hh:mm``), as UTC."""
    try:
        moment = datetime.datetime.fromisoformat(text.strip().replace("Z", "+00:00").replace("z", "+00:00"))
        moment = moment.astimezone(datetime.timezone.utc) if moment.tzinfo is not None else None
    except (ValueError, OverflowError):   # OverflowError: a time whose UTC falls outside years 1-9999
        moment = None
    if moment is None:
        raise FieldDataError(f"{where()}: time {text!r} is not an ISO 8601 date and time with a UTC "
                             f"offset; accepted: e.g. 2016-10-04T17:25:00Z or 2016-10-04T19:25:00+02:00")
    return moment


def _csv_table(path: Path, text: str | None = None) -> _Table:
    table = CsvTable(path, text)
    if TIME_COLUMN not in table.headers:
        raise FieldDataError(f"{table.source}: has no column {TIME_COLUMN!r}; accepted: a column "
                             f"{TIME_COLUMN!r} of UTC times beside the log's columns "
                             f"(the file has: {', '.join(table.headers)})")
    times = [_utc(text, lambda: f"{table.source}: column {TIME_COLUMN!r}, line {table.lines[row]}")
             for row, text in enumerate(table.columns[TIME_COLUMN])]
    labels = {label: header for label, (header, _) in table.labels.items() if header != TIME_COLUMN}
    units = {label: unit for label, (header, unit) in table.labels.items() if header != TIME_COLUMN}
    if "time_s" in table.headers:
        _check_elapsed(table, times)
    return _Table(
        source=table.source, kind="column", times=times, units=units, names=labels,
        null_values={label: NULL_VALUE for label in units},
        cells=lambda label, first, stop: table.columns[labels[label]][first:stop],
        row_name=lambda row: f"line {table.lines[row]}")


def _check_elapsed(table: CsvTable, times: list[datetime.datetime]) -> None:
    """A CSV's ``time_s`` column must agree with its ``datetime`` column (within 1 ms)."""
    elapsed = to_numbers(table.columns["time_s"], lambda row: f"{table.source}: column 'time_s', "
                         f"line {table.lines[row]}")
    for row, (seconds, moment) in enumerate(zip(elapsed, times)):
        expected = (moment - times[0]).total_seconds() + elapsed[0]
        if not abs(seconds - expected) <= 1e-3:
            raise FieldDataError(f"{table.source}: line {table.lines[row]}: time_s {seconds} does not agree "
                                 f"with datetime {moment.isoformat()} ({expected} s); accepted: time_s "
                                 f"the seconds since the first row's datetime")


def _witsml_table(path: Path) -> _Table:
    source = path.name
    log = witsml.only(witsml.parse(path, "logs"), "log", source)
    index_type = witsml.text(log, "indexType")
    if index_type != "date time":
        raise FieldDataError(f"{source}: <indexType> is {index_type!r}; accepted: 'date time' "
                             f"(a time log)")
    data = witsml.only(log, "logData", source)
    mnemonic_list = witsml.text(data, "mnemonicList")
    if mnemonic_list is None:
        raise FieldDataError(f"{source}: <logData> has no <mnemonicList>; accepted: WITSML 1.4.1.1 "
                             f"<logData> with <mnemonicList>, <unitList> and <data> rows")
    mnemonics = [mnemonic.strip() for mnemonic in mnemonic_list.split(",")]
    repeated = sorted({mnemonic for mnemonic in mnemonics if mnemonics.count(mnemonic) > 1})
    if repeated:
        raise FieldDataError(f"{source}: mnemonic {repeated[0]!r} appears more than once in <mnemonicList>; "
                             f"accepted: each mnemonic once")
    curves = {witsml.text(curve, "mnemonic"): curve for curve in witsml.children(log, "logCurveInfo")}
    unit_list = witsml.text(data, "unitList")
    declared = [unit.strip() for unit in unit_list.split(",")] if unit_list is not None else None
    if declared is not None and len(declared) != len(mnemonics):
        raise FieldDataError(f"{source}: <unitList> has {len(declared)} units for {len(mnemonics)} "
                             f"mnemonics; accepted: one unit per mnemonic")
    log_null = _null_value(witsml.text(log, "nullValue"), source, "<log>")
    units: dict[str, str] = {}
    null_values: dict[str, float] = {}
    for column, mnemonic in enumerate(mnemonics):
        curve = curves.get(mnemonic)
        curve_unit = witsml.text(curve, "unit") if curve is not None else None
        unit = declared[column] if declared is not None else curve_unit
        if declared is not None and curve_unit is not None and curve_unit != unit:
            raise FieldDataError(f"{source}: mnemonic {mnemonic!r} has unit {unit!r} in <unitList> but "
                                 f"{curve_unit!r} in its <logCurveInfo>; accepted: the same unit in both")
        units.setdefault(mnemonic, unit or "")
        curve_null = witsml.text(curve, "nullValue") if curve is not None else None
        null_values.setdefault(mnemonic, _null_value(curve_null, source, f"mnemonic {mnemonic!r}")
                               if curve_null is not None else log_null)
    index_curve = witsml.text(log, "indexCurve") or mnemonics[0]
    if index_curve not in mnemonics:
        raise FieldDataError(f"{source}: the index curve {index_curve!r} is not in <mnemonicList>; "
                             f"accepted: one of {', '.join(mnemonics)}")
    rows = [(element.text or "").split(",") for element in witsml.children(data, "data")]
    for number, row in enumerate(rows, start=1):
        if len(row) != len(mnemonics):
            raise FieldDataError(f"{source}: <data> row {number} has {len(row)} values for "
                                 f"{len(mnemonics)} mnemonics; accepted: one value per mnemonic")
    time_column = mnemonics.index(index_curve)
    times = [_utc(row[time_column], lambda: f"{source}: <data> row {number}")
             for number, row in enumerate(rows, start=1)]
    columns = {mnemonic: column for column, mnemonic in enumerate(mnemonics)}
    del units[index_curve]
    return _Table(
        source=source, kind="mnemonic", times=times, units=units,
        names={mnemonic: mnemonic for mnemonic in units}, null_values=null_values,
        cells=lambda label, first, stop: [row[columns[label]] for row in rows[first:stop]],
        row_name=lambda row: f"<data> row {row + 1}")


def _null_value(text: str | None, source: str, item: str) -> float:
    if text is None:
        return NULL_VALUE
    try:
        return float(text)
    except ValueError:
        raise FieldDataError(f"{source}: {item} has <nullValue> {text!r}; accepted: a number") from None


def _resolve(table: _Table, mnemonics: dict[str, tuple[str, ...]], needed: set[str]) -> dict[str, str]:
    """Channel -> label of the table that holds it; an error for a needed channel it lacks."""
    chosen = {}
    for channel, candidates in mnemonics.items():
        label = next((candidate for candidate in candidates if candidate in table.units), None)
        if label is not None:
            chosen[channel] = label
        elif channel in needed:
            listed = " or ".join(map(repr, candidates)) or table.kind
            raise FieldDataError(f"{table.source}: no {listed} for the channel {channel!r}; the file's "
                                 f"{table.kind}s: "
                                 f"{', '.join(dict.fromkeys(table.names.values()))}; accepted: a file with "
                                 f"one of those, or one of the file's {table.kind}s named for "
                                 f"{channel!r} in mnemonics")
    return chosen


def _channel_mnemonics(mnemonics: dict[str, str | tuple[str, ...]] | None, source: str,
                       required: tuple[str, ...]) -> dict[str, tuple[str, ...]]:
    wanted = dict(DEFAULT_MNEMONICS)
    for channel, names in (mnemonics or {}).items():
        wanted[channel] = (names,) if isinstance(names, str) else tuple(names)
    unknown = sorted(set(wanted).union(required) - set(CHANNEL_UNITS))
    if unknown:
        raise FieldDataError(f"{source}: channel {unknown[0]!r} is not known; accepted: "
                             f"{', '.join(CHANNEL_UNITS)}")
    return wanted


def _us(span: datetime.timedelta) -> int:
    return span // datetime.timedelta(microseconds=1)


def _utc_bound(moment: datetime.datetime | None, name: str) -> datetime.datetime | None:
    if moment is None:
        return None
    if moment.tzinfo is None:
        raise ValueError(f"{name} {moment.isoformat()} has no time zone; accepted: a UTC or offset "
                         f"date and time")
    return moment.astimezone(datetime.timezone.utc)


def _elapsed_us(table: _Table) -> np.ndarray:
    """Microseconds of every row since the first; an error names the first row not after the one
    before it."""
    elapsed = np.array([_us(moment - table.times[0]) for moment in table.times], dtype=np.int64)
    backwards = np.flatnonzero(np.diff(elapsed) <= 0)
    if backwards.size:
        row = int(backwards[0]) + 1
        raise FieldDataError(f"{table.source}: {table.row_name(row)}: time {table.times[row].isoformat()} is "
                             f"not after the row before ({table.times[row - 1].isoformat()}); accepted: "
                             f"strictly increasing times")
    return elapsed


def _rows(table: _Table, elapsed_us: np.ndarray, start: datetime.datetime | None,
          end: datetime.datetime | None) -> tuple[int, int]:
    """First and stop row of the window from ``start`` to ``end``, both included."""
    origin = table.times[0]
    first = 0 if start is None else int(np.searchsorted(elapsed_us, _us(start - origin), "left"))
    stop = len(elapsed_us) if end is None else int(np.searchsorted(elapsed_us, _us(end - origin), "right"))
    if first >= stop:
        asked = " and ".join(f"{name} {moment.isoformat()}" for name, moment in (("from", start), ("to", end))
                             if moment is not None)
        raise FieldDataError(f"{table.source}: no row {asked}; the log runs from "
                             f"{table.times[0].isoformat()} to {table.times[-1].isoformat()}")
    return first, stop


def read_time_log(path, mnemonics: dict[str, str | tuple[str, ...]] | None = None,
                  start: datetime.datetime | None = None, end: datetime.datetime | None = None,
                  required: tuple[str, ...] = REQUIRED, text: str | None = None) -> TimeLog:
    """The time log in ``path`` (the project's CSV or a WITSML ``<logs>`` file, told by content)
    between ``start`` and ``end`` (both included, timezone-aware). ``mnemonics`` overrides
    :data:`DEFAULT_MNEMONICS` per channel; the channels in ``required`` must be present and not
    all missing, those named in ``mnemonics`` present (an empty tuple leaves a channel out). A
    ``start`` or ``end`` without a time zone is a ValueError. ``text``: a CSV log's text already
    read (rows of a log that grows, with its header row), in place of the file's."""
    path = Path(path)
    start, end = _utc_bound(start, "start"), _utc_bound(end, "end")
    wanted = _channel_mnemonics(mnemonics, path.name, required)
    named = {channel for channel, names in (mnemonics or {}).items() if names}
    table = _csv_table(path, text) if text is not None else \
        _witsml_table(path) if file_format(path) == "xml" else _csv_table(path)
    chosen = _resolve(table, wanted, set(required) | named)
    if not table.times:
        raise FieldDataError(f"{table.source}: has no rows; accepted: a log with at least one row")
    elapsed_us = _elapsed_us(table)
    first, stop = _rows(table, elapsed_us, start, end)
    channels, used = {}, {}
    for channel, label in chosen.items():
        name = table.names[label]
        item = f"{table.kind} {name!r}"
        factor = witsml.factor_to(table.units[label], CHANNEL_UNITS[channel], table.source, item)
        values = to_numbers(table.cells(label, first, stop),
                            lambda row: f"{table.source}: {item}, {table.row_name(first + row)}",
                            table.null_values[label])
        with np.errstate(over="ignore"):   # a value beyond a float in SI units: refused below
            values *= factor
        overflow = np.flatnonzero(np.isinf(values))
        if overflow.size:
            raise FieldDataError(f"{table.source}: {item}, {table.row_name(first + int(overflow[0]))}: the value is "
                                 f"beyond the range of a float in {CHANNEL_UNITS[channel]}; accepted: a finite "
                                 f"number")
        if channel in required and np.isnan(values).all():
            raise FieldDataError(f"{table.source}: every value of {item} (required channel {channel!r}) "
                                 f"is missing in the rows read; accepted: at least one value")
        values.setflags(write=False)
        channels[channel] = values
        used[channel] = name
    time_s = (elapsed_us[first:stop] - elapsed_us[first]) / 1e6
    time_s.setflags(write=False)
    return TimeLog(source=table.source, start=table.times[first], time_s=time_s, channels=channels,
                   mnemonics=used)


def merge_logs(base: TimeLog, other: TimeLog, tolerance_s: float) -> TimeLog:
    """``base`` with the channels only ``other`` has, each value taken from the sample of ``other``
    nearest in time to a sample of ``base``, NaN where none lies within ``tolerance_s``: one time
    log of a trip from the several logs a rig delivers (the project's trip CSVs were made so)."""
    offset = (other.start - base.start).total_seconds()
    times = other.time_s + offset
    after = np.clip(np.searchsorted(times, base.time_s), 1, max(times.size - 1, 1))
    before = after - 1
    nearest = np.where(np.abs(times[after] - base.time_s) < np.abs(base.time_s - times[before]), after, before) \
        if times.size > 1 else np.zeros(base.time_s.size, dtype=int)
    close = np.abs(times[nearest] - base.time_s) <= tolerance_s
    channels, mnemonics = dict(base.channels), dict(base.mnemonics)
    for channel, values in other.channels.items():
        if channel in channels:
            continue
        matched = np.where(close, values[nearest], np.nan)
        matched.setflags(write=False)
        channels[channel] = matched
        mnemonics[channel] = f"{other.mnemonics.get(channel, channel)} of {other.source}"
    return replace(base, source=f"{base.source} + {other.source}", channels=channels, mnemonics=mnemonics)


def log_rows(log: TimeLog, keep: slice) -> TimeLog:
    """The samples ``keep`` (a slice of rows, at least one) of ``log``, its start moved to the
    first of them."""
    first = float(log.time_s[keep][0])
    time_s = log.time_s[keep] - first
    time_s.setflags(write=False)
    channels = {}
    for name, values in log.channels.items():
        part = values[keep].copy()
        part.setflags(write=False)
        channels[name] = part
    return replace(log, start=log.start + datetime.timedelta(seconds=first), time_s=time_s, channels=channels)


def append_window(first: TimeLog, later: TimeLog) -> TimeLog:
    """One log of a trip recorded in several time windows: ``later``'s samples after ``first``'s,
    on seconds since ``first``'s start, with one sample of no values between them (so that no run
    of samples, a pull or an in-slips period, reaches across the gap).  Channels that only one
    of them has are NaN in the other's samples.  Raises FieldDataError if ``later`` does not
    start after ``first`` ends."""
    offset = (later.start - first.start).total_seconds()
    if offset <= first.time_s[-1]:
        raise FieldDataError(f"{later.source} starts at {later.start.isoformat()}, before the window before it "
                             f"ends ({first.source}); accepted: windows in time order, none overlapping")
    gap = 0.5 * (first.time_s[-1] + offset)
    time_s = np.concatenate([first.time_s, [gap], later.time_s + offset])
    time_s.setflags(write=False)
    channels, mnemonics = {}, dict(first.mnemonics)
    for channel in [*first.channels, *(name for name in later.channels if name not in first.channels)]:
        parts = [first.channels.get(channel, np.full(first.time_s.size, np.nan)), [np.nan],
                 later.channels.get(channel, np.full(later.time_s.size, np.nan))]
        values = np.concatenate(parts)
        values.setflags(write=False)
        channels[channel] = values
        mnemonics.setdefault(channel, later.mnemonics.get(channel, channel))
    return replace(first, source=f"{first.source} + {later.source}", time_s=time_s, channels=channels,
                   mnemonics=mnemonics)
