"""``hookload field``: every trip file calibrated and replayed, and the real-rig-data report.

Exit status: 0 when the report is written, whatever its targets' verdicts, 1 when the physics
kernel cannot be built or, with ``--strict``, a target of a trip fails (the report is written
either way), 2 for bad input (a trip file that does not read; then nothing is written), 130
when interrupted.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .replay import BAD_INPUT, FAILED, INTERRUPTED, OK

NAME = "field"
HELP = "calibrate and replay every real trip and write the report on rig data"
DESCRIPTION = (
    "For every trip file in --trips (default scenarios/trips): fit what its [calibration] table "
    "names, replay every pull with the fitted values, and write OUT/<trip>/ (pulls.csv, trace.csv, "
    "summary.json, calibration.json and the figures) and OUT/README.md: per trip the fitted "
    "values, the errors, the service company's expected load on the same pulls, flagged pulls, "
    "the targets with their verdicts, what the log shows that the model does not explain, and the "
    "diagnosis of restrictions scored on injected ones. "
    "Exit 0 when the report is written, whatever its targets' verdicts (with --strict: 1 if a target "
    "fails), 1 if the physics kernel cannot be built, 2 for bad input.")
EXAMPLE = "hookload field --out docs/field"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--trips", type=Path, default=Path("scenarios/trips"), metavar="DIR",
                        help="folder of trip .toml files (default: %(default)s)")
    parser.add_argument("--out", type=Path, default=Path("results/field"), metavar="DIR",
                        help="folder for the report (default: %(default)s)")
    parser.add_argument("--no-progress", action="store_true", help="no progress messages")
    parser.add_argument("--strict", action="store_true", help="exit 1 if a target of a trip fails")


def run(args: argparse.Namespace) -> int:
    from hookload_physics.kernel import KernelError

    from ..field.calibration import CalibrationError, fitted_with
    from ..field.candidates import CANDIDATES, evaluate
    from ..field.candidates import section as candidates_section
    from ..field.diagnosis_injections import score as score_diagnosis
    from ..field.diagnosis_report import FIELD_INJECTIONS, field_section, wells_section
    from ..field.forecast import load_priors, prepare
    from ..field.friction_trend import friction_trend
    from ..field.forecast_report import cross_trips, forecast_trip, section
    from ..field.model import check_model, check_pulls
    from ..field.pulls import find_pulls
    from ..field.report import report_trip, write_report
    from ..field.trip import TripError, load_trip
    from ..field.well_friction import wells

    files = sorted(args.trips.glob("*.toml")) if args.trips.is_dir() else []
    if not files:
        print(f"error: --trips {args.trips}: no trip .toml file there; accepted: a folder of trip files",
              file=sys.stderr)
        return BAD_INPUT
    lines, checked, together = [], [], {}
    for path in files:
        try:
            trip = load_trip(path)
            check_model(trip)
            pulls, slips = find_pulls(trip)
            check_pulls(trip, pulls)
            load_priors(trip)
            together[trip.name] = fitted_with(trip)
            checked.append((trip, pulls, slips))
        except TripError as error:
            lines += error.lines
        except KernelError as error:
            print(f"error: {error}", file=sys.stderr)
            return FAILED
    if lines:
        for line in lines:
            print(f"error: {line}", file=sys.stderr)
        return BAD_INPUT
    say = None if args.no_progress else (lambda text: print(text, file=sys.stderr))
    try:
        datas = {trip.path.resolve(): prepare(trip, pulls, slips) for trip, pulls, slips in checked}
        # a trip fitted together with another of the folder uses the folder's copy of it, whose predictions are kept
        together = {name: [datas.get(other.trip.path.resolve(), other) for other in others]
                    for name, others in together.items()}
        reports = [report_trip(trip, pulls, slips, args.out / trip.name, say, together[trip.name])
                   for trip, pulls, slips in checked]
        forecasts = []
        for data in datas.values():
            priors = [datas[path.resolve()] for path in data.trip.priors if path.resolve() in datas]
            forecasts.append(forecast_trip(data, priors, args.out / data.trip.name, say))
        crosses = cross_trips(list(datas.values()), say, together)
        candidates = [evaluate(candidate, checked, say) for candidate in CANDIDATES]
        diagnoses = [(f.data.trip, score_diagnosis(f.data.trip, f.forecasts, count=FIELD_INJECTIONS),
                      friction_trend(f.data, f.forecasts)) for f in forecasts]
        if say:
            say("diagnosis scored on every trip")
        across = wells_section(wells([(trip, trend) for trip, _, trend in diagnoses]), args.out)
        page = write_report(args.out, reports, [*section(forecasts, crosses), *candidates_section(candidates),
                                                *field_section(diagnoses), *across])
    except CalibrationError as error:
        print(f"error: {error}", file=sys.stderr)
        return BAD_INPUT
    except KernelError as error:
        print(f"error: {error}", file=sys.stderr)
        return FAILED
    except KeyboardInterrupt:
        print("interrupted: the report was not written", file=sys.stderr)
        return INTERRUPTED
    failed = 0
    for report in reports:
        for target in report.targets:
            failed += not target.passed
            print(f"{report.trip.name}: {'pass' if target.passed else 'FAIL'}  {target.name}: {target.value} "
                  f"({target.limit})")
    print(f"report: {page}")
    return OK if not failed or not args.strict else FAILED
