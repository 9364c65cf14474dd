"""``hookload diagnose``: where in the hole each flagged anomaly of a real trip sits, what kind of
restriction it is likely to be, and the friction factor's trend along the trip.

Exit status: 0 when the diagnosis was made (whatever it found: the files say), 1 when the physics
kernel cannot be built, 2 for bad input (a trip or prior that does not read, a trip without
strokes, an injection the log or the well cannot hold or of a kind that does not exist; then one
line names the file and the item, and nothing is written), 130 when interrupted.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .replay import BAD_INPUT, OK, bad_input, failure_status, load, trip_arguments

NAME = "diagnose"
HELP = "locate each flagged anomaly of a real trip in the hole, name its likely kind, trend the friction"
DESCRIPTION = (
    "Forecast every stroke of the trip one ahead (as 'hookload forecast'), find the anomalies the "
    "overpull flag catches (set-downs on lowering strokes), give the hole depth of the string element "
    "whose passage explains each (the string's tally: the bit, each connection, the sections' shoulders; "
    "its uncertainty half a sampling interval's travel), whether later strokes are caught at the same "
    "depth, and the likely kind (ledge, key_seat, tight_hole, cuttings_bed, sticking) with its evidence "
    "and a confidence, or undecided; and the friction factor fitted on each pull with a trend alarm, "
    "along the trip and after the well's earlier trips its [forecast] priors name. "
    "Writes OUT/diagnosis.json, OUT/diagnosis.md, OUT/friction.png, OUT/well_friction.png and OUT/hole.png. "
    "--inject adds a "
    "restriction of a kind to the log first.")
EXAMPLE = "hookload diagnose scenarios/trips/F-9_tubing.toml --out results/F-9_tubing --inject ledge:100@271"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    trip_arguments(parser)
    parser.add_argument("--inject", metavar="KIND:KN@WHERE",
                        help="add a restriction before diagnosing: KIND one of ledge, key_seat, tight_hole (WHERE a "
                             "hole depth in m MD, e.g. ledge:100@2400) or cuttings_bed, sticking (WHERE pN: from "
                             "stroke N on, e.g. sticking:100@p7)")


def run(args: argparse.Namespace) -> int:
    from hookload_physics.kernel import KernelError
    from tqdm import tqdm

    from ..atomic import output_set
    from ..field.calibration import CalibrationError
    from ..field.diagnosis import diagnose
    from ..field.diagnosis_injections import InjectionError, check_restriction, injected, parse_restriction
    from ..field.diagnosis_report import write_diagnosis
    from ..field.forecast import one_pull_ahead, prepare, prepared_priors
    from ..field.friction_trend import friction_trend
    from ..field.trip import TripError
    from ..field.well_friction import earlier_trends, well_friction

    restriction = None
    if args.inject is not None:
        try:
            restriction = parse_restriction(args.inject)
        except InjectionError as error:
            print(f"error: {args.trip}: --inject {error}", file=sys.stderr)
            return BAD_INPUT
    loaded = load(args)
    if isinstance(loaded, int):
        return loaded
    trip, pulls, slips = loaded
    out = args.out or Path("results") / trip.name
    try:
        priors = prepared_priors(trip)
    except TripError as error:
        return bad_input(error)
    try:
        target = prepare(trip, pulls, slips)
        with tqdm(total=len(pulls), unit="stroke", desc=f"{trip.name} forecast", disable=args.no_progress,
                  file=sys.stderr) as bar:
            forecasts = one_pull_ahead(target, priors, lambda done: bar.update(1))
        if restriction is not None:
            try:
                placed = check_restriction(trip, forecasts, *restriction)
            except InjectionError as error:
                print(f"error: {args.trip}: --inject {args.inject}: {error}", file=sys.stderr)
                return BAD_INPUT
            forecasts = injected(trip, forecasts, placed)
        diagnoses = diagnose(trip, forecasts)
        trend = friction_trend(target, forecasts)
        well = well_friction(trip.well or trip.name, [*earlier_trends(trip, priors), (trip, trend)])
        with output_set():   # the table, the summary and the plots, or none
            files = write_diagnosis(out, trip, len(forecasts), diagnoses, trend, well, args.inject)
    except TripError as error:
        return bad_input(error)
    except (CalibrationError, KernelError, KeyboardInterrupt) as error:
        return failure_status(error, args.trip)
    for number, d in enumerate(diagnoses, start=1):
        where = f", deepest candidate {d.depth_m:.1f} m MD of {len(d.candidates)}" if d.candidates else ""
        print(f"{trip.name} anomaly {number}: {d.kind} (confidence {d.confidence:.2f}), strokes "
              f"{', '.join(map(str, d.strokes))}{where}: {d.evidence}")
    if not diagnoses:
        print(f"{trip.name}: no anomaly caught in {len(forecasts)} strokes")
    alarm = f"alarm at pull {trend.alarm}" if trend.alarm is not None else "no trend alarm"
    print(f"{trip.name} friction ({trend.parameter}) per pull: baseline {trend.baseline[0]:.4f} +/- "
          f"{trend.baseline[1]:.4f}, {alarm}")
    for step in well.steps:
        if step.after == trip.name:
            across = "no trend alarm" if step.alarm is None else f"trend alarm at pull {step.alarm}"
            print(f"{trip.name} {step.branch} after {step.before}: mean {step.mean:.4f} against {step.baseline[0]:.4f} "
                  f"+/- {step.baseline[1]:.4f} ({step.rise:+.2f} scatters), {across}")
    print(f"results in {files['json'].parent}")
    return OK
