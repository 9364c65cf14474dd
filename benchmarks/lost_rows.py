"""The overpull flag on logs that lost rows, as a live feed or an export may: each trip's log with
a share of its rows (not its first) dropped at random, three seeds, every stroke forecast one
pull ahead from the pulls before it as `hookload forecast` does, and the strokes flagged counted.
The logs as they are raise no flag (docs/field), so each flag here is a false alarm that the lost
rows alone brought (a stroke's samples, its ends, the fits before it moved); beside it the
statistic's margin on the whole log: how many strokes stand within 10 % of their flag limit.

Usage (from the repository root):

    python benchmarks/lost_rows.py [--share 0.05] [--seeds 3]

This is a benchmark, not a test: it prints numbers and asserts nothing.
"""
from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np

from hookload.field.forecast import one_pull_ahead, prepared, prepared_priors
from hookload.field.logs import log_rows
from hookload.field.trip import load_trip

ROOT = Path(__file__).resolve().parents[1]
NEAR_LIMIT = 0.9   # a stroke whose statistic is at least this share of its limit stands near it


def _flagged(forecasts) -> list[int]:
    return [forecast.pull.number for forecast in forecasts if forecast.flagged]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--share", type=float, default=0.05, help="share of the rows dropped (default: %(default)s)")
    parser.add_argument("--seeds", type=int, default=3, help="random draws per trip (default: %(default)s)")
    args = parser.parse_args()
    totals = {"strokes": 0, "flags": 0}
    for path in sorted((ROOT / "scenarios" / "trips").glob("*.toml")):
        trip = load_trip(path)
        priors = prepared_priors(trip)
        whole = one_pull_ahead(prepared(trip), priors)
        near = sum(f.overpull_N >= NEAR_LIMIT * f.flag_limit_N for f in whole)
        print(f"{trip.name}: {len(whole)} strokes; the whole log flags {len(_flagged(whole))}, "
              f"{near} within {100 * (1 - NEAR_LIMIT):.0f} % of their limit")
        rows = trip.log.time_s.size
        for seed in range(1, args.seeds + 1):
            keep = np.ones(rows, dtype=bool)
            keep[1 + np.random.default_rng(seed).choice(rows - 1, int(args.share * rows), replace=False)] = False
            lost = replace(trip, log=log_rows(trip.log, np.flatnonzero(keep)))
            forecasts = one_pull_ahead(prepared(lost), priors)
            flags = _flagged(forecasts)
            totals["strokes"] += len(forecasts)
            totals["flags"] += len(flags)
            print(f"  {100 * args.share:.0f} % of the rows lost (seed {seed}): {len(forecasts)} strokes, flagged "
                  + (", ".join(f"stroke {number}" for number in flags) if flags else "none"))
    per_100 = 100.0 * totals["flags"] / totals["strokes"] if totals["strokes"] else float("nan")
    print(f"all trips: {totals['flags']} flags on {totals['strokes']} strokes of logs that lost "
          f"{100 * args.share:.0f} % of their rows, {per_100:.1f} per 100 strokes (target 1)")


if __name__ == "__main__":
    main()
