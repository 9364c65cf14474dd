"""A real log with a restriction's load signature added, as the monitor reads it: F-9's tubing
trip with a ledge injected (`hookload.field.diagnosis_injections`), or a trip whose friction rises
from a pull on, written as the log file the trip names would be."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from hookload.field import diagnosis_injections as injections
from hookload.monitor.feed import Feed

ROOT = Path(__file__).resolve().parents[1]
F9_TUBING_LOG = ROOT / "data" / "volve" / "F-9" / "F-9_tripout_20160929T1115.csv"
LEDGE = injections.Restriction("ledge", 100e3, 2, 271.16)


def log_with(trip, forecasts, restriction, path: Path, scratch: Path) -> Path:
    """``path``: the trip's log with ``restriction``'s signature (None: the log as it is) added
    to the hook load of the samples it covers; ``scratch`` a folder for the feed's own file."""
    added = injections.signature(trip, forecasts, restriction) if restriction is not None else {}
    return log_added(trip, forecasts, added, path, scratch)


def log_with_friction_rise(data, forecasts, start: int, rise: float, source: Path, path: Path, scratch: Path) -> Path:
    """``path``: the trip's log ``source`` with the load a friction factor risen by ``rise`` (a
    fraction of the file's, as a step) adds to every pull from position ``start`` on, over its
    moving samples."""
    from hookload.field.calibration import current_value
    from hookload.field.friction_trend import friction_rise, trend_parameter

    value = current_value(data.trip, trend_parameter(data))
    lifts = friction_rise(data, start, rise, 1, value)
    added = {index: np.full(forecasts[index].compared.moving.size, lift) for index, lift in lifts.items()}
    return log_added(data.trip, forecasts, added, path, scratch, source)


def log_added(trip, forecasts, added: dict, path: Path, scratch: Path, source: Path = F9_TUBING_LOG) -> Path:
    """``path``: the trip's log ``source`` with ``added`` (N, forecast position -> array over its
    moving samples) added to the hook load."""
    feed = Feed(source, scratch / "unused.csv", 1.0)
    offsets = np.array(feed.offsets_s())
    first = (trip.log.start - feed.moments[0]).total_seconds()
    rows = {}
    for index, delta in added.items():
        for sample, value in zip(forecasts[index].compared.moving, delta):
            if value:
                rows[int(np.argmin(np.abs(offsets - (first + trip.log.time_s[sample]))))] = float(value) / 1e3
    feed.add_to_hook_load(rows)
    path.write_text(feed.header + "".join(feed.rows))
    return path
