"""A later window of a trip, forecast one pull ahead in the two ways the earlier window can enter:
continued (its pulls in the fit with every value shared and in the flags' scatter, both windows
read with the drawworks they give together: what ``hookload forecast TRIP --log LATER`` does) or
as another trip's prior (its fit widened by the trip-to-trip prior, the later window's scatter
and drawworks its own alone).  F-4's single log is cut at the slips period before its 14th, 21st
and 28th pulls (a third, half and two thirds of its 41), the parts' drawworks read off each part
alone for the second way.

Usage (from the repository root):

    python benchmarks/later_window.py

This is a benchmark, not a test: it prints numbers and asserts nothing.
"""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from hookload.field.drawworks import efficiency_from_empty_block, empty_block
from hookload.field.forecast import FIRST_SCORED_PULL, one_pull_ahead, prepare
from hookload.field.injections import flag_score
from hookload.field.later_windows import cut_before, split_trip
from hookload.field.pulls import find_pulls
from hookload.field.trip import load_trip

ROOT = Path(__file__).resolve().parents[1]
CUTS = (13, 20, 27)   # pulls before the cut


def _own_drawworks(trip):
    """The trip with the travelling equipment and sheave efficiency its own log's empty block gives."""
    block = empty_block(trip)
    return replace(trip, travelling_weight=block.at_rest_N,
                   sheave_efficiency=efficiency_from_empty_block(block, trip.number_of_lines, trip.hook_load_sensor))


def _scores(later, forecasts) -> str:
    errors = np.array([f.error_N / f.measured_N for f in forecasts])
    first = forecasts[:FIRST_SCORED_PULL - 1]
    flags = flag_score(later, forecasts)
    return (f"from its {FIRST_SCORED_PULL}th pull {100 * math.sqrt(np.mean(errors[FIRST_SCORED_PULL - 1:] ** 2)):.2f} %; "
            f"first {len(first)} pulls RMS {math.sqrt(np.mean([f.error_N ** 2 for f in first])) / 1e3:.1f} kN, "
            f"band +/- {np.median([f.band_N for f in first]) / 1e3:.0f} kN; found 100 kN over 2+ samples "
            f"{flags.spanning(100e3, 2):.0f} %, 50 kN over 3+ {flags.spanning(50e3, 3):.0f} %; false alarms "
            f"{flags.false_alarms_per_100:.1f} per 100 strokes")


def main() -> None:
    trip = load_trip(ROOT / "scenarios" / "trips" / "F-4.toml")
    pulls, _ = find_pulls(trip)
    for cut in CUTS:
        earlier, later = split_trip(trip, cut_before(pulls, cut))
        continued = one_pull_ahead(prepare(later, *find_pulls(later)), [prepare(earlier, *find_pulls(earlier))])
        other = _own_drawworks(replace(earlier, path=earlier.path.with_name("another_trip.toml")))
        alone = _own_drawworks(later)
        apart = one_pull_ahead(prepare(alone, *find_pulls(alone)), [prepare(other, *find_pulls(other))])
        print(f"F-4 cut after pull {cut}: sheave efficiency read off the whole log {trip.sheave_efficiency:.5f}, "
              f"off the earlier part alone {other.sheave_efficiency:.5f}, off the later part alone "
              f"{alone.sheave_efficiency:.5f}; travelling equipment {trip.travelling_weight / 1e3:.1f}, "
              f"{other.travelling_weight / 1e3:.1f}, {alone.travelling_weight / 1e3:.1f} kN")
        print(f"F-4 cut after pull {cut} ({len(continued)} pulls later): continued: {_scores(later, continued)}")
        print(f"F-4 cut after pull {cut}: as another trip's prior: {_scores(alone, apart)}")


if __name__ == "__main__":
    main()
