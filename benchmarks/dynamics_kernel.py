"""Speed of the dynamic model's time stepping with the elements' geometry kept between steps
(``geometry_refresh_distance``, kernel.c ``element_geometry``) against the kernel of a git revision
measured in the same run, and the error the kept geometry makes against the exact evaluation.

The case: scenarios/trips/F-4.toml's well, mud and 7 in tubing, 2500 m of it as 250 elements (the
bit at 2500 m), pulled at 0.5 m/s with 1 ms steps (``max_internal_step``), from the string hanging
at rest: ``--seconds`` of pulling after 0.5 s of starting, stepped by ``HookLoadModel.advance`` in
C alone.  The models are timed in turn (the least CPU time of ``--repeat`` rounds, which a machine
shared with other work disturbs less than wall time): the baseline, the package
``hookload_physics`` of ``--baseline`` (default ``main``; taken with ``git archive`` and imported
under another name with its own C library, see baseline.py), and today's at each refresh distance
of ``--distances`` (0, the default, evaluates every element's geometry every step it has moved).
Printed for each: nanoseconds per element-step, the ratio to the baseline, and against the target of
25 ns per element-step; then where a step's time goes with the geometry evaluated every step and
kept (0.1 m): the element loads, computed alone at the pulled state, and the rest (the friction
problem and the update), each timed in turn with the steps.

The error of each distance against today's exact evaluation (distance 0), as the largest
difference of the hook load (N, and relative to the largest hook load) over:
- the F-4 case above (a field-like trace in a well of 3-D minimum curvature arcs);
- scenarios/field_mme2012_one_stand.toml (one stand out of a J-well, 64 s at its internal step,
  the block driven by its profile): how far each of its hook-load regression checks' quantities
  (the RMS error, the mean while pulling and at rest, the break-away peak) moves, beside the check's
  tolerance, and whether the distance keeps them far below (under a tenth of) the tolerances;
- the laboratory test 1 (scenarios/test01_20Hz.toml), whose well is straight (one inclination): its
  elements have no geometry to keep, and the difference is zero.
Today's distance 0 against the baseline (the normal force as one square root in place of hypot)
is printed the same way.

Usage (from the repository root):

    python benchmarks/dynamics_kernel.py
    python benchmarks/dynamics_kernel.py --seconds 4 --repeat 5 --distances 0 0.01 0.1

This is a benchmark, not a test: it prints numbers and asserts nothing.  The kept geometry's error
bound is tested in tests/test_geometry_cache.py.
"""
from __future__ import annotations

import argparse
import ctypes
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from baseline import git, import_baseline
from hookload.field.model import STEEL_DENSITY, YOUNGS_MODULUS, _model_parameters, hole_length, string_sections
from hookload.field.trip import load_trip
from hookload.scenarios.loading import parse
from hookload_physics import HookLoadModel, kernel
from hookload_physics.model import library as model_library
from hookload_physics.drive import cruise_velocity, pull_kinematics, pull_profile

ROOT = Path(__file__).resolve().parents[1]
TRIP = ROOT / "scenarios" / "trips" / "F-4.toml"
FIELD = ROOT / "scenarios" / "field_mme2012_one_stand.toml"
LAB = ROOT / "scenarios" / "test01_20Hz.toml"
BIT_DEPTH = 2500.0   # m
ELEMENTS = 250
SPEED = 0.5          # m/s
STEP = 1e-3          # s
TARGET_NS = 25.0     # per element-step


def f4_maker(physics, string_module):
    """A maker of the F-4 case's model (see the module's text) from a package ``physics`` and its
    drill_string module; extra parameters passed on."""
    trip = load_trip(TRIP)
    sections = [replace(section, element_count=ELEMENTS) for section in string_sections(trip, BIT_DEPTH)]
    parameters = _model_parameters(trip, hole_length(trip, BIT_DEPTH), trip.friction)

    def make(**extra):
        string = string_module.DrillString.from_sections(sections, steel_density=STEEL_DENSITY,
                                                         youngs_modulus=YOUNGS_MODULUS, string_top_md=0.0)
        return physics.HookLoadModel({**parameters, **extra}, string)
    return make


def f4_pull(model, seconds: float, record: bool = False) -> np.ndarray:
    """Pull ``model`` at SPEED: 0.5 s, then ``seconds``; the hook load every 10 ms if ``record``."""
    model.advance(0.5, SPEED, 0.0, 0.0)
    if not record:
        model.advance(seconds, SPEED, 0.0, 0.0)
        return np.array([])
    loads = []
    for _ in range(round(seconds / 0.01)):
        model.advance(0.01, SPEED, 0.0, 0.0)
        loads.append(model.outputs()["hook_load"])
    return np.array(loads)


def timed(makers: dict, seconds: float, repeat: int) -> dict[str, float]:
    """The least CPU seconds of ``seconds`` of pulling (after the start) by each maker's model,
    ``repeat`` rounds, the models in turn."""
    best = {name: float("inf") for name in makers}
    for _ in range(repeat):
        for name, make in makers.items():
            model = make()
            model.advance(0.5, SPEED, 0.0, 0.0)
            started = time.process_time()
            model.advance(seconds, SPEED, 0.0, 0.0)
            best[name] = min(best[name], time.process_time() - started)
    return best


def loads_ns_per_element(model, refresh: float, calls: int = 400) -> float:
    """Nanoseconds per element of the element loads at the model's state (the calls from Python
    included, under 1 % of them here): evaluated (``refresh`` None), or from a filled geometry
    cache of refresh distance ``refresh`` (m)."""
    library = model_library()
    library.hl_element_loads_cached.restype = None
    library.hl_element_loads_cached.argtypes = [ctypes.c_void_p] + library.hl_element_loads.argtypes[1:] \
        + [ctypes.POINTER(ctypes.c_double)]
    library.hl_geometry_cache_size.restype = ctypes.c_size_t
    library.hl_geometry_cache_size.argtypes = [ctypes.c_int]
    config = library.hl_model_config(model.c_model)
    configuration = kernel.Config.from_address(config)
    kept = configuration.geometry_refresh
    state = model.state
    n = state.displacement.size
    arrays = {name: np.zeros(n) for name in kernel.LOAD_NAMES}
    loads = kernel._Loads(**{name: kernel._doubles(array) for name, array in arrays.items()})
    loads.inclination = None
    inner, cache = np.zeros(n), np.zeros(library.hl_geometry_cache_size(n))
    arguments = (config, kernel._doubles(state.displacement), kernel._doubles(state.velocity),
                 float(state.hook_position), 0.0, kernel._doubles(state.friction_noise), ctypes.byref(loads),
                 kernel._doubles(inner))
    try:
        if refresh is not None:
            configuration.geometry_refresh = refresh
            cached = (*arguments, kernel._doubles(cache))
            library.hl_element_loads_cached(*cached)

            def call():
                library.hl_element_loads_cached(*cached)
        else:
            def call():
                library.hl_element_loads(*arguments)
        started = time.process_time()
        for _ in range(calls):
            call()
        return (time.process_time() - started) / calls / n * 1e9
    finally:
        configuration.geometry_refresh = kept


def breakdown(make, repeat: int) -> tuple[dict[float, float], dict[float, float]]:
    """Nanoseconds per element-step of 1 s of pulling with the geometry evaluated every step
    (distance 0) and kept (0.1 m), and per element of the element loads alone at the pulled state
    each way, all timed in turn in each of ``repeat`` rounds (the least of each)."""
    models = {d: make(geometry_refresh_distance=d) for d in (0.0, 0.1)}
    for model in models.values():
        f4_pull(model, 1.0)
    steps = {d: float("inf") for d in models}
    loads = {d: float("inf") for d in models}
    for _ in range(repeat):
        for d, model in models.items():
            started = time.process_time()
            model.advance(1.0, SPEED, 0.0, 0.0)
            steps[d] = min(steps[d], (time.process_time() - started) / (ELEMENTS * round(1.0 / STEP)) * 1e9)
            loads[d] = min(loads[d], loads_ns_per_element(model, d or None))
    return steps, loads


def profile_run(parameters: dict, profile, step: float, seconds: float) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and hook loads (N) of HookLoadModel(parameters) driven by the block profile
    (followed by position) every ``step`` over ``seconds``."""
    model = HookLoadModel({**parameters, "block_drive": 2})
    times, loads = [], []
    for k in range(round(seconds / step)):
        start, end = pull_kinematics(profile, k * step), pull_kinematics(profile, (k + 1) * step)
        model.advance(step, end.velocity, end.acceleration, 0.0, start.position)
        times.append((k + 1) * step)
        loads.append(model.outputs()["hook_load"])
    return np.array(times), np.array(loads)


def scenario_case(path: Path):
    """The hook-load parameters, block profile, communication step and stop time of a scenario."""
    data = parse(path).document.data
    parameters = dict(data["components"]["hookload"]["parameters"])
    block = data["components"]["block"]["parameters"]
    profile = pull_profile(block["start_time"], cruise_velocity(block["motor_frequency"], block["velocity_per_hz"]),
                           block["acceleration"], block["pull_distance"])
    checks = {check["name"]: check for check in data.get("checks", [])}
    return parameters, profile, data["simulation"]["step_s"], data["simulation"]["stop_time_s"], checks


def check_changes(checks: dict, times: np.ndarray, loads: np.ndarray, exact: np.ndarray) -> dict:
    """For each hook-load check of a scenario on a load (RMS error, window mean, peak value), how
    much ``loads`` move its quantity from the ``exact`` trace's, and its tolerance, both in N."""
    changes = {}
    for name, check in checks.items():
        if check["signal"] != "hookload.hook_load" or check["kind"] not in ("rms_error", "window_mean", "peak_value"):
            continue
        low, high = check.get("window", (times[0], times[-1]))
        inside = (times >= low) & (times <= high)
        if check["kind"] == "rms_error":
            change = float(np.sqrt(np.mean((loads - exact) ** 2)))
        elif check["kind"] == "window_mean":
            change = abs(float(np.mean(loads[inside]) - np.mean(exact[inside])))
        else:
            change = abs(float(np.max(loads[inside]) - np.max(exact[inside])))
        changes[name] = (change, check["tolerance"] * (1e3 if check.get("unit") == "kN" else 1.0))
    return changes


def difference(loads: np.ndarray, exact: np.ndarray) -> str:
    worst = float(np.max(np.abs(loads - exact)))
    return f"largest hook load difference {worst:.3g} N ({worst / float(np.max(np.abs(exact))):.2g} relative)"


def main() -> None:
    options = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    options.add_argument("--baseline", default="main", help="git revision of the baseline kernel (default: main)")
    options.add_argument("--seconds", type=float, default=3.0, help="seconds of pulling timed (default: 3)")
    options.add_argument("--repeat", type=int, default=5, help="rounds of the timing (default: 5)")
    options.add_argument("--distances", type=float, nargs="+", default=[0.0, 0.001, 0.01, 0.1, 1.0],
                         help="refresh distances (m) measured (default: 0 0.001 0.01 0.1 1)")
    arguments = options.parse_args()
    if git("rev-parse", "--verify", "--quiet", arguments.baseline).returncode != 0:
        print(f"{ROOT} has no revision {arguments.baseline}: the baseline cannot be taken; nothing measured")
        return
    distances = sorted(set(arguments.distances) | {0.0})
    with tempfile.TemporaryDirectory(prefix="dynamics_baseline_") as folder:
        old_physics, _, old_string = import_baseline(arguments.baseline, Path(folder))
        old = f4_maker(old_physics, old_string)
        import hookload_physics.drill_string as new_string
        import hookload_physics as new_physics
        new = f4_maker(new_physics, new_string)
        makers = {"baseline": old, **{f"{d:g} m": (lambda d=d: new(geometry_refresh_distance=d)) for d in distances}}
        for make in makers.values():   # each library loaded (or built) first
            make()
        element_steps = ELEMENTS * round(arguments.seconds / STEP)
        print(f"F-4 well, {ELEMENTS} elements ({BIT_DEPTH:.0f} m), pulled at {SPEED} m/s, {STEP * 1e3:.0f} ms steps, "
              f"{arguments.seconds:g} s timed (least CPU time of {arguments.repeat}); baseline: "
              f"{arguments.baseline} ({git('rev-parse', '--short', arguments.baseline).stdout.decode().strip()})")
        best = timed(makers, arguments.seconds, arguments.repeat)
        base_ns = best["baseline"] / element_steps * 1e9
        print(f"  baseline: {base_ns:.1f} ns per element-step ({arguments.seconds / best['baseline']:.0f}x real time)")
        for name in makers:
            if name == "baseline":
                continue
            ns = best[name] / element_steps * 1e9
            verdict = (f"meets the {TARGET_NS:g} ns target" if ns <= TARGET_NS
                       else f"misses the {TARGET_NS:g} ns target by {ns - TARGET_NS:.1f} ns ({ns / TARGET_NS:.2f}x)")
            print(f"  refresh {name}: {ns:.1f} ns per element-step, {ns / base_ns:.2f} of the baseline "
                  f"({arguments.seconds / best[name]:.0f}x real time); {verdict}")
        steps, loads = breakdown(new, arguments.repeat)
        for d, name in ((0.0, "evaluated every step (distance 0)"), (0.1, "kept (0.1 m)")):
            print(f"  where a step goes with the geometry {name}, timed in turn: {steps[d]:.1f} ns per element-step, "
                  f"of which the element loads {loads[d]:.1f} ns (computed alone at the pulled state, the call from "
                  f"Python included) and the rest (the friction problem, the update) {steps[d] - loads[d]:.1f} ns")
        print("Error of the kept geometry against the exact evaluation (distance 0):")
        reference = f4_pull(new(geometry_refresh_distance=0.0), 4.0, record=True)
        baseline_trace = f4_pull(old(), 4.0, record=True)
        print(f"  F-4 case, 4 s of pulling: distance 0 against the baseline: {difference(reference, baseline_trace)}")
        for d in distances[1:]:
            print(f"  F-4 case, refresh {d:g} m: {difference(f4_pull(new(geometry_refresh_distance=d), 4.0, record=True), reference)}")

        parameters, profile, step, stop, checks = scenario_case(FIELD)
        times, exact_loads = profile_run(parameters, profile, step, stop)
        print(f"  {FIELD.name} ({stop:g} s), each of its hook-load regression checks' quantity against the exact "
              f"trace (its tolerance):")
        for d in distances[1:]:
            _, loads = profile_run({**parameters, "geometry_refresh_distance": d}, profile, step, stop)
            changes = check_changes(checks, times, loads, exact_loads)
            largest = max(change / tolerance for change, tolerance in changes.values())
            verdict = (f"far below the tolerances (at most {largest:.2g} of one)" if largest < 0.1 else
                       f"within the tolerances (up to {largest:.2g} of one)" if largest <= 1.0 else
                       f"beyond a tolerance ({largest:.2g} of one)")
            shown = "; ".join(f"{name} {change:.3g} N ({tolerance:g} N)" for name, (change, tolerance) in changes.items())
            print(f"    refresh {d:g} m: {difference(loads, exact_loads)}; {shown}: {verdict}")
        parameters, profile, step, stop, _ = scenario_case(LAB)
        _, exact_loads = profile_run(parameters, profile, step, stop)
        _, loads = profile_run({**parameters, "geometry_refresh_distance": max(distances)}, profile, step, stop)
        print(f"  {LAB.name} (a straight hole, no geometry kept), refresh {max(distances):g} m: "
              f"{difference(loads, exact_loads)}")


if __name__ == "__main__":
    main()
