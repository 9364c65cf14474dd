"""How well the diagnosis of restrictions does on the Volve trips, against the targets of its
issue: restrictions of each kind (ledge, key seat, tight hole, cuttings bed, sticking) of 100 kN
spanning 2-3 log samples injected one at a time at random depths or strokes (fixed seed) into
each trip's log (:mod:`hookload.field.diagnosis_injections`), and the friction trend on a rise
of the factor injected at every fifth pull; then the logs as they are.

Targets: the kind right on at least 90 % of the injections (undecided counted as wrong); the
hole depth within 2 m on the 1-3 s logs and within half a joint on the 10 s logs; a restriction
fixed in the hole named as such by the second stroke that meets it; at most 1 false diagnosis
per 100 strokes of the logs as they are; a 20 % rise of friction over 10 pulls found within 5
pulls of its start, and no trend alarm on the logs as they are.  Where one is missed the line
says by how much.

With ``--signatures simulated`` the restrictions are simulated by the dynamic model on each
trip's well and string (:mod:`hookload.field.diagnosis_dynamics`: the stroke replayed with the
restriction as a zone of the model and without it, the difference added to the log) instead of
drawn; the kind named is then counted over every injection and over those whose simulated load
spans two or more log samples (the targets' condition).

Usage (from the repository root):

    python benchmarks/diagnosis.py [--count N] [--signatures drawn|simulated] [--trips NAME ...]

This is a benchmark, not a test: it prints numbers and asserts nothing.
"""
from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from hookload.field.diagnosis import FIXED_KINDS, KINDS
from hookload.field.diagnosis_dynamics import Simulated
from hookload.field.diagnosis_report import depth_target_m, joint_length_m
from hookload.field.diagnosis_injections import score
from hookload.field.forecast import PullPredictions, load_priors, one_pull_ahead, prepare
from hookload.field.friction_trend import BASELINE_PULLS, best_detection, friction_trend, with_friction_rise
from hookload.field.pulls import find_pulls
from hookload.field.trip import load_trip

ROOT = Path(__file__).resolve().parents[1]
RISES = (0.2, 0.5, 1.0, 2.0, 3.0, 5.0)   # rises of the factor over 10 pulls tried, as fractions
RISE_PULLS, WITHIN_PULLS = 10, 5
BOUND_FALSE_ALARM = 0.01   # the chance of an alarm on a trip without the rise that the bound allows


def _verdict(passed: bool, miss: str) -> str:
    return "meets the target" if passed else f"MISSED: {miss}"


def _trend_delays(data, model, base: float, rise: float) -> list[int | None]:
    delays = []
    for start in range(BASELINE_PULLS, len(data.pulls) - RISE_PULLS + 1, 5):
        alarm = friction_trend(with_friction_rise(data, start, rise, RISE_PULLS, base, model), [], model).alarm
        delays.append(None if alarm is None else alarm - data.pulls[start].number)
    return delays


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=20, help="injections per kind and trip (default: %(default)s)")
    parser.add_argument("--signatures", choices=("drawn", "simulated"), default="drawn",
                        help="the restrictions' loads drawn or simulated by the dynamic model (default: %(default)s)")
    parser.add_argument("--trips", nargs="*", help="trip names (default: every trip file)")
    args = parser.parse_args()
    totals = {"right": 0, "all": 0, "false": 0, "strokes": 0, "spanning": 0, "spanning_right": 0}
    paths = sorted((ROOT / "scenarios" / "trips").glob("*.toml"))
    for path in [p for p in paths if not args.trips or p.stem in args.trips]:
        started = time.perf_counter()
        trip = load_trip(path)
        pulls, slips = find_pulls(trip)
        data = prepare(trip, pulls, slips)
        forecasts = one_pull_ahead(data, [prepare(prior, *find_pulls(prior)) for prior in load_priors(trip)])
        interval, joint, depth_target = trip.log_interval_s, joint_length_m(trip), depth_target_m(trip)
        simulated = Simulated() if args.signatures == "simulated" else None
        scored = score(trip, forecasts, KINDS, args.count, signature_of=simulated)
        print(f"{trip.name}: {len(forecasts)} strokes, {interval:.0f} s log, joints {joint:.2f} m "
              f"({'lowering' if trip.lowering else 'pulling'})")
        kinds = [k for k in KINDS if any(o.restriction.kind == k for o in scored.outcomes)]
        missing = [k for k in KINDS if k not in kinds]
        print(f"  injected: {len(scored.outcomes)} ({args.count} a kind"
              + (f"; none of {', '.join(missing)}: the trip's well or strokes cannot have it" if missing else "")
              + ")")
        if scored.outcomes:
            right = scored.right_percent
            short = f"{90.0 - right:.0f} points short"
            print(f"  kind right {right:.0f} % (target 90 %): {_verdict(right >= 90.0, short)}")
            if simulated is not None:
                spanning = [o for o in scored.outcomes if simulated.span(o.restriction) >= 2]
                named = sum(o.named == o.restriction.kind for o in spanning)
                print(f"  simulated loads spanning two or more samples at half their size or more: {len(spanning)} of "
                      f"{len(scored.outcomes)} ("
                      + ", ".join(f"{k} {sum(o.restriction.kind == k for o in spanning)}" for k in kinds)
                      + (f"); kind right on those {100.0 * named / len(spanning):.0f} %" if spanning else ")"))
                totals["spanning"] += len(spanning)
                totals["spanning_right"] += named
            named = ["kind \\ named", *(k[:8] for k in (*KINDS, 'undecided'))]
            print("    " + " ".join(f"{n:>12}" if i == 0 else f"{n:>9}" for i, n in enumerate(named)))
            for kind, row in scored.confusion().items():
                print("    " + f"{kind:>12}" + " ".join(f"{row[n]:>9}" for n in (*KINDS, "undecided")))
            errors = scored.depth_errors()
            if errors.size:
                within = 100.0 * float(np.mean(errors <= depth_target))
                beyond = f"{np.percentile(errors, 90) - depth_target:.1f} m beyond at the 90th percentile"
                print(f"  hole depth of the nearest candidate: median {np.median(errors):.2f} m, 95th percentile "
                      f"{np.percentile(errors, 95):.2f} m over {errors.size} named or undecided fixed restrictions "
                      f"with candidates; within {depth_target:.1f} m: {within:.0f} % "
                      f"({_verdict(within >= 90.0, beyond)})")
                counts = [o.candidates for o in scored.outcomes if o.restriction.kind in FIXED_KINDS and o.candidates]
                print(f"  candidates left per fixed restriction: median {np.median(counts):.0f} (one joint apart where "
                      "the joints repeat)")
            fixed = [o for o in scored.outcomes if o.restriction.kind in FIXED_KINDS]
            if fixed:
                second, twice = scored.fixed_by_second()
                every, _ = scored.fixed_by_second(met_twice=False)
                reached = [o.strokes_to_fixed for o in fixed if o.strokes_to_fixed is not None]
                kind = [o.strokes_to_right for o in fixed if o.strokes_to_right is not None]
                print(f"  said fixed in the hole by the second stroke that meets it: {second:.0f} % of the {twice} "
                      f"that two strokes or more meet ({_verdict(second >= 90.0, f'{90.0 - second:.0f} points short')}"
                      f"; {every:.0f} % of all {len(fixed)}; said so at all: {len(reached)}, median stroke "
                      f"{np.median(reached) if reached else math.nan:.0f}; its kind named right: {len(kind)}, median "
                      f"stroke {np.median(kind) if kind else math.nan:.0f})")
            totals["right"] += sum(o.named == o.restriction.kind for o in scored.outcomes)
            totals["all"] += len(scored.outcomes)
        print(f"  the log as it is: {scored.false_strokes} stroke(s) of {scored.strokes} under a named diagnosis, "
              f"{scored.false_per_100:.1f} per 100 (target 1): "
              f"{_verdict(scored.false_per_100 <= 1.0, f'{scored.false_per_100 - 1.0:.1f} per 100 over')}")
        totals["false"] += scored.false_strokes
        totals["strokes"] += scored.strokes
        model = PullPredictions()
        clean = friction_trend(data, forecasts, model)
        print(f"  friction ({clean.parameter}) per pull: baseline {clean.baseline[0]:.4f} +/- {clean.baseline[1]:.4f}; "
              f"the log as it is: {'no alarm' if clean.alarm is None else f'ALARM at pull {clean.alarm}'}")
        found = {}
        for rise in RISES:
            delays = _trend_delays(data, model, clean.baseline[0], rise)
            if not delays:
                break
            found[rise] = delays
            if all(d is not None and d <= WITHIN_PULLS for d in delays):
                break
        if found:
            twenty = found[RISES[0]]
            soon = [d for d in twenty if d is not None and d <= WITHIN_PULLS]
            missed = "not found" if not soon else "some starts missed"
            delays = "; ".join(f"{100 * r:.0f} %: delays {['-' if d is None else d for d in ds]}" for r, ds in found.items())
            print(f"  a 20 % rise over {RISE_PULLS} pulls at {len(twenty)} starts: found within {WITHIN_PULLS} pulls at "
                  f"{len(soon)} ({_verdict(len(soon) == len(twenty), missed)}); {delays}")
            bound = best_detection(clean.baseline[0], clean.baseline[1], RISES[0], RISE_PULLS, WITHIN_PULLS,
                                   BOUND_FALSE_ALARM)
            print(f"  the best any test can do at this scatter (the rise's start and shape known, "
                  f"{100 * BOUND_FALSE_ALARM:.0f} % false alarms): a 20 % rise found by its {WITHIN_PULLS}th pull "
                  f"with probability {100 * bound:.0f} %")
        else:
            print(f"  no trend rise injected: fewer than {BASELINE_PULLS + RISE_PULLS} pulls")
        print(f"  {time.perf_counter() - started:.0f} s")
    if totals["all"]:
        print(f"all trips: kind right {100.0 * totals['right'] / totals['all']:.0f} % of {totals['all']} injections; "
              f"{totals['false']} of {totals['strokes']} strokes falsely diagnosed "
              f"({100.0 * totals['false'] / totals['strokes']:.1f} per 100)")
    if totals["spanning"]:
        print(f"all trips, simulated loads spanning two or more samples: kind right "
              f"{100.0 * totals['spanning_right'] / totals['spanning']:.0f} % of {totals['spanning']}")


if __name__ == "__main__":
    main()
