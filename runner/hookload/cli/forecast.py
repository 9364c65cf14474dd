"""``hookload forecast``: every pull of a real trip predicted before it is looked at.

Exit status: 0 when the forecast was made (whatever its errors: the files say), 1 when the
physics kernel cannot be built, 2 for bad input (a trip or prior that does not read, priors of
another well not declared; then nothing is written), 130 when interrupted.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .replay import BAD_INPUT, OK, bad_input, failure_status, load, trip_arguments

NAME = "forecast"
HELP = "forecast every pull of a real trip from the pulls before it (one pull ahead), with a band"
DESCRIPTION = (
    "For every pull k of the trip: fit what its [calibration] table names on the pulls before k "
    "and on every pull of the earlier trips its [forecast] priors name, predict pull k's steady "
    "pulling load with a band (the fit's covariance and the residual scatter), then compare with "
    "the log at the same samples and flag an overpull above the band. Writes OUT/forecast.csv "
    "(one row a pull), OUT/forecast.json (scores over every pull and from the sixth on) and "
    "OUT/forecast.png. --calibrated-on TRIP_A predicts every pull of TRIP with what was fitted "
    "on all of TRIP_A (and the trips its [calibration] with names, as 'hookload calibrate' fits it) "
    "instead (a cross-trip forecast, written to OUT/cross_trip.json, .csv and .png).")
EXAMPLE = "hookload forecast scenarios/trips/F-4_stands.toml --out results/F-4_stands"
# --inject's bounds: an overpull of at most 10 MN (about 1000 t, more than a rig's hoisting
# equipment is rated for) where the bit passes at most 20 km MD (longer than any well drilled):
# beyond them no pull's load means anything, and the forecast's sums overflow.
MAX_INJECTION_KN = 10000.0
MAX_DEPTH_M = 20000.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    trip_arguments(parser)
    parser.add_argument("--calibrated-on", type=Path, metavar="TRIP_A",
                        help="fit on all of this trip file (with its [calibration] with trips) and predict every "
                             "pull of TRIP with it")
    parser.add_argument("--inject", type=_injection, metavar="KN@M",
                        help="add a synthetic overpull of KN kN over 3 m of travel where the bit passes M m MD "
                             "(e.g. 100@2400) before forecasting: does the forecast flag it?")


def _percent(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f} %"


def _injection(text: str) -> tuple[float, float]:
    size, _, depth = text.partition("@")
    try:
        values = float(size), float(depth)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: accepted KN@M, e.g. 100@2400 (kN over the load, m MD)") from None
    if not (0.0 < values[0] <= MAX_INJECTION_KN and 0.0 < values[1] <= MAX_DEPTH_M):
        raise argparse.ArgumentTypeError(f"{text!r}: accepted a size > 0 kN, at most {MAX_INJECTION_KN:g} kN, and a "
                                         f"depth > 0 m, at most {MAX_DEPTH_M:g} m MD")
    return values[0] * 1e3, values[1]


def run(args: argparse.Namespace) -> int:
    from hookload_physics.kernel import KernelError
    from tqdm import tqdm

    from ..atomic import output_set
    from ..field.calibration import CalibrationError, fitted_with
    from ..field.forecast import cross_trip, earlier_window, one_pull_ahead, prepare, prepared_priors
    from ..field.forecast_outputs import write_cross_trip, write_forecast
    from ..field.model import check_model, check_pulls
    from ..field.pulls import all_pulls, find_pulls, left_out
    from ..field.trip import TripError, load_trip

    loaded = load(args)
    if isinstance(loaded, int):
        return loaded
    trip, pulls, slips = loaded
    out = args.out or Path("results") / trip.name
    if args.inject is not None:
        from ..field.forecast import ForecastError
        from ..field.injections import inject

        try:
            trip = inject(trip, pulls, *args.inject)
        except ForecastError as error:
            print(f"error: {args.trip}: --inject {error}", file=sys.stderr)
            return BAD_INPUT
        pulls, slips = find_pulls(trip)
    try:
        if args.calibrated_on is not None:
            source = load_trip(args.calibrated_on)
            check_model(source)
            source_pulls, source_slips = find_pulls(source)
            check_pulls(source, source_pulls)
            together = fitted_with(source)
            priors = []
        else:
            priors = prepared_priors(trip)
    except TripError as error:
        return bad_input(error)
    try:
        target = prepare(trip, pulls, slips)
        if args.calibrated_on is not None:
            result = cross_trip(prepare(source, source_pulls, source_slips), target, together=together)
            with output_set():   # the row, the table and the plot, or none
                written = write_cross_trip(out, result, target)["json"]
            row = json.loads(written.read_text())
            print(f"{trip.name} predicted with {source.name}'s fit ({result.fit.as_dict()}): steady RMS "
                  f"{row['steady_rms_percent']:.2f} % on {row['pulls']} pulls, every moving sample "
                  f"{row['moving_rms_percent']:.2f} %; TRIPEXPHKLD on {row['tripexphkld_pulls']} of them "
                  f"{_percent(row['tripexphkld_rms_percent'])}")
            print(f"results in {written.parent}")
            return OK
        with tqdm(total=len(pulls), unit="pull", desc=f"{trip.name} forecast", disable=args.no_progress,
                  file=sys.stderr) as bar:
            forecasts = one_pull_ahead(target, priors, lambda done: bar.update(1))
        with output_set():   # the table, the summary and the plot, or none
            files = write_forecast(out, trip.name, trip.title, forecasts, trip)
    except (CalibrationError, KernelError, KeyboardInterrupt) as error:
        return failure_status(error, args.trip)
    from ..field.forecast_outputs import forecast_summary

    summary = forecast_summary(trip.name, forecasts, trip)
    for entry in left_out(trip, all_pulls(trip)[0]):
        print(f"{trip.name}: pull {entry.pull.number} left out: {entry.reason}")
    for key in ("all_pulls", "from_the_6th_pull"):
        block = summary[key]
        if not block["pulls"]:
            print(f"{trip.name} {key.replace('_', ' ')}: no pull to score ({len(forecasts)} in all)")
            continue
        print(f"{trip.name} {key.replace('_', ' ')}: {block['pulls']} pulls, steady RMS "
              f"{block['steady_rms_percent']:.2f} % ({block['steady_rms_kN']:.1f} kN), every moving sample "
              f"{block['moving_rms_percent']:.2f} %, inside the band {block['inside_band_percent']:.0f} %, "
              f"flagged {block['flagged_pulls'] or 'none'}")
    for key, block in summary.get("stroke_medians", {}).items():
        if not block["strokes"]:
            continue
        print(f"{trip.name} {key.replace('_', ' ')} against the data's stroke medians: {block['strokes']} strokes, "
              f"RMS {block['rms_percent']:.2f} % of the hook load ({block['rms_kN']:.1f} kN), "
              f"{block['rms_percent_of_string_weight']:.2f} % of the string's weight")
    prior = ", ".join(f"{name} {entry['mean']:.4g} +/- {entry['sd']:.2g}" if entry["sd"] is not None else
                      f"{name} (none)" for name, entry in summary["prior"].items())
    continued = [data for data in priors if earlier_window(data, target)]
    others = len(priors) > len(continued)
    source = "earlier trips fitted, widened for the change between trips" if others else "the trip file's values"
    print(f"{trip.name}: fitted around a prior ({source}): {prior}; without a prior, 'hookload calibrate' fits "
          "the same strokes")
    if forecasts:
        print(f"{trip.name}: the strokes' ends as the logger reads them, at the last pull: "
              f"{forecasts[-1].ends.describe()}")
    if continued:
        pulls_before = sum(len(data.pulls) for data in continued)
        print(f"{trip.name}: continues the trip file's own log ({pulls_before} pulls before this log begins, fitted "
              "with its pulls; the travelling equipment and sheave efficiency read off both logs' empty block: "
              f"{trip.travelling_weight / 1e3:.1f} kN, {trip.sheave_efficiency:.5f})")
    elif trip.log_replaced and trip.efficiency_from_log:
        print(f"{trip.name}: no pull of the trip file's own log before this log begins: the travelling equipment and "
              f"the sheave efficiency read off this log's empty block ({trip.travelling_weight / 1e3:.1f} kN, "
              f"{trip.sheave_efficiency:.5f}; a window with few empty-block moves reads them less surely, and the "
              "first pulls' forecasts move with them until the fit takes over)")
    print(f"results in {files['csv'].parent}")
    return OK
