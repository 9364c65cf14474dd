"""Cost of one 10 ms communication step against the number of string elements N.

For N = 10, 100 and 1000 the hook-load model (FMU defaults: the laboratory string, pulled at
0.12 m/s from rest, internal step 1 ms) is stepped directly as ``HookLoadModel`` and through
HookLoad.fmu driven by fmpy's FMI 2.0 co-simulation API.  The first 0.1 s (the string breaking
loose) is timed apart from the steady pull after it.  For N = 1000 the direct model is also
run with the Thomas algorithm only, to show what the vectorised tridiagonal solver gains.

Usage (from the repository root):

    python benchmarks/string_scale.py
    python benchmarks/string_scale.py --steady-steps 100 --sizes 10 1000

This is a benchmark, not a test: it prints numbers and asserts nothing.
"""
from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from hookload.build import ensure_fmus
from hookload_physics import DEFAULTS, HookLoadModel, tridiagonal

ROOT = Path(__file__).resolve().parents[1]
STEP_S = 0.01
BLOCK_VELOCITY = 0.12
START_STEPS = 10


def _timed(step, start_steps: int, steady_steps: int) -> tuple[float, float]:
    """Wall seconds of the first ``start_steps`` calls and microseconds per call of the next ones."""
    started = time.perf_counter()
    for _ in range(start_steps):
        step()
    loose = time.perf_counter()
    for _ in range(steady_steps):
        step()
    return loose - started, (time.perf_counter() - loose) / steady_steps * 1e6


def direct(n: int, steady_steps: int) -> tuple[float, float]:
    """The model stepped in this process."""
    model = HookLoadModel({**DEFAULTS, "element_count": n})
    return _timed(lambda: model.advance(STEP_S, BLOCK_VELOCITY, 0.0, 0.0), START_STEPS, steady_steps)


def through_fmu(fmu: Path, n: int, steady_steps: int) -> tuple[float, float]:
    """HookLoad.fmu instantiated and stepped through fmpy."""
    description = read_model_description(str(fmu))
    references = {v.name: v.valueReference for v in description.modelVariables}
    folder = extract(str(fmu), unzipdir=tempfile.mkdtemp(prefix="string_scale_"))
    slave = FMU2Slave(guid=description.guid, unzipDirectory=folder,
                      modelIdentifier=description.coSimulation.modelIdentifier, instanceName="hookload")
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setInteger([references["element_count"]], [n])
        slave.setReal([references["block_velocity"]], [BLOCK_VELOCITY])
        slave.exitInitializationMode()
        clock = {"t": 0.0}

        def step() -> None:
            slave.doStep(clock["t"], STEP_S)
            clock["t"] += STEP_S

        return _timed(step, START_STEPS, steady_steps)
    finally:
        slave.terminate()
        slave.freeInstance()
        shutil.rmtree(folder, ignore_errors=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10, 100, 1000], metavar="N")
    parser.add_argument("--steady-steps", type=int, default=200, metavar="K",
                        help="steps timed after the first 0.1 s (default: %(default)s)")
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "build", metavar="DIR")
    args = parser.parse_args()
    fmu = ensure_fmus(args.fmu_dir, ["HookLoad"])["HookLoad"]
    rows = []
    for n in args.sizes:
        rows.append((f"N={n} direct", n, *direct(n, args.steady_steps)))
        rows.append((f"N={n} FMU (fmpy)", n, *through_fmu(fmu, n, args.steady_steps)))
    if max(args.sizes) > tridiagonal.CYCLIC_REDUCTION_ABOVE:
        threshold = tridiagonal.CYCLIC_REDUCTION_ABOVE
        tridiagonal.CYCLIC_REDUCTION_ABOVE = max(args.sizes)
        try:
            n = max(args.sizes)
            rows.append((f"N={n} direct, Thomas only", n, *direct(n, args.steady_steps)))
        finally:
            tridiagonal.CYCLIC_REDUCTION_ABOVE = threshold
    print(f"communication step {STEP_S * 1e3:g} ms, internal step {DEFAULTS['max_internal_step'] * 1e3:g} ms, "
          f"{args.steady_steps} steady steps after the first {START_STEPS * STEP_S:g} s; "
          f"cyclic reduction above N={tridiagonal.CYCLIC_REDUCTION_ABOVE}")
    print(f"{'run':28} {'first 0.1 s (s wall)':>21} {'us/step':>10} {'real-time factor':>17}")
    for label, _, start_wall, per_step in rows:
        print(f"{label:28} {start_wall:21.3f} {per_step:10.0f} {STEP_S * 1e6 / per_step:17.2f}")
    by_label = {label: per_step for label, _, _, per_step in rows}
    small, large = min(args.sizes), max(args.sizes)
    for kind in ("direct", "FMU (fmpy)"):
        ratio = by_label[f"N={large} {kind}"] / by_label[f"N={small} {kind}"]
        print(f"steady us/step N={large} / N={small}, {kind}: {ratio:.1f}")
    if f"N={large} direct, Thomas only" in by_label:
        gain = by_label[f"N={large} direct, Thomas only"] / by_label[f"N={large} direct"]
        print(f"N={large}: the vectorised solver makes the steady step {gain:.2f} times faster than Thomas only")


if __name__ == "__main__":
    main()
