"""Speed of the steady model built once per trip (``hookload.field.model.SteadyModel``: the
well, fluid and string of a trip made once, any bit depth's string made in C, the tables passed
as numbers) against the field code of an earlier revision, which made the model of every bit
depth anew (``parameters()`` as text, parsed back in C, the string discretised and copied),
measured in the same run.

The baseline is the package ``hookload_physics`` of a git revision (``--baseline``; by default
the parent of the first commit with the closed-form steady tensions), taken with ``git archive``
into a temporary folder and imported under another name beside today's (see baseline.py); its
model of a bit depth is made as the field code of that revision made it (``hook_load_model``:
the HookLoad parameters of the trip with the survey and annulus tables as text, the string of
its sections).  Both solve the trip string of scenarios/trips/F-4.toml (7 in tubing, a 26 deg
well) at pull speed.  Printed, each against its target (the issue's, measured on a quiet
machine; compare the ratios of one run, the machine here is shared):

- one steady evaluation at a bit depth not evaluated before, with the model built once
  (``SteadyModel.hook_load``), against the old model of that bit depth built and solved;
- the solve alone: one steady sliding state of a model already made, in C (many string travels of
  one bit depth in one call, per point) and through ``steady_sliding`` (one call from Python);
- a broomstick of 40 bit depths, pulling and lowering (80 points), in one call (``SteadyModel.hook_loads``)
  against 40 old models each solved twice;
- where the time goes: the geometry passes of a solution (``SlidingState.geometry_passes``), the
  cost of one pass, of making a bit depth's string in C (many bit depths in one call, less the
  solve) and of the call from Python;
- the largest relative difference of today's hook loads from the baseline's over the broomstick.

Outside a git checkout (or without the baseline revision) it says so and measures nothing.

Usage (from the repository root):

    python benchmarks/steady_model.py
    python benchmarks/steady_model.py --baseline 5310e3e

This is a benchmark, not a test: it prints numbers and asserts nothing.  Agreement with the model
of each bit depth is tested in tests/test_steady_sliding.py.
"""
from __future__ import annotations

import argparse
import itertools
import tempfile
from pathlib import Path

import numpy as np

from hookload.field.model import (STEEL_DENSITY, YOUNGS_MODULUS, SteadyModel, hook_load_model, parameters,
                                  steady_model, string_sections)
from hookload.field.pulls import find_pulls
from hookload.field.trip import load_trip
from baseline import PACKAGE, git, import_baseline
from timing import interleaved, per_call
from hookload_physics.linear import steady_sliding

ROOT = Path(__file__).resolve().parents[1]
TRIP = ROOT / "scenarios" / "trips" / "F-4.toml"
CLOSED_FORM = "steady_mean_tension"   # the closed-form steady tensions in kernel.c
TARGETS_MS = {"new bit depth": 0.05, "solve": 0.01, "broomstick": 2.0}
DEPTHS = 40


def baseline_revision(requested: str | None) -> str | None:
    """``requested``, or the parent of the first commit with the closed-form steady tensions;
    None if there is none."""
    if requested:
        return requested if git("rev-parse", "--verify", "--quiet", f"{requested}^{{commit}}").returncode == 0 else None
    added = git("log", "--reverse", "--format=%H", "-S", CLOSED_FORM, "--", f"{PACKAGE}/kernel.c")
    first = added.stdout.decode().split()
    return f"{first[0]}^" if first else None


def against_target(name: str, seconds: float) -> str:
    """The time in ms against its target: met, or missed by how much."""
    target = TARGETS_MS[name]
    ms = seconds * 1e3
    verdict = "met" if ms <= target else f"missed by {ms / target:.1f}x"
    return f"{ms:.4f} ms (target <= {target:g} ms: {verdict})"


def main() -> None:
    options = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    options.add_argument("--baseline", help="git revision of the field code that built a model per bit depth "
                                            "(default: see above)")
    arguments = options.parse_args()
    if git("rev-parse", "--is-inside-work-tree").returncode != 0:
        print(f"{ROOT} is not a git checkout: the baseline (the physics of an earlier revision) cannot be taken; "
              "nothing measured")
        return
    revision = baseline_revision(arguments.baseline)
    if revision is None:
        print(f"no revision {arguments.baseline or 'before the closed-form steady tensions'} to compare with; "
              "nothing measured")
        return
    trip = load_trip(TRIP)
    pulls, _ = find_pulls(trip)
    deepest_pull = max(pulls, key=lambda pull: pull.bit_depth_start_m)
    shallowest = min(pull.bit_depth_start_m for pull in pulls)
    speed = deepest_pull.speed_m_per_s
    friction = trip.friction
    with tempfile.TemporaryDirectory(prefix="steady_model_baseline_") as folder:
        old_physics, old_linear, old_string = import_baseline(revision, Path(folder))

        def old_model(depth: float):
            string = old_string.DrillString.from_sections(string_sections(trip, depth), steel_density=STEEL_DENSITY,
                                                          youngs_modulus=YOUNGS_MODULUS, string_top_md=0.0)
            return old_physics.HookLoadModel(parameters(trip, depth), string)

        def old_load(depth: float, travel: float, velocity: float) -> float:
            return old_linear.steady_sliding(old_model(depth), velocity, string_travel=travel).hook_load

        print(f"steady model of {TRIP.relative_to(ROOT)} built once; baseline: a model per bit depth, as at {revision} "
              f"({git('rev-parse', '--short', revision).stdout.decode().strip()})")
        model = steady_model(trip, trip.deepest_bit_depth)
        built = per_call(lambda: SteadyModel(trip, model.hole), 5, 3)
        deepest = deepest_pull.bit_depth_start_m
        fresh = itertools.count()

        def new_depth() -> float:
            return deepest - 1e-3 * (next(fresh) % 100_000)   # a bit depth not evaluated just before

        old_s = per_call(lambda: old_load(new_depth(), 0.0, speed), 20)
        count = 500
        travels = np.linspace(0.0, deepest_pull.length_m, count)
        length, top = model.top_section(deepest)
        scale = model.friction_scale(friction)
        lengths, tops = model.top_section(deepest - 1e-3 * np.arange(count))
        new_s, solve_c, strings_c = (seconds / points for seconds, points in zip(interleaved(
            [(lambda: model.hook_load(new_depth(), 0.0, speed, friction), 200),
             (lambda: model.strings.hook_loads(length, top, speed, 0.0, travels, scale), 1),
             (lambda: model.strings.hook_loads(lengths, tops, speed, 0.0, travels, scale), 1)], 15), (1, count, count)))
        made = old_model(deepest)
        today = hook_load_model(trip, deepest)
        solve_python = per_call(lambda: steady_sliding(today, speed), 200)
        solve_old = per_call(lambda: old_linear.steady_sliding(made, speed), 200)
        state = steady_sliding(today, speed)
        depths = np.linspace(deepest, shallowest, DEPTHS)
        velocities = np.array([speed, -speed])
        broomstick_s = per_call(lambda: model.hook_loads(depths[:, None], 0.0, velocities[None, :], friction), 3, 5)

        def old_broomstick():
            for depth in depths:
                made = old_model(depth)
                for velocity in velocities:
                    old_linear.steady_sliding(made, velocity)

        old_broomstick_s = per_call(old_broomstick, 1, 3)
        new_loads = model.hook_loads(depths[:, None], 0.0, velocities[None, :], friction)
        old_loads = np.array([[old_linear.steady_sliding(old_model(depth), velocity).hook_load
                               for velocity in velocities] for depth in depths])
        difference = float(np.max(np.abs(new_loads - old_loads) / np.abs(old_loads)))
        print(f"  one evaluation at a new bit depth (bit near {deepest:.1f} m, {today.string.count} elements, "
              f"{speed:.3f} m/s): {against_target('new bit depth', new_s)}; old (model built, solved) "
              f"{old_s * 1e3:.3f} ms, new / old = {new_s / old_s:.3f} ({old_s / new_s:.1f}x)")
        print(f"  the solve alone: in C {against_target('solve', solve_c)} ({count} string travels of one bit depth "
              f"in one call, per point); steady_sliding from Python {solve_python * 1e3:.4f} ms; old steady_sliding "
              f"{solve_old * 1e3:.4f} ms, new / old = {solve_python / solve_old:.3f}")
        print(f"  broomstick of {DEPTHS} bit depths ({depths[0]:.0f} to {depths[-1]:.0f} m), pulling and lowering, in "
              f"one call: {against_target('broomstick', broomstick_s)}; old ({DEPTHS} models, each solved twice) "
              f"{old_broomstick_s * 1e3:.2f} ms, new / old = {broomstick_s / old_broomstick_s:.3f} "
              f"({old_broomstick_s / broomstick_s:.0f}x); hook loads differ by at most {difference:.2g} relative")
        per_point = broomstick_s / (DEPTHS * velocities.size)
        print(f"  where the time goes: a solution takes {state.geometry_passes} geometry passes (the element loads at "
              f"the displacements, then every tension in closed form from the bit up, until the displacements move by "
              f"at most 1e-8 (1 m + the string's length)), {solve_c / state.geometry_passes * 1e6:.1f} us a pass, "
              f"{solve_c / state.geometry_passes / today.string.count * 1e9:.0f} ns an element; making a bit depth's "
              f"string in C {(strings_c - solve_c) * 1e6:.1f} us ({count} bit depths in one call, less the solve), "
              f"the call from Python {(new_s - strings_c) * 1e6:.1f} us; a broomstick point {per_point * 1e6:.1f} us; "
              f"building the steady model once {built * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
