"""``hookload calibrate``: friction factors (or the BHA's weight) fitted to a trip's pulling loads.

Exit status: 0 when the fit converged, 1 when the physics kernel cannot be built, 2 for bad
input (a trip that does not read, parameters that cannot be fitted; then nothing is written),
130 when interrupted.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .replay import BAD_INPUT, OK, bad_input, failure_status, load, trip_arguments
from .run import positive_int

NAME = "calibrate"
HELP = "fit friction factors (cased and open hole) to a real trip's steady pulling loads"
DESCRIPTION = (
    "Fit the friction factors of a trip file by least squares on the steady pulling loads of its "
    "pulls, with the model's steady sliding solution (the same physics as the replay), and write "
    "OUT/calibration.json (each fitted value with its standard error, the residual RMS; it feeds "
    "'hookload replay --friction') and OUT/calibration.png (measured and fitted pulling loads and "
    "the residuals against bit depth). --fit names what is fitted: cased_hole, open_hole (each "
    "only where the string lies in such hole), friction (one factor for both), bha_linear_mass (the mass per metre of the "
    "section marked bha, where the data lacks it), section_linear_mass (of the section marked fitted_mass) or "
    "fluid_density (the hole fluid's); --pulls fits on the first N pulls only. The trips the file's [calibration] "
    "with names (the other branch of the same string: its trip in) are fitted together with it. With --log a "
    "later window of the trip, the file's own log is continued: its pulls are fitted too, every value shared, as "
    "'hookload forecast' fits them.")
EXAMPLE = "hookload calibrate scenarios/trips/F-4.toml --fit cased_hole --out results/F-4"
RESULT_FILE = "calibration.json"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    trip_arguments(parser)
    parser.add_argument("--fit", action="append", metavar="NAME",
                        help="a parameter to fit: cased_hole, open_hole, friction (one factor for both), "
                             "bha_linear_mass, section_linear_mass or fluid_density (repeatable; "
                             "default: the trip's [calibration] fit, else cased_hole)")
    parser.add_argument("--pulls", type=positive_int, metavar="N",
                        help="fit on the first N pulls (default: the trip's [calibration] pulls, else all)")


def run(args: argparse.Namespace) -> int:
    from hookload_physics.kernel import KernelError
    from tqdm import tqdm

    from ..atomic import output_set
    from ..field.calibration import ITERATIONS, CalibrationError, calibrate, fitted_with, write_result
    from ..field.forecast import earlier_windows, prepared
    from ..field.outputs import CALIBRATION_PLOT, plot_calibration
    from ..field.trip import TripError

    loaded = load(args)
    if isinstance(loaded, int):
        return loaded
    trip, pulls, _ = loaded
    if args.pulls is not None and args.pulls > len(pulls):
        print(f"error: --pulls {args.pulls}: {args.trip} has {len(pulls)} pulls to fit on; accepted: at most "
              f"{len(pulls)}", file=sys.stderr)
        return BAD_INPUT
    count = args.pulls or trip.calibration_pulls
    used = pulls[:count] if count else pulls
    parameters = tuple(dict.fromkeys(args.fit or trip.calibrate))
    out = args.out or Path("results") / trip.name
    try:
        together = fitted_with(trip)
        continued = [prepared(window) for window in earlier_windows(trip)]
    except TripError as error:
        return bad_input(error)
    try:
        with tqdm(total=ITERATIONS, unit="iteration", desc=f"{trip.name} fit", disable=args.no_progress,
                  file=sys.stderr) as bar:
            calibration = calibrate(trip, used, parameters, lambda done: bar.update(1), together, continued)
        with output_set():   # the result and its plot, or neither
            written = write_result(out / RESULT_FILE, calibration)
            plot_calibration(calibration, used, out / CALIBRATION_PLOT)
    except (CalibrationError, KernelError, KeyboardInterrupt) as error:
        return failure_status(error, args.trip)
    print(f"{trip.name}: {calibration.describe()} (+/-: standard error)")
    if together:
        print(f"  fitted together with {', '.join(other.trip.name for other in together)} (calibration.with): "
              f"{sum(len(other.pulls) for other in together)} more strokes")
    if continued:
        print(f"  continues the trip file's own log: {calibration.earlier_strokes} strokes before this log begins, "
              "fitted with every value shared")
    print(f"  the strokes' ends as the logger reads them: {calibration.ends.describe()}")
    print(f"  on {len(used)} pulls: residual RMS {calibration.rms_N / 1e3:.1f} kN, mean "
          f"{calibration.residuals.mean() / 1e3:+.1f} kN; {calibration.iterations} iteration(s)")
    print(f"results in {written.parent}")
    return OK
