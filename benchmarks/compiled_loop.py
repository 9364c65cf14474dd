"""Speed of the native laboratory system in our own master: the compiled stepping loop
(``hookload.cosim.step_loop``, what ``hookload run --native`` uses) against the per-call loop
(one call from Python per FMI call, what the master used before), measured in the same run.

Both run scenarios/test01_20Hz.toml (45 s simulated at 1 ms steps: 45 000 steps of the three
native FMUs, 11 signals recorded every 10 ms) with the native FMUs of FMU_DIR/native (built
there if missing or stale), alternately, ``--repeat`` times each.  Printed for each loop: the
best and the median wall time of ``master.simulate`` end to end (extracting and instantiating the FMUs,
initialising, the stepping loop, freeing them), its real-time factor (simulated s per wall s),
the stepping loop alone and, inside it, the FMUs' doStep and get/set calls; then the ratio of
the two loops' medians; whether their traces are the same bit for bit; and ``hookload run
--native`` (the compiled loop) in one process as the command runs it: the run, its checks and
its outputs (trace.csv, plot.png, summary.json).

Usage (from the repository root):

    python benchmarks/compiled_loop.py
    python benchmarks/compiled_loop.py --repeat 9

This is a benchmark, not a test: it prints numbers and asserts nothing.  That the traces are
the same is tested in tests/test_step_loop.py.
"""
from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from hookload.cosim import master, runs
from hookload.fmus.native_build import NATIVE_FOLDER, build_native_fmus
from hookload.scenarios.loading import parse
from hookload.scenarios.resolving import resolve

ROOT = Path(__file__).resolve().parents[1]
TEST_01 = ROOT / "scenarios" / "test01_20Hz.toml"
LOOPS = ("per-call", "compiled")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs of each loop (default: %(default)s)")
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "build", help="FMU folder (default: build/)")
    args = parser.parse_args()
    native = {path.stem: path for path in build_native_fmus(args.fmu_dir / NATIVE_FOLDER)}
    parsed = parse(TEST_01)
    scenario = resolve(parsed, {name: native[name] for name in parsed.project_models})
    simulated = scenario.stop_time - scenario.start_time
    master.simulate(scenario, stepping="compiled")   # the compiled loop's library loaded (or built) first
    walls = {loop: [] for loop in LOOPS}
    last = {}
    for _ in range(args.repeat):
        for loop in LOOPS:
            started = time.perf_counter()
            last[loop] = master.simulate(scenario, stepping=loop)
            walls[loop].append(time.perf_counter() - started)
    print(f"{scenario.name} with native FMUs: {simulated:g} s simulated, "
          f"{round(simulated / scenario.step)} steps, {len(scenario.recorded)} signals recorded; "
          f"{args.repeat} runs of each loop")
    for loop in LOOPS:
        timings = last[loop].timings
        best, median = min(walls[loop]), statistics.median(walls[loop])
        print(f"  {loop:8} master.simulate best {best:.3f} s, median {median:.3f} s: "
              f"{simulated / median:.0f}x real time (best {simulated / best:.0f}x); last run: set-up "
              f"{timings.setup_s:.3f} s, loop {timings.loop_s:.3f} s (doStep {timings.do_step_total_s:.3f} s, "
              f"get/set {timings.exchange_total_s:.3f} s), teardown {timings.teardown_s:.3f} s")
    ratio = statistics.median(walls["per-call"]) / statistics.median(walls["compiled"])
    print(f"  per-call / compiled (medians): {ratio:.2f}x")
    same = (np.array_equal(last["per-call"].time, last["compiled"].time)
            and all(np.array_equal(last["per-call"].signals[s], last["compiled"].signals[s])
                    for s in scenario.recorded))
    print(f"  traces the same bit for bit: {same}")
    with tempfile.TemporaryDirectory(prefix="hookload_bench_") as out:
        runs.run_scenario(scenario, Path(out))
        timings = json.loads((Path(out) / scenario.name / "summary.json").read_text())["timings"]
    print(f"hookload run --native in this process: {timings['wall_s']:.3f} s "
          f"({simulated / timings['wall_s']:.0f}x real time): the run {timings['simulation_s']:.3f} s "
          f"({timings['real_time_factor']:.0f}x real time, {timings['stepping']} loop), its checks "
          f"{timings['checks_s']:.3f} s, its outputs (trace.csv, plot.png, summary.json) {timings['outputs_s']:.3f} s")


if __name__ == "__main__":
    main()
