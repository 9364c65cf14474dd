"""The moves on the hook that are no pull, as the monitor names them: F-4's string taken out of
the slips and set back three times without a pull (the 1355 kN pick-up at 22:45 among them),
the same three whether the log arrives whole or a few rows at a time (a pick-up that turns into
a pull, seen before the pull is, is not one)."""
from __future__ import annotations

from pathlib import Path

from hookload.monitor.feed import Feed
from hookload.monitor.live import Monitor

ROOT = Path(__file__).resolve().parents[1]
F4 = ROOT / "scenarios" / "trips" / "F-4.toml"
F4_LOG = ROOT / "data" / "volve" / "F-4" / "F-4_tripout_20161004T1725.csv"


def _noted(monitor: Monitor, grow) -> list:
    notes = []
    for _ in grow():
        notes += [e for e in monitor.look() if e.id.startswith("move-")]
    return notes


def test_a_pick_up_without_a_pull_is_noted_alike_whole_and_a_few_rows_at_a_time(tmp_path):
    whole = Monitor(F4)
    at_once = _noted(whole, lambda: range(2))
    feed = Feed(F4_LOG, tmp_path / "unused.csv", 1.0)
    log = tmp_path / "live.csv"
    log.write_text(feed.header)

    def rows():
        for first in range(0, len(feed.rows), 7):
            with log.open("a") as handle:
                handle.write("".join(feed.rows[first:first + 7]))
            yield first

    growing = _noted(Monitor(F4, log), rows)
    assert [e.details["from_utc"][11:19] for e in at_once] == ["19:41:00", "19:49:20", "22:45:00"]
    assert [(e.id, e.message) for e in growing] == [(e.id, e.message) for e in at_once]
    assert "hook load up to 1355 kN; not a pull, so not forecast" in at_once[-1].message
