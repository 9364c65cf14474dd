"""The waits a user sees: ``hookload --help``, ``hookload calibrate`` and ``hookload forecast`` of
scenarios/trips/F-4.toml, and ``hookload field`` (with ``--jobs 1`` and ``--jobs 2``), each a
fresh process from start to exit, against the same commands of an earlier revision in the same
run, and against the issue's targets (< 0.2 s, < 0.5 s, < 1 s and < 15 s, set on a quiet machine:
compare the ratios of one run, the machine here is shared).

The baseline is ``runner/`` and ``fmu_src/`` of a git revision (``--baseline``; by default the
parent of the first commit of these waits' work, which drew the field figures without pyplot), taken with ``git archive``
into a temporary folder and run from there (``PYTHONPATH``; its C libraries built there by an
untimed first run), on the same trip files.  Both sides run with Python writing byte code
(``PYTHONDONTWRITEBYTECODE`` dropped), so that their first, untimed runs leave their modules
compiled, as an installed wheel has them: with it set, the baseline extracted fresh compiled every
module at every run, and a working tree with byte code left from earlier did not.  A baseline from before the units were read without
pint (revisions before the commit that removed it from ``pyproject.toml``) needs ``pip install
pint`` in the environment that runs this.  Each small command is timed as the best of
``--repeat`` runs, today's and the baseline's in turn; ``hookload field`` as the best of
``--field-rounds``; each with the processor time it and its worker processes took (which other
work on the machine moves less than the wall time).  Printed
too: where the time goes, as the best of ``--repeat`` times of a process that only imports numpy
and then one library the commands use; and whether today's outputs are the baseline's (every
number of their JSON and CSV files to 1e-10 relative, every other file byte for byte).

Usage (from the repository root):

    python benchmarks/waits.py
    python benchmarks/waits.py --baseline 8bd7ac7 --repeat 3 --field-rounds 2

This is a benchmark, not a test: it prints numbers and asserts nothing.  That the outputs do
not change is tested in tests/test_field.py (the field report against docs/field) and
tests/test_field_waits.py.
"""
from __future__ import annotations

import argparse
import io
import math
import os
import resource
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

from baseline import git
from hookload.field.same_numbers import same_numbers, table

ROOT = Path(__file__).resolve().parents[1]
FIRST = "from matplotlib.figure import Figure"   # the first of the commits timed: figures without pyplot
FIGURES = "runner/hookload/field/outputs.py"
TRIP = "scenarios/trips/F-4.toml"
TARGETS_S = {"help": 0.2, "calibrate": 0.5, "forecast": 1.0, "field": 15.0}
RTOL = 1e-10
LIBRARIES = {"numpy alone": "", "matplotlib.figure": "import matplotlib.figure",
             "pandas": "import pandas", "the physics kernel": "import hookload_physics.kernel", "tqdm": "import tqdm"}
MAIN = "import sys; from hookload.cli import main; sys.exit(main(sys.argv[1:]))"


def baseline_revision(requested: str | None, first: str = FIRST, where: str = FIGURES) -> str | None:
    """``requested``, or the parent of the first commit that added the text ``first`` to the file
    ``where`` (by default the one that drew the field figures without pyplot, :data:`FIRST` in
    :data:`FIGURES`); None if there is none."""
    if requested:
        return requested if git("rev-parse", "--verify", "--quiet", f"{requested}^{{commit}}").returncode == 0 else None
    added = git("log", "--reverse", "--format=%H", "-S", first, "--", where).stdout.decode().split()
    return f"{added[0]}^" if added else None


def byte_code_written() -> dict[str, str]:
    """This environment with Python writing byte code (PYTHONDONTWRITEBYTECODE dropped): each
    side's untimed first run leaves its modules compiled, as an installed wheel has them, and
    neither side's timed runs compile them again."""
    return {key: value for key, value in os.environ.items() if key != "PYTHONDONTWRITEBYTECODE"}


def extract(revision: str, folder: Path) -> dict[str, str]:
    """``runner/`` and ``fmu_src/`` of ``revision`` in ``folder``; the environment that runs them."""
    archive = git("archive", "--format=tar", revision, "runner", "fmu_src")
    if archive.returncode != 0:
        raise RuntimeError(archive.stderr.decode())
    with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
        tar.extractall(folder, filter="data")
    return {**byte_code_written(), "PYTHONPATH": os.pathsep.join([str(folder / "runner"), str(folder / "fmu_src")])}


def _processor_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run(arguments: list[str], environment: dict | None = None) -> tuple[float, float]:
    """Wall seconds of ``hookload ARGUMENTS`` in a fresh process (from the repository root), and
    the processor seconds it and its worker processes took (less moved by other work on the
    machine than the wall time)."""
    started, processor = time.perf_counter(), _processor_seconds()
    done = subprocess.run([sys.executable, "-c", MAIN, *arguments], cwd=ROOT, env=environment,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    seconds, processor = time.perf_counter() - started, _processor_seconds() - processor
    if done.returncode != 0:
        raise RuntimeError(f"hookload {' '.join(arguments)}: exit {done.returncode}: {done.stderr.decode()[-2000:]}")
    return seconds, processor


def _best(a: tuple[float, float], b: tuple[float, float]) -> tuple[float, float]:
    return min(a[0], b[0]), min(a[1], b[1])


def imports(code: str) -> float:
    started = time.perf_counter()
    subprocess.run([sys.executable, "-c", f"import numpy; {code}"], cwd=ROOT, check=True)
    return time.perf_counter() - started


def differences(ours: Path, theirs: Path) -> list[str]:
    """The files of folder ``ours`` that are not those of ``theirs`` (numbers to RTOL)."""
    files = {str(path.relative_to(folder)) for folder in (ours, theirs) for path in folder.rglob("*")
             if path.is_file() and not path.name.startswith(".")}
    found = []
    for name in sorted(files):
        a, b = ours / name, theirs / name
        if not (a.is_file() and b.is_file()):
            found.append(f"{name} (in one only)")
        elif a.suffix in (".json", ".csv"):
            if not same_numbers(table(a), table(b), RTOL):
                found.append(name)
        elif a.read_bytes() != b.read_bytes():
            found.append(name)
    return found


def verdict(name: str, seconds: float) -> str:
    target = TARGETS_S[name]
    return f"{seconds:.3f} s (target < {target:g} s: " + ("met)" if seconds < target else
                                                           f"missed by {seconds / target:.1f}x)")


def main() -> None:
    options = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    options.add_argument("--baseline", help="git revision to time against (default: the parent of the first "
                                            "commit that drew the field figures without pyplot)")
    options.add_argument("--repeat", type=int, default=5, help="runs of each small command, the best kept")
    options.add_argument("--field-rounds", type=int, default=1, help="runs of each hookload field, the best kept")
    args = options.parse_args()
    revision = baseline_revision(args.baseline)
    if revision is None:
        print("no baseline revision (not a git checkout, or no such revision): nothing measured")
        return
    short = git("rev-parse", "--short", revision).stdout.decode().strip()
    with tempfile.TemporaryDirectory() as temporary:
        folder = Path(temporary)
        old = extract(revision, folder / "baseline")
        out = folder / "out"
        small = {"help": ["--help"],
                 "calibrate": ["calibrate", TRIP, "--no-progress", "--out"],
                 "forecast": ["forecast", TRIP, "--no-progress", "--out"]}
        written = byte_code_written()
        for side, environment in (("today", written), ("baseline", old)):   # untimed: C libraries, byte code
            run(small["calibrate"] + [str(out / side / "warm")], environment)
        never = (math.inf, math.inf)
        best = {(name, side): never for name in small for side in ("today", "baseline")}
        floors = dict.fromkeys(LIBRARIES, math.inf)
        for _ in range(args.repeat):
            for name, arguments in small.items():
                for side, environment in (("today", written), ("baseline", old)):
                    target = [str(out / side / name)] if arguments[-1] == "--out" else []
                    best[name, side] = _best(best[name, side], run(arguments + target, environment))
            for name, code in LIBRARIES.items():
                floors[name] = min(floors[name], imports(code))
        field = dict.fromkeys(("baseline", "--jobs 1", "--jobs 2"), never)
        for _ in range(args.field_rounds):
            field["baseline"] = _best(field["baseline"], run(["field", "--no-progress", "--out",
                                                              str(out / "baseline" / "field")], old))
            for jobs in (1, 2):
                field[f"--jobs {jobs}"] = _best(field[f"--jobs {jobs}"], run(
                    ["field", "--no-progress", "--jobs", str(jobs), "--out", str(out / f"jobs{jobs}" / "field")],
                    written))
        print(f"hookload's waits, each a fresh process (wall time; processor time of it and its workers); "
              f"baseline: the commands as at {revision} ({short})")
        for name in small:
            (today, today_cpu), (before, before_cpu) = best[name, "today"], best[name, "baseline"]
            print(f"  {' '.join(small[name][:2]).replace(' --no-progress', '')}: {verdict(name, today)}; "
                  f"baseline {before:.3f} s, today / baseline = {today / before:.2f} (processor "
                  f"{today_cpu:.3f} s against {before_cpu:.3f} s: {today_cpu / before_cpu:.2f})")
        (before, before_cpu) = field["baseline"]
        for name in ("--jobs 1", "--jobs 2"):
            seconds, processor = field[name]
            print(f"  field {name}: {verdict('field', seconds)}; baseline (its default jobs, the CPU count "
                  f"{os.cpu_count()}) {before:.1f} s, today / baseline = "
                  f"{seconds / before:.2f} (processor {processor:.1f} s against {before_cpu:.1f} s: "
                  f"{processor / before_cpu:.2f})")
        numpy = floors["numpy alone"]
        print(f"  where the time goes: a process that imports numpy {numpy:.3f} s, and then "
              + ", ".join(f"{name} +{seconds - numpy:.3f} s" for name, seconds in floors.items()
                          if name != "numpy alone"))
        checks = [(f"{name} F-4", out / "today" / name, out / "baseline" / name) for name in ("calibrate", "forecast")]
        checks += [(f"field --jobs {jobs}", out / f"jobs{jobs}" / "field", out / "baseline" / "field")
                   for jobs in (1, 2)]
        for label, ours, theirs in checks:
            found = differences(ours, theirs)
            count = sum(1 for path in ours.rglob("*") if path.is_file() and not path.name.startswith("."))
            print(f"  outputs of {label} against the baseline's: "
                  + (f"the same ({count} files)" if not found else f"{len(found)} differ: {', '.join(found[:8])}"))


if __name__ == "__main__":
    main()
