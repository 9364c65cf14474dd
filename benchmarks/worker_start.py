"""What a batch worker costs before it simulates, and ``hookload validate`` whole: each run of a
batch, a reference or a validation is a process of its own (``cosim.runs.run_parallel``), which
imports the modules of its task first; ``hookload validate`` starts about 200 of them, most of
which write a trace alone (the extra seeds and damping variants of the 18 tests).

Timed against an earlier revision in the same run (``--baseline``, by default the parent of the
commit that imports matplotlib as a plot is drawn rather than with the run's outputs, before a
trace-only worker stopped importing pandas too), its
``runner/`` and ``fmu_src/`` taken with ``git archive`` and run from there as
``benchmarks/waits.py`` does (``PYTHONPATH``; byte code written, an untimed first run each):

* a fresh process importing what a worker's task needs (``hookload.cosim.runs``), best of
  ``--repeat``;
* ``hookload validate --native --jobs 2`` (the native FMUs built once into a temporary folder),
  once a side, wall and processor seconds of it and its workers.

Usage (from the repository root):

    python benchmarks/worker_start.py
    python benchmarks/worker_start.py --baseline 4d713cb --repeat 5

This is a benchmark, not a test: it prints numbers and asserts nothing.  That validation's
report does not change is tested in tests/test_validation.py.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from baseline import git
from waits import ROOT, baseline_revision, byte_code_written, extract, run

FIRST = "def _pyplot():"   # the commit timed: pyplot imported as a plot is drawn
REPORT = "runner/hookload/scenarios/report.py"
TASK_IMPORTS = "import hookload.cosim.runs"


def worker_imports(environment: dict, repeat: int) -> float:
    """Best wall seconds of a fresh process importing a worker's task modules."""
    best = float("inf")
    for _ in range(repeat):
        started = time.perf_counter()
        subprocess.run([sys.executable, "-c", TASK_IMPORTS], cwd=ROOT, env=environment, check=True)
        best = min(best, time.perf_counter() - started)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--baseline", help="the git revision to compare with")
    parser.add_argument("--repeat", type=int, default=5, help="timed imports a side (best taken)")
    args = parser.parse_args()
    revision = baseline_revision(args.baseline, FIRST, REPORT)
    if revision is None:
        sys.exit("no baseline revision: name one with --baseline")
    described = git("describe", "--always", revision).stdout.decode().strip()
    with tempfile.TemporaryDirectory() as folder:
        base = extract(revision, Path(folder) / "baseline")
        today = byte_code_written()
        fmus = Path(folder) / "fmus"
        run(["build", "--native", "--out", str(fmus)], today)
        validate = ["validate", "--fmu-dir", str(fmus), "--native", "--jobs", "2", "--no-progress"]
        for side in (today, base):   # untimed: byte code written, the baseline's C libraries built
            subprocess.run([sys.executable, "-c", TASK_IMPORTS], cwd=ROOT, env=side, check=True)
        print(f"a worker's start and hookload validate; baseline: the same at {revision} ({described})")
        ours, theirs = worker_imports(today, args.repeat), worker_imports(base, args.repeat)
        print(f"  a worker importing its task's modules: {ours:.3f} s; baseline {theirs:.3f} s, "
              f"today / baseline = {ours / theirs:.2f}")
        timed = {}
        for name, side in (("today", today), ("baseline", base)):
            timed[name] = run([*validate, "--out", str(Path(folder) / name)], side)
        (wall, processor), (base_wall, base_processor) = timed["today"], timed["baseline"]
        print(f"  hookload validate --native --jobs 2: {wall:.1f} s (processor {processor:.1f} s); baseline "
              f"{base_wall:.1f} s (processor {base_processor:.1f} s), today / baseline = {wall / base_wall:.2f} "
              f"(processor {processor / base_processor:.2f})")
        same = (Path(folder) / "today" / "README.md").read_text() == (Path(folder) / "baseline" / "README.md").read_text()
        print(f"  the validation reports: {'the same' if same else 'DIFFERENT'}")


if __name__ == "__main__":
    main()
