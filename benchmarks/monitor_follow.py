"""What the live monitor costs while it follows a log, and how soon its page shows a new row.

1. F-9_tubing's log (a row every 3 s) played at 3x, a row a second, for --seconds of wall time
   into a growing file, followed by the monitor with its page served: the share of one core the
   process used (CPU time over wall time; the target is under 5 %), against an idle baseline
   measured in the same run (the same process sleeping as long), and the delay from a row's
   write to the page's stream (server-sent events, read by a client as a browser does) carrying
   it (the target: within 1 s).
2. F-4 (41 pulls) replayed at --speed times real time without a page: wall time, and whether its
   forecasts are the offline forecaster's numbers (they must be: same set-up, same pulls).

Usage (from the repository root):

    python benchmarks/monitor_follow.py [--seconds 60] [--speed 1000]

This is a benchmark, not a test: it prints numbers and asserts nothing.
"""
from __future__ import annotations

import argparse
import http.client
import json
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from hookload.field.forecast import one_pull_ahead, prepare
from hookload.field.pulls import find_pulls, out_of_slips_level
from hookload.field.trip import load_trip
from hookload.monitor.feed import Feed
from hookload.monitor.live import Monitor
from hookload.monitor.server import Board, server

ROOT = Path(__file__).resolve().parents[1]
TRIPS = ROOT / "scenarios" / "trips"
POLL_S = 0.3


def _cpu_share(seconds: float, work) -> float:
    wall, cpu = time.perf_counter(), time.process_time()
    work(seconds)
    return (time.process_time() - cpu) / (time.perf_counter() - wall)


def _follow(seconds: float, folder: Path) -> tuple[float, list[float]]:
    trip = TRIPS / "F-9_tubing.toml"
    feed = Feed(ROOT / "data" / "volve" / "F-9" / "F-9_tripout_20160929T1115.csv", folder / "live.csv", 3.0)
    monitor, board = Monitor(trip, feed.target, setup_s=30.0), Board()
    page = server(board, "127.0.0.1", 0)
    threading.Thread(target=page.run, daemon=True).start()
    while not page.started:
        time.sleep(0.05)
    port = page.servers[0].sockets[0].getsockname()[1]
    seen: list[tuple[float, int]] = []

    def listen():
        connection = http.client.HTTPConnection("127.0.0.1", port, timeout=seconds + 10)
        connection.request("GET", "/stream")
        response = connection.getresponse()
        for line in response:
            if line.startswith(b"data: "):
                seen.append((time.time(), json.loads(line[6:])["rows"]))

    threading.Thread(target=listen, daemon=True).start()
    stop = threading.Event()

    def loop(_):
        feed.start()
        ends = time.time() + seconds
        while time.time() < ends:
            monitor.look()
            board.publish({**monitor.snapshot(), "rows": len(monitor.live)})
            stop.wait(POLL_S)
        feed.stop.set()

    share = _cpu_share(seconds, loop)
    page.should_exit = True
    delays = []
    for row, written in enumerate(feed.written):
        shown = next((wall for wall, rows in seen if rows >= row + 1), None)
        if shown is not None:
            delays.append(shown - written)
    return share, delays


def _replay(speed: float, folder: Path) -> tuple[float, bool, int]:
    trip_path = TRIPS / "F-4.toml"
    feed = Feed(ROOT / "data" / "volve" / "F-4" / "F-4_tripout_20161004T1725.csv", folder / "F-4.csv", speed)
    monitor = Monitor(trip_path, feed.target)
    started = time.perf_counter()
    feed.start()
    while not feed.done.is_set() or monitor.look():
        monitor.look()
        time.sleep(POLL_S)
    wall = time.perf_counter() - started
    whole = load_trip(trip_path)
    print(f"F-4 set-up on its first {monitor.setup_s / 60:g} min: {', '.join(monitor.settings)}; the whole log gives "
          f"pulls.out_of_slips_above_kN={out_of_slips_level(whole) / 1e3:.1f}, "
          f"rig.sheave_efficiency={whole.sheave_efficiency!r}, "
          f"rig.travelling_equipment_weight_kN={whole.travelling_weight / 1e3:.3f}")
    trip = load_trip(trip_path, monitor.settings)
    pulls, slips = find_pulls(trip)
    offline = one_pull_ahead(prepare(trip, pulls, slips), [])
    same = len(offline) == len(monitor.forecaster.forecasts) and all(
        a.predicted_N == b.predicted_N and a.sigma_N == b.sigma_N and np.array_equal(a.fit.values, b.fit.values)
        for a, b in zip(offline, monitor.forecaster.forecasts))
    return wall, same, len(offline)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="wall seconds of following a 1 s log")
    parser.add_argument("--speed", type=float, default=1000.0, help="replay speed of F-4")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        idle = _cpu_share(args.seconds / 3, time.sleep)
        share, delays = _follow(args.seconds, Path(folder))
        print(f"following a 1 s log for {args.seconds:g} s with the page served: {100 * share:.2f} % of one core "
              f"(idle baseline in the same run {100 * idle:.2f} %; target < 5 %)")
        if delays:
            print(f"row written -> on the page's stream: median {np.median(delays):.2f} s, max {max(delays):.2f} s "
                  f"over {len(delays)} rows (target < 1 s)")
        wall, same, pulls = _replay(args.speed, Path(folder))
        recorded = 5 * 3600 + 28 * 60
        print(f"F-4 replayed at {args.speed:g}x: {wall:.1f} s wall for {recorded / args.speed:.1f} s of replay "
              f"({pulls} pulls); forecasts identical to the offline forecaster: {same}")


if __name__ == "__main__":
    main()
