"""``hookload monitor``: follow a trip's log as it grows, forecast each pull, raise alarms, and show
it all on a web page.

Exit status: 0 when the log was followed to its end (or until Ctrl-C with --follow, and with a
replay's page, which keeps its final state until then: the same command resumes), 1 when the
physics kernel cannot be built, 2 for bad input (a trip file, log, option or output folder that
cannot be used; then nothing is written).
"""
from __future__ import annotations

import argparse
import ipaddress
import socket
import sys
import threading
from pathlib import Path

from .replay import BAD_INPUT, FAILED, OK

NAME = "monitor"
HELP = "follow a growing rig log live: forecast each pull, raise overpull and sensor alarms, serve a web page"
DESCRIPTION = (
    "Watch the trip's log as it grows (a CSV file that is appended to, or with --log a folder into "
    "which WITSML 1.4.1.1 log chunks arrive), find each pull as it ends, forecast it from the pulls "
    "before it (the one-pull-ahead forecaster of 'hookload forecast'), and raise alarms: an overpull "
    "above the forecast band, a reading far below it (weight lost on a pull, a set-down lowering), a "
    "sensor dropout, frozen channel or bit depth beyond the well, a log that stopped growing, a "
    "restriction named, the friction factor fitted per pull rising beyond its scatter. Writes "
    "OUT/events.jsonl as things happen, OUT/pulls.csv (the columns of forecast.csv) and OUT/monitor.json; started again on the same OUT it resumes without "
    "writing an event twice. With --follow or --replay-speed it serves a page (broomstick, the "
    "friction factor per pull, the last minutes of hook load with the forecast, alarms, fitted "
    "factors) on http://127.0.0.1:PORT/; at the end of a replay the page keeps its final state, and says so, until "
    "Ctrl-C. Where the trip file leaves the out-of-slips level or the sheave "
    "efficiency to the log, they are found on its first --setup-minutes and kept (monitor.json "
    "names them as --set overrides, with which 'hookload forecast' gives the same forecasts); a log that "
    "ends before is set up on all of it.")
EXAMPLE = "hookload monitor scenarios/trips/F-4.toml --replay-speed 300 --out results/F-4-live"
LOOPBACK = "127.0.0.1"
STALL_POLLS = 5   # a replayed log is called stalled after no fewer looks than this without a row
# The bounds of the numeric options: a replay at most a million times real time (F-4's 5.5 h in
# 0.02 s), looks at most an hour apart, a stalled-log alarm after at most a day without a row, a
# set-up on at most a day of log.
MAX_REPLAY_SPEED, MAX_POLL_S, MAX_STALL_S, MAX_SETUP_MIN = 1e6, 3600.0, 86400.0, 1440.0


def _positive(high: float):
    """An argparse type: a number > 0 and at most ``high``."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = float("nan")
        if not 0 < value <= high:
            raise argparse.ArgumentTypeError(f"{text!r}: accepted a finite number > 0, at most {high:g}")
        return value
    return parse


def _port(text: str) -> int:
    if not text.isdigit() or int(text) > 65535:
        raise argparse.ArgumentTypeError(f"{text!r}: accepted a port number 0-65535 (0: any free port)")
    return int(text)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from .forecast import _injection

    parser.add_argument("trip", type=Path, metavar="TRIP", help="a trip .toml file")
    parser.add_argument("--log", type=Path, metavar="PATH",
                        help="the growing log: a CSV file, or a folder of WITSML chunks (default: the trip's log.file)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides",
                        help="override a trip key, e.g. --set friction.cased_hole=0.2 (repeatable; VALUE is TOML)")
    parser.add_argument("--out", type=Path, metavar="DIR", help="folder for the outputs (default: results/<trip>-monitor)")
    parser.add_argument("--follow", action="store_true",
                        help="keep watching the log (until Ctrl-C) instead of stopping at its end (a replay's "
                             "log ends with the replay)")
    parser.add_argument("--replay-speed", type=_positive(MAX_REPLAY_SPEED), metavar="X",
                        help="play the trip's recorded log into OUT/replay/ at X times real time and follow it")
    parser.add_argument("--inject", type=_injection, metavar="KN@M",
                        help="with --replay-speed: add a synthetic overpull of KN kN over 3 m of travel where the "
                             "bit passes M m MD")
    parser.add_argument("--port", type=_port, default=8050, help="the page's port (default 8050; 0: any free port)")
    parser.add_argument("--host", default=LOOPBACK, metavar="ADDRESS",
                        help="the address the page is served on (default 127.0.0.1, this machine only)")
    parser.add_argument("--expose", action="store_true",
                        help="allow --host to be an address other machines reach (the page has no login)")
    parser.add_argument("--no-page", action="store_true", help="serve no page")
    parser.add_argument("--poll", type=_positive(MAX_POLL_S), default=0.3, metavar="S", help="seconds between looks at the log")
    parser.add_argument("--stall-after", type=_positive(MAX_STALL_S), default=60.0, metavar="S",
                        help="seconds without a new row that raise the stalled-log alarm (scaled by --replay-speed)")
    parser.add_argument("--setup-minutes", type=_positive(MAX_SETUP_MIN), default=30.0, metavar="MIN",
                        help="minutes of log on which a level or efficiency the trip file leaves open is found")
    parser.add_argument("--quiet", action="store_true", help="print alarms only, not every pull")


def _bind(host: str, port: int, expose: bool) -> socket.socket | str:
    """A listening socket for the page, or the message why not."""
    try:
        address = ipaddress.ip_address(host)
    except ValueError:
        return f"--host {host!r}: accepted an IP address (e.g. 127.0.0.1)"
    if not address.is_loopback and not expose:
        return (f"--host {host}: the page has no login, and on {host} anyone who reaches this machine can read the "
                "trip's data and alarms; accepted: a loopback address, or --expose to serve it there")
    family = socket.AF_INET6 if address.version == 6 else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
        sock.listen(64)
    except OSError as error:
        sock.close()
        return f"--host {host} --port {port}: cannot be served ({error.strerror or error}); accepted: a free port"
    return sock


def _injected_rows(trip_path: Path, overrides: list[str], feed, injection) -> dict[int, float] | str:
    """Row index -> kN added by ``--inject``, from the recorded trip, or the message why not."""
    import numpy as np

    from ..field.forecast import ForecastError
    from ..field.injections import inject
    from ..field.pulls import find_pulls
    from ..field.trip import TripError, load_trip

    try:
        trip = load_trip(trip_path, overrides)
        pulls, _ = find_pulls(trip)
        injected = inject(trip, pulls, *injection)
    except TripError as error:
        return error.lines[0]
    except ForecastError as error:
        return f"--inject {error}"
    changed = np.flatnonzero(injected.log.channels["hook_load"] != trip.log.channels["hook_load"])
    offsets = np.array(feed.offsets_s())
    first = (trip.log.start - feed.moments[0]).total_seconds()
    rows = {}
    for index in changed:
        row = int(np.argmin(np.abs(offsets - (first + trip.log.time_s[index]))))
        rows[row] = float(injected.log.channels["hook_load"][index] - trip.log.channels["hook_load"][index]) / 1e3
    return rows


def _finished_log_problem(log: Path) -> str | None:
    """Why a finished log (the monitor without --follow) cannot be read at all, or None."""
    if log.is_dir():
        if not any(path.suffix == ".xml" and path.is_file() for path in log.iterdir()):
            return f"{log}: a folder with no WITSML chunk (*.xml); accepted: a CSV log or a folder of chunks"
        return None
    if not log.exists():
        return f"{log}: no such file; accepted: a CSV log or a folder of WITSML chunks (--follow waits for one)"
    if not log.is_file():
        return f"{log}: not a regular file; accepted: a CSV log or a folder of WITSML chunks"
    return None


def _say(entry: dict, quiet: bool) -> None:
    if entry["kind"] == "alarm":
        print(f"ALARM {entry['log_time_utc']}: {entry['message']}", flush=True)
    elif not quiet and entry["kind"] in ("pull", "setup", "cleared", "note"):
        print(f"{entry['log_time_utc']}: {entry['message']}", flush=True)


def _summary(monitor) -> str:
    """How many pulls were forecast and alarms raised (pulls left out are notes, not alarms)."""
    forecasts = monitor.forecaster.forecasts if monitor.forecaster else []
    alarms = sum(1 for key in monitor.raised if not key.startswith("left-"))
    return f"{len(forecasts)} pulls forecast, {alarms} alarm(s)"


def run(args: argparse.Namespace) -> int:
    from hookload_physics.kernel import KernelError

    from ..atomic import FolderBusy, folder_lock
    from ..monitor.feed import FeedError
    from ..monitor.live import MonitorError
    from ..monitor.record import RecordError
    from ..monitor.server import Board

    out = args.out or Path("results") / f"{args.trip.stem}-monitor"
    try:
        from hookload_physics.kernel import library

        library()   # before anything is written: without it no pull can be forecast
    except KernelError as error:
        print(f"error: {error}", file=sys.stderr)
        return FAILED
    if args.inject is not None and args.replay_speed is None:
        print("error: --inject: accepted only with --replay-speed (it changes the replayed log)", file=sys.stderr)
        return BAD_INPUT
    if out.exists() and not out.is_dir():
        print(f"error: --out {out}: is a file; accepted: a folder (made if missing)", file=sys.stderr)
        return BAD_INPUT
    serve = not args.no_page and (args.follow or args.replay_speed is not None)
    sock = _bind(args.host, args.port, args.expose) if serve else None
    if isinstance(sock, str):
        print(f"error: {sock}", file=sys.stderr)
        return BAD_INPUT
    made = not out.exists()
    try:
        with folder_lock(out, ".monitor.lock") as lock:
            try:
                return _monitor(args, out, sock, Board() if serve else None)
            except (RecordError, MonitorError, FeedError):
                if made:   # bad input writes nothing: the folder made for the lock goes again
                    lock.unlink(missing_ok=True)
                    if not any(out.iterdir()):
                        out.rmdir()
                raise
    except FolderBusy as error:
        print(f"error: --out {out}: another monitor writes there ({error}); accepted: a folder of its own",
              file=sys.stderr)
        return BAD_INPUT
    except (RecordError, MonitorError, FeedError) as error:
        for line in getattr(error, "lines", [str(error)]):
            print(f"error: {line}", file=sys.stderr)
        return BAD_INPUT
    except KernelError as error:
        print(f"error: {error}", file=sys.stderr)
        return FAILED
    except OSError as error:
        print(f"error: --out {out}: cannot be written ({error.strerror or error})", file=sys.stderr)
        return BAD_INPUT
    finally:
        if sock is not None and not isinstance(sock, str):
            sock.close()


def _monitor(args, out: Path, sock, board) -> int:
    from ..monitor.feed import Feed
    from ..monitor.live import Monitor, MonitorError
    from ..monitor.record import Record
    from ..monitor.server import server

    record = Record(out, args.trip)
    monitor = Monitor(args.trip, args.log, args.overrides, record.settings, args.setup_minutes * 60.0,
                      args.stall_after)
    feed = None
    to_its_end = not args.follow and args.replay_speed is None   # a finished log: read once, bad input if none
    if to_its_end:
        problem = _finished_log_problem(monitor.log_path)
        if problem:
            raise MonitorError([problem])
    if args.replay_speed is not None:
        feed = Feed(monitor.log_path, out / "replay" / monitor.log_path.name, args.replay_speed)
        if args.inject is not None:
            rows = _injected_rows(args.trip, args.overrides, feed, args.inject)
            if isinstance(rows, str):
                raise MonitorError([rows])
            feed.add_to_hook_load(rows)
        monitor.follow(feed.target, max(args.stall_after / args.replay_speed, STALL_POLLS * args.poll))
    if record.resumed:
        print(f"resuming the monitor in {out} ({len(record.seen)} events already written)", flush=True)
    stop = threading.Event()
    failure: list[BaseException] = []
    page = server(board, args.host, args.port) if board is not None else None

    def publish(over: str | None = None) -> None:
        if board is not None:
            state = monitor.snapshot()
            state.update(events=list(record.recent), problem=record.problem, over=over)
            board.publish(state)

    def follow() -> None:
        try:
            rows_before, quiet_looks = -1, 0
            while not stop.is_set():
                events = monitor.look()
                for entry in record.add(events):
                    _say(entry, args.quiet)
                if monitor.rows_read or not to_its_end:
                    record.flush(monitor)
                publish()
                quiet_looks = quiet_looks + 1 if monitor.rows_read == rows_before else 0
                rows_before = monitor.rows_read
                ended = feed.done.is_set() if feed is not None else not args.follow
                if ended and quiet_looks >= 1:   # a replayed log grows no more once its replay is done
                    for entry in record.add(monitor.close()):   # a log shorter than the set-up: set up on it all
                        _say(entry, args.quiet)
                    if monitor.rows_read:
                        record.flush(monitor)
                    publish()
                    if to_its_end and not monitor.rows_read:
                        notes = [entry["message"] for entry in record.recent if entry["kind"] == "note"]
                        raise MonitorError([f"{monitor.log_path}: no row of the log could be read"
                                            f"{' (' + notes[-1] + ')' if notes else ''}; accepted: a log with at "
                                            f"least one row"])
                    break
                stop.wait(args.poll)
            if feed is not None and page is not None and not stop.is_set():
                last = monitor.latest_moment().replace("+00:00", "").replace("T", " ")
                over = (f"replay over at {last} UTC (log time): {_summary(monitor)}; the page keeps this final "
                        "state until the monitor is stopped (Ctrl-C)")
                monitor.status = over
                publish(over)
                print(over, flush=True)
        except BaseException as error:   # reported by the main thread, with its exit status
            failure.append(error)
        finally:   # an error stops the page too; at the end of a replay it stays up until Ctrl-C
            if page is not None and failure:
                page.should_exit = True

    if feed is not None:
        feed.start()
    worker = threading.Thread(target=follow, name="monitor", daemon=True)
    worker.start()
    try:
        if page is not None:
            host, port = sock.getsockname()[:2]
            print(f"page: http://{host}:{port}/  (Ctrl-C stops; the same command resumes)", flush=True)
            if not ipaddress.ip_address(host).is_loopback:
                print(f"warning: the page is served on {host} with no login: anyone who reaches it reads the trip's "
                      "log, forecasts and alarms", file=sys.stderr, flush=True)
            page.run(sockets=[sock])   # returns when the page stops, for whatever reason: so does the following
        else:
            while worker.is_alive():
                worker.join(0.2)
    except KeyboardInterrupt:
        pass
    finally:
        stop.set()
        if feed is not None:
            feed.stop.set()
        worker.join(10.0)
        if not (failure and isinstance(failure[0], MonitorError)) and (monitor.rows_read or not to_its_end):
            record.flush(monitor)
    if failure:
        raise failure[0]
    print(f"{monitor.trip_path.stem}: {_summary(monitor)}; outputs in {out}")
    if record.problem:
        print(f"error: {record.problem}", file=sys.stderr)
        return FAILED
    return OK
