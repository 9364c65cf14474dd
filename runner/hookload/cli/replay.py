"""``hookload replay``: a real trip out of the hole simulated pull by pull and compared with its log.

Exit status: 0 when the trip was replayed (whether pulls were flagged or not: the files say), 1
when the physics kernel cannot be built, 2 for bad input (a trip file, log, trajectory,
geometry or friction file that does not read; then nothing is written), 130 when interrupted.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

NAME = "replay"
HELP = "simulate every pull of a real trip out of the hole and compare it with the rig's log"
DESCRIPTION = (
    "Read a trip file (TOML: the time log, the well, the string from the bit up, the rig and the "
    "friction factors; see scenarios/trips/), find every pull and in-slips period in the log, "
    "simulate every pull with the dynamic hook-load model driven by the measured block position, "
    "and write OUT/pulls.csv (one row a pull: measured and predicted steady pulling load, error, "
    "overpull, flagged), OUT/trace.csv (measured and predicted hook load against time), "
    "OUT/summary.json (friction used, errors, flagged pulls, the service company's expected load "
    "on the same pulls), OUT/replay.png and OUT/broomstick.png. --friction takes the calibration.json "
    "of 'hookload calibrate'.")
EXAMPLE = "hookload replay scenarios/trips/F-4.toml --friction results/F-4/calibration.json --out results/F-4"

OK, FAILED, BAD_INPUT, INTERRUPTED = 0, 1, 2, 130


def bad_input(error) -> int:
    """Exit status 2 (bad input) after each line of ``error`` (a TripError: every problem found,
    each naming its file and key) on standard error."""
    for line in error.lines:
        print(f"error: {line}", file=sys.stderr)
    return BAD_INPUT


def failure_status(error: BaseException, trip: Path) -> int:
    """The exit status of a trip command that stopped on ``error``, after one line on standard
    error: a parameter that cannot be fitted (bad input, 2), no physics kernel (1), Ctrl-C (130)."""
    from hookload_physics.kernel import KernelError

    if isinstance(error, KernelError):
        print(f"error: {error}", file=sys.stderr)
        return FAILED
    if isinstance(error, KeyboardInterrupt):
        print("interrupted: no file is half written", file=sys.stderr)
        return INTERRUPTED
    print(f"error: {trip}: {error}", file=sys.stderr)
    return BAD_INPUT


def trip_arguments(parser: argparse.ArgumentParser) -> None:
    """TRIP, --log, --set, --out and --no-progress: a trip file, how it is overridden and where
    its results go."""
    parser.add_argument("trip", type=Path, metavar="TRIP", help="a trip .toml file")
    parser.add_argument("--log", type=Path, metavar="FILE",
                        help="another time log of the same trip (CSV or WITSML 1.4.1.1) in place of the file's "
                             "(its later windows, stroke tables, start, end and the pulls it skips go with it; "
                             "the new log's own stroke table: --set 'log.stroke_medians=[\"NEW.json\"]')")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides",
                        help="override a trip key, e.g. --set friction.cased_hole=0.2 (repeatable; VALUE is TOML)")
    parser.add_argument("--out", type=Path, metavar="DIR", help="folder for the results (default: results/<trip>)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def load(args: argparse.Namespace):
    """The trip the arguments name and its pulls, or the exit status after reporting why not
    (bad input, or no physics kernel)."""
    from hookload_physics.kernel import KernelError

    from ..field.model import check_model, check_pulls
    from ..field.pulls import find_pulls
    from ..field.trip import TripError, load_trip

    try:
        trip = load_trip(args.trip, list(args.overrides), log_file=args.log)
        check_model(trip)
    except TripError as error:
        return bad_input(error)
    except KernelError as error:
        print(f"error: {error}", file=sys.stderr)
        return FAILED
    pulls, slips = find_pulls(trip)
    try:
        check_pulls(trip, pulls)
    except TripError as error:
        print(f"error: {error}", file=sys.stderr)
        return BAD_INPUT
    if not pulls:
        print(f"error: {args.trip}: no pull found in {trip.log.source}; accepted: a trip out of the hole with the "
              "string on the hook while the block rises (see the trip's [pulls] settings)", file=sys.stderr)
        return BAD_INPUT
    return trip, pulls, slips


def add_arguments(parser: argparse.ArgumentParser) -> None:
    trip_arguments(parser)
    parser.add_argument("--friction", type=Path, metavar="FILE",
                        help="friction factors from a calibration.json of 'hookload calibrate' (default: the trip's)")


def run(args: argparse.Namespace) -> int:
    from hookload_physics.kernel import KernelError
    from tqdm import tqdm

    from ..field.calibration import CalibrationError, read_result
    from ..atomic import output_set
    from ..field.outputs import summary, write_replay
    from ..field.replay import replay

    loaded = load(args)
    if isinstance(loaded, int):
        return loaded
    trip, pulls, slips = loaded
    if args.friction is not None:
        try:
            trip = read_result(args.friction, trip)
        except CalibrationError as error:
            print(f"error: --friction {error}", file=sys.stderr)
            return BAD_INPUT
    out = args.out or Path("results") / trip.name
    try:
        with tqdm(total=len(pulls), unit="pull", desc=trip.name, disable=args.no_progress, file=sys.stderr) as bar:
            result = replay(trip, pulls, slips, lambda number: bar.update(1))
        with output_set():   # the tables, the summary and the plots, or none
            written = write_replay(result, out)
    except (KernelError, KeyboardInterrupt) as error:
        return failure_status(error, args.trip)
    facts = summary(result)
    expected = facts["expected_hook_load"]
    print(f"{trip.name}: {len(pulls)} pulls; friction cased {result.friction.cased_hole:.3f}, open "
          f"{result.friction.open_hole:.3f}; steady pulling load error RMS {facts['rms_error_kN']:.1f} kN "
          f"({facts['rms_error_percent']:.2f} %), mean {facts['mean_error_kN']:+.1f} kN")
    if expected["pulls_compared"]:
        print(f"  service company's expected load on {expected['pulls_compared']} of the pulls: RMS "
              f"{expected['rms_error_kN']:.1f} kN, mean {expected['mean_error_kN']:+.1f} kN; ours there RMS "
              f"{expected['ours_rms_error_kN_on_the_same_pulls']:.1f} kN")
    for flagged in facts["flagged_pulls"]:
        print(f"  flagged: pull {flagged['pull']} from {flagged['bit_depth_start_m']:.1f} m, overpull "
              f"{flagged['overpull_kN']:.1f} kN (threshold {facts['overpull_threshold_kN']:.1f} kN)")
    print(f"results in {written['summary'].parent}")
    return OK
