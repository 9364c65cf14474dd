"""Speed of the dynamic model with the survey by minimum curvature between stations (kernel.c,
``survey_arc``) against the linear interpolation of inclination and azimuth it replaced,
measured in the same run, and what the change does to the Volve trips' loads.

The baseline is the package ``hookload_physics`` of a git revision whose kernel.c still
interpolates linearly (``--baseline``; by default the parent of the commit that brought in the
arcs, else ``main`` if it interpolates linearly), taken with ``git archive`` into a temporary
folder and imported under another name, with its own C library.  Both replay the same pulls of
the trip (``--trip``, default scenarios/trips/F-4.toml: its first, middle and last pulls and
three between) through ``hookload.field.replay.simulate_pull``, one model then the other,
``--repeat`` times.  Printed per pull: the seconds of each (the best of its replays), their
ratio (new / old), the ratio of the time stepping in C alone (``HookLoadModel.advance`` over
1 s of sliding at the pull's speed, the least CPU time of 9, the models in turn, which a
machine shared with other work disturbs less than wall time), the largest difference of the
predicted hook loads (kN and relative), and the steady pulling load at mid-stroke by both
(``steady_sliding``) with their relative difference; then the totals and their ratios.
Outside a git checkout (or without the baseline revision) it says so and measures nothing.

Usage (from the repository root):

    python benchmarks/survey_interpolation.py
    python benchmarks/survey_interpolation.py --trip scenarios/trips/F-9.toml

This is a benchmark, not a test: it prints numbers and asserts nothing.  The arcs are tested in
tests/test_physics.py.
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from hookload.field import replay
from hookload.field.model import STEEL_DENSITY, YOUNGS_MODULUS, hook_load_model, parameters, string_sections
from hookload.field.pulls import find_pulls
from hookload.field.trip import load_trip
from baseline import PACKAGE, git, import_baseline
from hookload_physics.linear import steady_sliding

ROOT = Path(__file__).resolve().parents[1]
ARCS = "static void survey_arc("   # the minimum curvature evaluation in kernel.c



def baseline_revision(requested: str | None) -> str | None:
    """The revision whose kernel.c interpolates linearly: ``requested``, or the parent of the
    commit that brought in the arcs, or main; None if there is none."""
    def linear(revision: str) -> bool:
        shown = git("show", f"{revision}:{PACKAGE}/kernel.c")
        return shown.returncode == 0 and ARCS not in shown.stdout.decode()

    if requested:
        return requested if linear(requested) else None
    added = git("log", "-1", "--format=%H", "-S", ARCS, "--", f"{PACKAGE}/kernel.c").stdout.decode().strip()
    if added and linear(f"{added}^"):
        return f"{added}^"
    return "main" if linear("main") else None


def _replayed(trip, pull, build) -> tuple[float, np.ndarray]:
    """Seconds of one replay of ``pull`` with models made by ``build``, and its loads."""
    replay.hook_load_model = build
    try:
        started = time.perf_counter()
        loads = replay.simulate_pull(trip, pull)
        return time.perf_counter() - started, loads
    finally:
        replay.hook_load_model = hook_load_model


def timed_pull(trip, pull, builds: dict, repeat: int) -> dict[str, tuple[float, np.ndarray]]:
    """The best of ``repeat`` replays of ``pull`` by each of ``builds`` (name -> model maker),
    taken in turn so that a change of the machine's load falls on both, and the loads."""
    best = {name: (float("inf"), None) for name in builds}
    for _ in range(repeat):
        for name, build in builds.items():
            seconds, loads = _replayed(trip, pull, build)
            best[name] = (min(best[name][0], seconds), loads)
    return best


def stepping_cpu_s(models: dict, speed: float, repeat: int = 9) -> dict[str, float]:
    """The least CPU seconds (of ``repeat``, taken in turn) that each model's time stepping in C
    takes for 1 s of sliding at ``speed`` (m/s), from a string already set moving."""
    for model in models.values():
        model.advance(0.5, speed, 0.0, 0.0)
    best = {name: float("inf") for name in models}
    for _ in range(repeat):
        for name, model in models.items():
            started = time.process_time()
            model.advance(1.0, speed, 0.0, 0.0)
            best[name] = min(best[name], time.process_time() - started)
    return best


def main() -> None:
    options = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    options.add_argument("--baseline", help="git revision with the linear interpolation (default: see above)")
    options.add_argument("--trip", type=Path, default=ROOT / "scenarios" / "trips" / "F-4.toml")
    options.add_argument("--repeat", type=int, default=3, help="replays of each pull by each model (default: 3)")
    arguments = options.parse_args()
    if git("rev-parse", "--is-inside-work-tree").returncode != 0:
        print(f"{ROOT} is not a git checkout: the baseline cannot be taken; nothing measured")
        return
    revision = baseline_revision(arguments.baseline)
    if revision is None:
        print(f"no revision {arguments.baseline or 'main, nor a parent of the change,'} interpolates the survey "
              f"linearly in {PACKAGE}/kernel.c; nothing measured")
        return
    trip = load_trip(arguments.trip)
    pulls, _ = find_pulls(trip)
    chosen = [pulls[round(k * (len(pulls) - 1) / 5)] for k in range(6)]
    with tempfile.TemporaryDirectory(prefix="survey_baseline_") as folder:
        old_physics, old_linear, old_string = import_baseline(revision, Path(folder))

        def old_model(trip, bit_depth, friction=None, **extra):
            string = old_string.DrillString.from_sections(string_sections(trip, bit_depth),
                                                          steel_density=STEEL_DENSITY, youngs_modulus=YOUNGS_MODULUS,
                                                          string_top_md=0.0)
            return old_physics.HookLoadModel({**parameters(trip, bit_depth, friction), **extra}, string)

        print(f"{arguments.trip.relative_to(ROOT) if arguments.trip.is_relative_to(ROOT) else arguments.trip}: "
              f"{len(chosen)} pulls replayed; baseline: the linear interpolation of {revision} "
              f"({git('rev-parse', '--short', revision).stdout.decode().strip()})")
        totals = {"old": 0.0, "new": 0.0, "old stepping": 0.0, "new stepping": 0.0}
        _replayed(trip, chosen[0], old_model)   # each library loaded (or built) first
        _replayed(trip, chosen[0], hook_load_model)
        for pull in chosen:
            timed = timed_pull(trip, pull, {"old": old_model, "new": hook_load_model}, arguments.repeat)
            (old_s, old_loads), (new_s, new_loads) = timed["old"], timed["new"]
            totals["old"] += old_s
            totals["new"] += new_s
            worst = float(np.max(np.abs(new_loads - old_loads)))
            travel, speed = 0.5 * pull.length_m, pull.speed_m_per_s
            old_steady = old_linear.steady_sliding(old_model(trip, pull.bit_depth_start_m), speed,
                                                   string_travel=travel).hook_load
            new_steady = steady_sliding(hook_load_model(trip, pull.bit_depth_start_m), speed,
                                        string_travel=travel).hook_load
            stepping = stepping_cpu_s({"old": old_model(trip, pull.bit_depth_start_m),
                                       "new": hook_load_model(trip, pull.bit_depth_start_m)}, speed)
            totals["old stepping"] += stepping["old"]
            totals["new stepping"] += stepping["new"]
            print(f"  pull {pull.number:3d}, bit at {pull.bit_depth_start_m:7.1f} m: old {old_s:.3f} s, "
                  f"new {new_s:.3f} s, new / old = {new_s / old_s:.2f} (the stepping in C alone "
                  f"{stepping['new'] / stepping['old']:.2f}); replayed loads differ by at most {worst / 1e3:.3f} kN "
                  f"({worst / np.max(np.abs(old_loads)):.2g} of the largest); steady pulling load "
                  f"{new_steady / 1e3:.2f} kN, {(new_steady - old_steady) / old_steady:+.3%} from the old")
        print(f"  all {len(chosen)} pulls: old {totals['old']:.2f} s, new {totals['new']:.2f} s, "
              f"new / old = {totals['new'] / totals['old']:.2f}; the stepping in C alone (CPU s of 1 s of sliding "
              f"per pull) old {totals['old stepping']:.3f} s, new {totals['new stepping']:.3f} s, new / old = "
              f"{totals['new stepping'] / totals['old stepping']:.2f}")


if __name__ == "__main__":
    main()
