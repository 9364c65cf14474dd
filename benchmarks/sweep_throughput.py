"""Variants per second of ``hookload sweep`` on a local Dask cluster of 1 and of 2 workers, and
where the time goes.

The sweep is a friction grid on one scenario (default: test 1, shortened to --stop-time).  The
client first resolves every variant and reads the FMUs and references (timed as "client
preparation").  Each cluster is started and warmed up with one variant per worker (the workers'
first variant pays for importing the runner, receiving the sweep's inputs and extracting the
FMUs); then the grid is timed.  "busy" is the sum of the variants' own wall times (inside the
workers) over workers x sweep time: what is not busy is scheduling, transfers and idle workers;
"variant" is the median wall time of one variant inside its worker, which grows when the
workers compete for the cores.  Each round measures 1 and then 2 workers; the speed-up of
every round and their median are printed (on a shared machine the rounds differ).  Every round
runs the grid with the pythonfmu FMUs and with the native ones (``hookload build --native``,
built here if missing), and prints their ratio of variants per second.

Usage (from the repository root):

    python benchmarks/sweep_throughput.py
    python benchmarks/sweep_throughput.py --variants 64 --stop-time 5 --rounds 5

This is a benchmark, not a test: it prints numbers and asserts nothing.
"""
from __future__ import annotations

import argparse
import dataclasses
import logging
import os
import statistics
import time
from pathlib import Path

import numpy as np
from dask.distributed import LocalCluster

from hookload.cosim import sweep
from hookload.fmus.build import ensure_fmus
from hookload.fmus.native_build import NATIVE_FOLDER, build_native_fmus, native_fmu_paths
from hookload.scenarios.loading import parse

ROOT = Path(__file__).resolve().parents[1]


def friction_sweep(path: Path, stop_time: float, count: int, fmu_paths: dict) -> sweep.PreparedSweep:
    """``count`` variants of mu_kinetic_bha from 0.5 to 0.8."""
    grid = [sweep.Axis("mu_kinetic_bha", "components.hookload.parameters.mu_kinetic_bha",
                       tuple(f"{mu:.4f}" for mu in np.linspace(0.5, 0.8, count)))]
    return sweep.prepare(path, [f"simulation.stop_time_s={stop_time!r}"], sweep.variants(grid, [], None, 0),
                         fmu_paths)


def throughput(workers: int, prepared: sweep.PreparedSweep) -> tuple[float, float, float, float, float, int]:
    """Seconds to start the cluster, to warm it up and to run the sweep; the fraction of the sweep
    the workers spent inside the variants; the median seconds of one variant inside its worker;
    how many variants did not run."""
    started = time.perf_counter()
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None, silence_logs=logging.ERROR) as cluster:
        up = time.perf_counter()
        sweep.run_on_dask(dataclasses.replace(prepared, tasks=prepared.tasks[:workers]), cluster.scheduler_address)
        ready = time.perf_counter()
        rows = sweep.run_on_dask(prepared, cluster.scheduler_address)
        done = time.perf_counter()
    busy = sum(row["wall_s"] for row in rows) / (workers * (done - ready))
    return (up - started, ready - up, done - ready, busy, statistics.median(row["wall_s"] for row in rows),
            sum(row["status"] == "error" for row in rows))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "test01_20Hz.toml")
    parser.add_argument("--stop-time", type=float, default=3.0, metavar="S")
    parser.add_argument("--variants", type=int, default=32, metavar="N")
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "build", metavar="DIR")
    parser.add_argument("--rounds", type=int, default=3, metavar="N")
    args = parser.parse_args()
    models = sorted(parse(args.scenario).project_models)
    fmu_paths = ensure_fmus(args.fmu_dir, models)
    build_native_fmus(args.fmu_dir / NATIVE_FOLDER)
    before = time.perf_counter()
    builds = {"pythonfmu": friction_sweep(args.scenario, args.stop_time, args.variants, fmu_paths),
              "native": friction_sweep(args.scenario, args.stop_time, args.variants,
                                       native_fmu_paths(args.fmu_dir, models))}
    preparation = (time.perf_counter() - before) / len(builds)
    print(f"{len(builds['native'].tasks)} variants of {args.scenario.name}, {args.stop_time:g} s simulated each; "
          f"client preparation {preparation:.2f} s; load average {os.getloadavg()[0]:.2f}")
    print(f"{'round':>5} {'FMUs':>9} {'workers':>7} {'cluster start (s)':>18} {'warm-up (s)':>12} {'sweep (s)':>10} "
          f"{'variants/s':>11} {'busy':>6} {'variant (ms)':>13} {'errors':>7}")
    speed_ups = {build: [] for build in builds}
    native_gains = []
    for round_number in range(1, args.rounds + 1):
        rates = {}
        for build, prepared in builds.items():
            for workers in (1, 2):
                start_s, warm_s, sweep_s, busy, variant_s, errors = throughput(workers, prepared)
                rates[build, workers] = len(prepared.tasks) / sweep_s
                print(f"{round_number:5d} {build:>9} {workers:7d} {start_s:18.2f} {warm_s:12.2f} {sweep_s:10.2f} "
                      f"{rates[build, workers]:11.2f} {busy:6.0%} {1000 * variant_s:13.0f} {errors:7d}")
            speed_ups[build].append(rates[build, 2] / rates[build, 1])
        native_gains.append(rates["native", 2] / rates["pythonfmu", 2])
        print(f"round {round_number}: speed-up 2 workers / 1 worker {speed_ups['pythonfmu'][-1]:.2f} pythonfmu, "
              f"{speed_ups['native'][-1]:.2f} native; variants/s native / pythonfmu with 2 workers "
              f"{native_gains[-1]:.2f}; load average {os.getloadavg()[0]:.2f}")
    for build, values in speed_ups.items():
        print(f"speed-up 2 workers / 1 worker, {build}: median {statistics.median(values):.2f} of "
              f"{', '.join(f'{value:.2f}' for value in values)}")
    print(f"variants/s native / pythonfmu (2 workers): median {statistics.median(native_gains):.2f} of "
          f"{', '.join(f'{value:.2f}' for value in native_gains)}")

if __name__ == "__main__":
    main()
