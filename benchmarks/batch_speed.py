"""Speed of the 18-test batch: simulated seconds, wall seconds, real-time factor, and the
co-simulation master's overhead.

The overhead is given two ways:

* against the bare ``fmi2DoStep`` calls of the same FMUs in the same runs: the master measures
  the time spent inside each doStep, and loop time / doStep time is its cost (goal: < 1.2); and
  against the time inside the FMUs, doStep and the get/set calls of the exchanged values
  together, which leaves the master's own bookkeeping;
* against ``fmpy.simulate_fmu`` running the hook-load FMU alone on the same inputs, read from a
  CSV that the batch's own trace of one scenario provides.

The batch runs twice in one run of the benchmark, with the pythonfmu FMUs and with the native
ones (``hookload build --native``, built here if missing), and their ratio is printed.

Usage (from the repository root):

    python benchmarks/batch_speed.py --jobs 2
    python benchmarks/batch_speed.py --stop-time 5      # a quick try on shortened runs

This is a benchmark, not a test: it prints numbers and asserts nothing.
"""
from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
from fmpy import simulate_fmu
from fmpy.util import read_csv

from hookload.cosim import master, runs
from hookload.fmus.build import ensure_fmus
from hookload.fmus.native_build import NATIVE_FOLDER, build_native_fmus
from hookload.scenarios.loading import parse, scenario_files
from hookload.scenarios.resolving import resolve

ROOT = Path(__file__).resolve().parents[1]
INPUTS = {"block_velocity": "block_velocity_m_per_s", "block_position": "block_position_m",
          "block_acceleration": "block_acceleration_m_per_s2", "pump_flow_rate": "pump_flow_rate_m3_per_s"}


def batch(files: list[Path], overrides: list[str], fmu_paths: dict[str, Path], out: Path, jobs: int):
    """Run the batch as ``hookload batch`` does; return the wall time and the scenarios."""
    parsed = [parse(path, overrides) for path in files]
    scenarios = [resolve(p, fmu_paths) for p in parsed]
    tasks = [runs.Task(s.path, overrides, {k: str(v) for k, v in fmu_paths.items()}, str(out), "run",
                       s.stop_time - s.start_time, s.name) for s in scenarios]
    started = time.perf_counter()
    runs.run_parallel(tasks, jobs, show_progress=True)
    return time.perf_counter() - started, scenarios


def fmpy_alone(scenario, out: Path) -> dict:
    """The master on one scenario and ``simulate_fmu`` on its hook-load FMU alone, one after the
    other in this process; the inputs for ``simulate_fmu`` come from a CSV of the batch's trace."""
    trace = pd.read_csv(out / scenario.name / "trace.csv")
    inputs = pd.DataFrame({"time": trace["time_s"], **{name: trace[column] for name, column in INPUTS.items()}})
    csv_path = out / f"{scenario.name}_inputs.csv"
    inputs.to_csv(csv_path, index=False)
    run = master.simulate(scenario)
    component = scenario.components["hookload"]
    started = time.perf_counter()
    result = simulate_fmu(str(component.fmu), start_time=scenario.start_time, stop_time=scenario.stop_time,
                          step_size=scenario.step, output_interval=scenario.record_interval,
                          start_values=component.parameters, input=read_csv(str(csv_path)),
                          output=["hook_load"], fmi_type="CoSimulation")
    alone = time.perf_counter() - started
    difference = np.interp(run.time, result["time"], result["hook_load"]) - run.signals["hookload.hook_load"]
    return {"simulate_fmu_s": alone, "master_loop_s": run.timings.loop_s,
            "master_hookload_do_step_s": run.timings.do_step_s["hookload"],
            "rms_N": float(np.sqrt(np.mean(difference ** 2)))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--jobs", type=int, default=2, help="parallel processes (default: %(default)s)")
    parser.add_argument("--stop-time", type=float, help="shorten every run to this stop time (s)")
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "build", help="FMU folder (default: build/)")
    parser.add_argument("--out", type=Path, help="results folder (default: a temporary folder)")
    args = parser.parse_args()
    overrides = [f"simulation.stop_time_s={args.stop_time!r}"] if args.stop_time else []
    files = [path for path in scenario_files([ROOT / "scenarios"]) if path.name.startswith("test")]
    builds = {"pythonfmu": ensure_fmus(args.fmu_dir),
              "native": {path.stem: path for path in build_native_fmus(args.fmu_dir / NATIVE_FOLDER)}}
    walls = {}
    for build, fmu_paths in builds.items():
        with tempfile.TemporaryDirectory(prefix="hookload_bench_") as temporary:
            out = (args.out / build) if args.out else Path(temporary)
            print(f"{build} FMUs:")
            walls[build] = report(files, overrides, fmu_paths, out, args.jobs)
    print(f"batch wall time pythonfmu / native: {walls['pythonfmu'] / walls['native']:.2f}")


def report(files: list[Path], overrides: list[str], fmu_paths: dict[str, Path], out: Path, jobs: int) -> float:
    """Run and print the batch with one build of the FMUs; return its wall seconds."""
    wall, scenarios = batch(files, overrides, fmu_paths, out, jobs)
    summaries = [json.loads((out / s.name / "summary.json").read_text()) for s in scenarios]
    simulated = sum(s["simulated_s"] for s in summaries)
    loop = sum(s["timings"]["loop_s"] for s in summaries)
    do_step = sum(s["timings"]["do_step_total_s"] for s in summaries)
    per_run = sum(s["timings"]["wall_s"] for s in summaries)
    print(f"scenarios:                    {len(summaries)} (--jobs {jobs})")
    print(f"simulated seconds:            {simulated:.1f} s")
    print(f"wall seconds (batch):         {wall:.1f} s")
    print(f"real-time factor:             {simulated / wall:.2f} (simulated s per wall s)")
    print(f"sum of per-scenario walls:    {per_run:.1f} s (process start-up excluded)")
    exchange = sum(s["timings"]["exchange_total_s"] for s in summaries)
    print(f"master overhead vs doStep:    {loop / do_step:.3f}x (stepping loop {loop:.1f} s, "
          f"inside fmi2DoStep {do_step:.1f} s)")
    print(f"master's own overhead:        {loop / (do_step + exchange):.3f}x (inside the FMUs' doStep "
          f"and get/set calls {do_step + exchange:.1f} s)")
    first = next(s for s in scenarios if s.test_matrix.get("test") == 1)
    alone = fmpy_alone(first, out)
    print(f"{first.name}, one process, one after the other:")
    print(f"  fmpy.simulate_fmu, HookLoad alone, inputs from CSV: {alone['simulate_fmu_s']:.2f} s")
    print(f"  this master, all three FMUs: {alone['master_loop_s']:.2f} s (ratio "
          f"{alone['master_loop_s'] / alone['simulate_fmu_s']:.2f}); of it HookLoad's doStep "
          f"{alone['master_hookload_do_step_s']:.2f} s")
    print(f"  hook-load RMS difference {alone['rms_N']:.3g} N (the CSV holds the inputs every "
          f"{first.record_interval:g} s; simulate_fmu interpolates them)")
    return wall


if __name__ == "__main__":
    main()
