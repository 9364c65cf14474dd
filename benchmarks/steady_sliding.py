"""Speed of one steady sliding evaluation (``hookload_physics.linear.steady_sliding``, the unit
of work of field calibration and forecasting) in C, against the Python implementation it
replaced, measured in the same run.

The baseline is the package ``hookload_physics`` of a git revision whose linear.py still has
the Python Newton loop over elements (``--baseline``; by default ``main`` if it has it, else the
parent of the commit that removed it), taken with ``git archive`` into a temporary folder and
imported under another name: its own C library, model and steady_sliding.  Both solve the trip
string of scenarios/trips/F-4.toml (7 in tubing, 2574 m, a 26 deg well) at the bit depths of
its first, middle and last pull, at mid-stroke and pull speed.  Printed per bit depth: the
milliseconds per evaluation of each, their ratio (new / old), the largest relative difference
of the hook loads; then a broomstick in one call (``steady_hook_loads``: many friction factors and
string travels) per evaluation and its ratio to the old evaluation; and what building the
model of one bit depth costs (``hook_load_model``), which the field code does per evaluation.
Outside a git checkout (or without the baseline revision) it says so and measures nothing.

Usage (from the repository root):

    python benchmarks/steady_sliding.py
    python benchmarks/steady_sliding.py --baseline 333e37f

This is a benchmark, not a test: it prints numbers and asserts nothing.  Agreement to the
old implementation is tested in tests/test_steady_sliding.py.
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

from hookload.field.model import STEEL_DENSITY, YOUNGS_MODULUS, hook_load_model, parameters, string_sections
from hookload.field.pulls import find_pulls
from hookload.field.trip import load_trip
from baseline import PACKAGE, git, import_baseline
from timing import per_call
from hookload_physics.linear import steady_hook_loads, steady_sliding

ROOT = Path(__file__).resolve().parents[1]
TRIP = ROOT / "scenarios" / "trips" / "F-4.toml"
PYTHON_LOOP = "def _tension_profile("   # the old per-element Newton loop in linear.py



def baseline_revision(requested: str | None) -> str | None:
    """The revision whose linear.py has the Python loop: ``requested``, or main, or the parent of
    the commit that removed the loop; None if there is none."""
    def has_loop(revision: str) -> bool:
        shown = git("show", f"{revision}:{PACKAGE}/linear.py")
        return shown.returncode == 0 and PYTHON_LOOP in shown.stdout.decode()

    if requested:
        return requested if has_loop(requested) else None
    if has_loop("main"):
        return "main"
    removed = git("log", "-1", "--format=%H", "-S", PYTHON_LOOP, "--", f"{PACKAGE}/linear.py").stdout.decode().strip()
    return f"{removed}^" if removed and has_loop(f"{removed}^") else None


def main() -> None:
    options = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    options.add_argument("--baseline", help="git revision of the Python implementation (default: see above)")
    arguments = options.parse_args()
    if git("rev-parse", "--is-inside-work-tree").returncode != 0:
        print(f"{ROOT} is not a git checkout: the baseline (the Python implementation of an earlier revision) "
              "cannot be taken; nothing measured")
        return
    revision = baseline_revision(arguments.baseline)
    if revision is None:
        print(f"no revision {arguments.baseline or 'main, nor a parent of the change,'} has the Python steady sliding "
              f"loop in {PACKAGE}/linear.py; nothing measured")
        return
    trip = load_trip(TRIP)
    pulls, _ = find_pulls(trip)
    chosen = [pulls[0], pulls[len(pulls) // 2], pulls[-1]]
    with tempfile.TemporaryDirectory(prefix="steady_baseline_") as folder:
        old_physics, old_linear, old_string = import_baseline(revision, Path(folder))
        print(f"steady sliding of {TRIP.relative_to(ROOT)}; baseline: the Python loop of {revision} "
              f"({git('rev-parse', '--short', revision).stdout.decode().strip()})")
        old_times = []
        for pull in chosen:
            depth, travel, speed = pull.bit_depth_start_m, 0.5 * pull.length_m, pull.speed_m_per_s
            new_model = hook_load_model(trip, depth)
            string = old_string.DrillString.from_sections(string_sections(trip, depth), steel_density=STEEL_DENSITY,
                                                          youngs_modulus=YOUNGS_MODULUS, string_top_md=0.0)
            old_model = old_physics.HookLoadModel(parameters(trip, depth), string)
            old_load = old_linear.steady_sliding(old_model, speed, string_travel=travel).hook_load
            new_load = steady_sliding(new_model, speed, string_travel=travel).hook_load
            old_s = per_call(lambda: old_linear.steady_sliding(old_model, speed, string_travel=travel), 3, 3)
            new_s = per_call(lambda: steady_sliding(new_model, speed, string_travel=travel), 200)
            old_times.append(old_s)
            print(f"  bit at {depth:7.1f} m, {new_model.string.count} elements, {speed:.3f} m/s: "
                  f"old {old_s * 1e3:7.3f} ms, new {new_s * 1e3:6.4f} ms, new / old = {new_s / old_s:.5f} "
                  f"({old_s / new_s:.0f}x); hook loads differ by {abs(new_load - old_load) / abs(old_load):.2g} "
                  "relative")
        pull = chosen[0]
        model = hook_load_model(trip, pull.bit_depth_start_m)
        factors = np.linspace(0.0, 0.5, 51)
        travels = np.linspace(0.0, pull.length_m, 20)
        scales = factors[:, None, None] * np.ones(model.annulus_friction_scale.size)
        count = factors.size * travels.size
        batch_s = per_call(lambda: steady_hook_loads(model, pull.speed_m_per_s, 0.0, travels[None, :],
                                                     friction_scale=scales), 1, 3) / count
        print(f"  broomstick in one call ({factors.size} friction factors x {travels.size} string travels, bit at "
              f"{pull.bit_depth_start_m:.1f} m): {batch_s * 1e3:.4f} ms per evaluation, "
              f"{batch_s / old_times[0]:.5f} of the old evaluation")
        build_s = per_call(lambda: hook_load_model(trip, pull.bit_depth_start_m), 10, 3)
        print(f"  building the model of one bit depth (hook_load_model): {build_s * 1e3:.2f} ms, "
              f"{build_s / per_call(lambda: steady_sliding(model, pull.speed_m_per_s), 200):.0f} new evaluations")


if __name__ == "__main__":
    main()
