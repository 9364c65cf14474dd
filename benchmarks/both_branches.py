"""What a well's two branches say of its friction and its string's weight: for each well whose
tubing was pulled out and run back in (F-4's 7 in tubing, F-7's 7 5/8 in tubing), the cased-hole
factor and the tubing's mass per metre fitted together on the pick-up loads of the trip out and
the slack-off loads of the trip in (``calibrate`` with the other trip ``together``, the tubing
marked ``fitted_mass`` in both), with the sheave efficiency each trip reads off its own empty block
(as the trip files have it) and with one efficiency for the rig (the median of every trip's).
Where a factor stays outside the published range (0.10-0.40, Johancsik et al. 1984) with the
weight fitted, the weight is not what holds it there.

Usage (from the repository root):

    python benchmarks/both_branches.py

This is a benchmark, not a test: it prints numbers and asserts nothing.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from hookload.field.calibration import SECTION_MASS, calibrate
from hookload.field.forecast import prepare
from hookload.field.pulls import find_pulls
from hookload.field.trip import load_trip

ROOT = Path(__file__).resolve().parents[1]
TRIPS = ROOT / "scenarios" / "trips"
PAIRS = (("F-4", "F-4_tripin", "7 in tubing"), ("F-7", "F-7_tripin", "7 5/8 in tubing"))
FIT = ("cased_hole", SECTION_MASS)


def _marked(trip, tubing: str, efficiency: float | None):
    """The trip with only ``tubing`` marked ``fitted_mass`` and, if given, that sheave efficiency."""
    string = [replace(section, fitted_mass=section.name == tubing) for section in trip.string]
    trip = replace(trip, string=string, calibrate=FIT)
    return trip if efficiency is None else replace(trip, sheave_efficiency=efficiency)


def _fit(out, into, tubing: str, efficiency: float | None) -> str:
    out, into = _marked(out, tubing, efficiency), _marked(into, tubing, efficiency)
    pulls, slips = find_pulls(out)
    other = prepare(into, *find_pulls(into))
    fit = calibrate(out, pulls, FIT, together=[other])
    errors = fit.standard_errors
    return (f"cased_hole {fit.values['cased_hole']:.3f} +/- {errors['cased_hole']:.3f}, {tubing} "
            f"{fit.values[SECTION_MASS]:.2f} +/- {errors[SECTION_MASS]:.2f} kg/m, residual RMS "
            f"{fit.rms_N / 1e3:.1f} kN over {len(fit.measured)} + {len(other.pulls)} strokes")


def main() -> None:
    every = [load_trip(path) for path in sorted(TRIPS.glob("*.toml"))]
    rig = float(np.median([trip.sheave_efficiency for trip in every]))
    for out_name, in_name, tubing in PAIRS:
        out, into = load_trip(TRIPS / f"{out_name}.toml"), load_trip(TRIPS / f"{in_name}.toml")
        plain = next(s.linear_mass_kg_per_m for s in out.string if s.name == tubing)
        print(f"{out_name} pulled and {in_name} run in ({tubing}, plain body {plain:.2f} kg/m):")
        print(f"  each trip's own sheave efficiency ({out.sheave_efficiency:.5f} out, {into.sheave_efficiency:.5f} "
              f"in): {_fit(out, into, tubing, None)}")
        print(f"  one for the rig ({rig:.5f}, the median of {len(every)} trips'): {_fit(out, into, tubing, rig)}")


if __name__ == "__main__":
    main()
