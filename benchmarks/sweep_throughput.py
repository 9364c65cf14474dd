"""Variants per second of ``hookload sweep`` on a local Dask cluster of 1 and of 2 workers.

The sweep is a friction grid on one scenario (default: test 1, shortened to --stop-time).  Each
cluster is started first and warmed up with one variant per worker (the workers' first variant
pays for importing the runner and loading the FMUs); then the grid is timed.

Usage (from the repository root):

    python benchmarks/sweep_throughput.py
    python benchmarks/sweep_throughput.py --variants 16 --stop-time 5

This is a benchmark, not a test: it prints numbers and asserts nothing.
"""
from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

import numpy as np
from dask.distributed import LocalCluster

from hookload import sweep
from hookload.build import ensure_fmus
from hookload.scenario import parse, resolve

ROOT = Path(__file__).resolve().parents[1]


def friction_tasks(path: Path, stop_time: float, count: int, fmu_paths: dict) -> list[sweep.VariantTask]:
    """``count`` variants of mu_kinetic_bha from 0.5 to 0.8."""
    grid = [sweep.Axis("mu_kinetic_bha", "components.hookload.parameters.mu_kinetic_bha",
                       tuple(f"{mu:.4f}" for mu in np.linspace(0.5, 0.8, count)))]
    return sweep.tasks_for(path, [f"simulation.stop_time_s={stop_time!r}"], sweep.variants(grid, [], None, 0),
                           fmu_paths)


def throughput(workers: int, tasks: list[sweep.VariantTask]) -> tuple[float, float, int]:
    """Seconds to start the cluster, seconds for the tasks, and how many variants did not run."""
    started = time.perf_counter()
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None, silence_logs=logging.ERROR) as cluster:
        sweep.run_on_dask(tasks[:workers], cluster.scheduler_address)
        ready = time.perf_counter()
        rows = sweep.run_on_dask(tasks, cluster.scheduler_address)
        done = time.perf_counter()
    return ready - started, done - ready, sum(row["status"] == "error" for row in rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "test01_20Hz.toml")
    parser.add_argument("--stop-time", type=float, default=3.0, metavar="S")
    parser.add_argument("--variants", type=int, default=8, metavar="N")
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "build", metavar="DIR")
    args = parser.parse_args()
    parsed = parse(args.scenario)
    fmu_paths = ensure_fmus(args.fmu_dir, sorted(parsed.project_models))
    resolve(parsed, fmu_paths)
    tasks = friction_tasks(args.scenario.resolve(), args.stop_time, args.variants, fmu_paths)
    print(f"{len(tasks)} variants of {args.scenario.name}, {args.stop_time:g} s simulated each")
    print(f"{'workers':>7} {'cluster start + warm-up (s)':>28} {'sweep (s)':>10} {'variants/s':>11} {'errors':>7}")
    rates = {}
    for workers in (1, 2):
        start_s, sweep_s, errors = throughput(workers, tasks)
        rates[workers] = len(tasks) / sweep_s
        print(f"{workers:7d} {start_s:28.2f} {sweep_s:10.2f} {rates[workers]:11.2f} {errors:7d}")
    print(f"speed-up 2 workers / 1 worker: {rates[2] / rates[1]:.2f}")


if __name__ == "__main__":
    main()
