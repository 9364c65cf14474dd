"""The subcommands ``run``, ``batch``, ``reference`` and ``validate`` of the ``hookload`` command line.

Exit status: 0 when every scenario passed (or every reference was written, or the validation
report was written, whatever its rows' verdicts), 1 when a check failed or a run failed (for
``validate``: a run failed, or with ``--strict`` a row fails), 2 for bad input (a scenario file
that does not validate; then nothing is run and nothing written), 130 when interrupted with
Ctrl-C.

Only the argument definitions are imported with this module: each command imports what it
runs (the master, references, reports and their pandas and matplotlib) when it runs, so that
``hookload --help`` starts quickly.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from ..atomic import FolderBusy, folder_lock, remove_stale_folders

if TYPE_CHECKING:
    from ..scenarios.scenario import ScenarioError

OK, FAILED, BAD_INPUT, INTERRUPTED = 0, 1, 2, 130


def positive_int(text: str) -> int:
    """An argparse type: a whole number >= 1."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number >= 1")
    return value


def whole_number(low: int, high: int):
    """An argparse type: a whole number in [low, high]."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = low - 1
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number >= {low} (at most {high})")
        return value
    return parse


def _scenario_arguments(parser: argparse.ArgumentParser) -> None:
    """--fmu-dir, --set and --stop-time: where the FMUs are built and how a scenario is overridden."""
    parser.add_argument("--fmu-dir", type=Path, default=Path("build"), metavar="DIR",
                        help="where the project's FMUs are built if missing or stale (default: %(default)s)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides",
                        help="override a scenario key for this run, e.g. --set simulation.stop_time_s=5 or "
                             "--set components.hookload.parameters.seed=3 (repeatable; VALUE is TOML)")
    parser.add_argument("--stop-time", type=float, metavar="S",
                        help="shorthand for --set simulation.stop_time_s=S")


def _common_arguments(parser: argparse.ArgumentParser) -> None:
    _scenario_arguments(parser)
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def _overrides(args: argparse.Namespace) -> list[str]:
    extra = [f"simulation.stop_time_s={args.stop_time!r}"] if args.stop_time is not None else []
    return [*args.overrides, *extra]


def _native_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--native", action="store_true",
                        help="run the native FMUs of FMU_DIR/native (`hookload build --native`) instead of the "
                             "pythonfmu ones")


def _fmi_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                        help="3: run the native FMI 3.0 FMUs of FMU_DIR/native_fmi3 (`hookload build --native "
                             "--fmi 3`) (default: %(default)s, the FMI 2.0 FMUs)")


def _load_all(files: list[Path], overrides: list[str], fmu_dir: Path, native: bool = False, fmi: int = 2):
    """Parse and validate every file before anything runs; raises ScenarioError with every line.
    With ``native`` the scenarios use the native FMUs, with ``fmi`` 3 the native FMI 3.0 ones;
    they must have been built."""
    from ..fmus.build import ensure_fmus
    from ..fmus.native_build import native_fmu_paths
    from ..scenarios.loading import parse
    from ..scenarios.resolving import resolve
    from ..scenarios.scenario import ScenarioError

    parsed, lines = [], []
    for path in files:
        try:
            parsed.append(parse(path, overrides))
        except ScenarioError as error:
            lines += error.lines
    if lines:
        raise ScenarioError(lines)
    models = set().union(*(p.project_models for p in parsed)) if parsed else set()
    if fmi == 3:
        fmu_paths = native_fmu_paths(fmu_dir, sorted(models), 3) if models else {}
    else:
        build = native_fmu_paths if native else ensure_fmus
        fmu_paths = build(fmu_dir, sorted(models)) if models else {}
    scenarios = []
    for item in parsed:
        try:
            scenarios.append(resolve(item, fmu_paths))
        except ScenarioError as error:
            lines += error.lines
    if lines:
        raise ScenarioError(lines)
    return scenarios, fmu_paths


def _busy(out: Path, error: Exception) -> int:
    print(f"error: --out {out}: another hookload run or batch is writing into this folder ({error}); "
          "accepted: a folder no other run or batch is writing into", file=sys.stderr)
    return BAD_INPUT


def _report_bad_input(error: ScenarioError) -> int:
    for line in error.lines:
        print(f"error: {line}", file=sys.stderr)
    return BAD_INPUT


def _export_arguments(parser: argparse.ArgumentParser, metavar: str, what: str) -> None:
    """SCENARIO, -o FILE and the scenario options of a command that packages a scenario."""
    parser.add_argument("scenario", type=Path, metavar="SCENARIO", help="a scenario .toml file")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar=metavar, help=f"the {what} to write")
    _scenario_arguments(parser)
    _native_argument(parser)


def _run_export(args: argparse.Namespace, export) -> int:
    """Write ``export(scenario, output, overrides, fmu_dir, native)`` and print its path: exit 0, 1 if
    the file cannot be written, 2 for an invalid scenario or an output folder that does not exist
    (then nothing is written)."""
    if not args.output.parent.is_dir():
        print(f"error: -o {args.output}: folder {args.output.parent} does not exist; accepted: a file in an "
              "existing folder", file=sys.stderr)
        return BAD_INPUT
    from ..scenarios.scenario import ScenarioError

    try:
        path = export(args.scenario, args.output, _overrides(args), args.fmu_dir, args.native)
    except ScenarioError as error:
        return _report_bad_input(error)
    except OSError as error:
        print(f"error: {args.output}: cannot be written: {error.strerror or error}", file=sys.stderr)
        return FAILED
    print(path)
    return OK


def _run(args: argparse.Namespace) -> int:
    from ..scenarios.scenario import ScenarioError

    try:
        scenarios, _ = _load_all([Path(args.scenario)], _overrides(args), args.fmu_dir, args.native, args.fmi)
    except ScenarioError as error:
        return _report_bad_input(error)
    scenario = scenarios[0]
    try:
        with folder_lock(args.out):
            remove_stale_folders(args.out)
            return _run_locked(args, scenario)
    except FolderBusy as error:
        return _busy(args.out, error)


def _run_locked(args: argparse.Namespace, scenario) -> int:
    from ..cosim import runs
    from ..scenarios.report import status_text, write_page

    total = scenario.stop_time - scenario.start_time
    try:
        with runs.time_bar(total, scenario.name, not args.no_progress,
                           "{l_bar}{bar}| {n:.1f}/{total:.1f} s [{elapsed}<{remaining}]") as bar:
            row = runs.run_scenario(scenario, args.out,
                                    lambda now: runs.advance(bar, now - scenario.start_time - bar.n / 1000))
    except KeyboardInterrupt:
        print(f"interrupted: {Path(args.out) / scenario.name} is as it was before; no file is half written",
              file=sys.stderr)
        return INTERRUPTED
    for line in row["checks"]:
        print(f"  {line}")
    if row["error"]:
        print(f"error: {row['error']}", file=sys.stderr)
    if row["stopped"]:
        print(f"stopped: {row['stopped']}")
    page = write_page(args.out)
    print(f"{scenario.name}: {status_text(row)} ({row['wall_s']:.1f} s wall); results in "
          f"{Path(args.out) / scenario.name}; page: {page}")
    return OK if row["status"] == "pass" else FAILED


def _tasks(scenarios, overrides, fmu_paths, out_dir: Path, action: str):
    from ..cosim import runs
    from ..scenarios import references

    tasks = []
    for scenario in scenarios:
        simulated = scenario.stop_time - scenario.start_time
        if action == "reference":
            simulated *= max(1, len(references.regression_names(scenario)))
        tasks.append(runs.Task(scenario.path, overrides, {k: str(v) for k, v in fmu_paths.items()}, str(out_dir),
                               action, simulated, scenario.name))
    return tasks


def _default_jobs(count: int) -> int:
    return max(1, min(count, os.cpu_count() or 1))


def _batch(args: argparse.Namespace) -> int:
    from ..cosim import runs
    from ..scenarios.loading import scenario_files
    from ..scenarios.report import summary_table, write_page
    from ..scenarios.scenario import ScenarioError

    try:
        files = scenario_files(args.paths or ["scenarios"])
        scenarios, fmu_paths = _load_all(files, _overrides(args), args.fmu_dir, args.native, args.fmi)
    except ScenarioError as error:
        return _report_bad_input(error)
    tasks = _tasks(scenarios, _overrides(args), fmu_paths, args.out, "run")
    try:
        with folder_lock(args.out):
            remove_stale_folders(args.out)
            try:
                rows = runs.run_parallel(tasks, args.jobs or _default_jobs(len(tasks)), not args.no_progress)
            except KeyboardInterrupt:
                # The workers are stopped: the folders they were writing go, and the page lists the
                # summaries in the folder, the runs that finished and the earlier ones left as they were.
                remove_stale_folders(args.out)
                page = write_page(args.out)
                print("interrupted: the scenarios still running were stopped and their folders left as they "
                      f"were; finished ones are in {args.out}, listed in {page}", file=sys.stderr)
                return INTERRUPTED
            print(summary_table(rows))
            page = write_page(args.out, rows)
    except FolderBusy as error:
        return _busy(args.out, error)
    passed = sum(row["status"] == "pass" for row in rows)
    print(f"{passed} of {len(rows)} scenarios passed; page: {page}")
    return OK if passed == len(rows) else FAILED


def _test_files(files: list[Path], tests) -> list[Path]:
    """The files of ``files`` named ``testNN_*`` with NN in ``tests``."""
    return [f for f in files if f.name[:4] == "test" and f.name[4:6].isdigit() and int(f.name[4:6]) in tests]


def _validate(args: argparse.Namespace) -> int:
    from ..cosim import runs
    from ..scenarios.loading import scenario_files
    from ..scenarios.scenario import ScenarioError
    from ..validation.report import build_report
    from ..validation.variants import DAMPING_TESTS, DAMPING_VARIANTS, SEEDED_TESTS, SEEDS

    runs_dir = Path(args.out) / "runs"
    try:
        files = scenario_files([args.scenarios])
        scenarios, fmu_paths = _load_all(files, [], args.fmu_dir, args.native)
        tasks = _tasks(scenarios, [], fmu_paths, runs_dir, "run")
        variants = [(SEEDED_TESTS, {"seed": seed}, Path(f"seed{seed}")) for seed in SEEDS[1:]]
        variants += [(DAMPING_TESTS, {**settings, "seed": seed}, Path(name) / f"seed{seed}")
                     for name, settings in DAMPING_VARIANTS.items() for seed in SEEDS]
        for tests, settings, folder in variants:
            overrides = [f"components.hookload.parameters.{key}={value!r}" for key, value in settings.items()]
            variant = _load_all(_test_files(files, tests), overrides, args.fmu_dir, args.native)[0]
            tasks += _tasks(variant, overrides, fmu_paths, runs_dir / folder, "trace")
    except ScenarioError as error:
        return _report_bad_input(error)
    try:
        rows = runs.run_parallel(tasks, args.jobs or _default_jobs(len(tasks)), not args.no_progress)
    except KeyboardInterrupt:
        print("interrupted: no report was written", file=sys.stderr)
        return INTERRUPTED
    failed = [row["scenario"] for row in rows if row["status"] == "error"]
    if failed:
        print(f"error: the run of {', '.join(failed)} failed; no report was written", file=sys.stderr)
        return FAILED
    report = build_report(runs_dir, args.out, args.scenarios)
    for row in report.rows:
        print(f"{row.key:4} {'pass' if row.passed else 'FAIL':4}  {row.quantity}: {row.ours} ({row.thesis})")
    passed = sum(row.passed for row in report.rows)
    print(f"{passed} of {len(report.rows)} rows pass; report: {Path(args.out) / 'README.md'}")
    return OK if passed == len(report.rows) or not args.strict else FAILED


def _reference(args: argparse.Namespace) -> int:
    from ..cosim import runs
    from ..scenarios import references
    from ..scenarios.loading import scenario_files
    from ..scenarios.scenario import ScenarioError

    try:
        files = scenario_files(args.paths or ["scenarios"])
        scenarios, fmu_paths = _load_all(files, _overrides(args), args.fmu_dir)
    except ScenarioError as error:
        return _report_bad_input(error)
    with_references = [s for s in scenarios if references.regression_names(s)]
    if not with_references:
        print("none of the scenarios named has a reference of kind 'regression'", file=sys.stderr)
        return OK
    tasks = _tasks(with_references, _overrides(args), fmu_paths, ".", "reference")
    try:
        rows = runs.run_parallel(tasks, args.jobs or _default_jobs(len(tasks)), not args.no_progress, "reference")
    except KeyboardInterrupt:
        print("interrupted: the references still running were stopped; no file is half written",
              file=sys.stderr)
        return INTERRUPTED
    for row in rows:
        for path in row.get("written", []):
            print(path)
        if row.get("error"):
            print(f"error: {row['scenario']}: {row['error']}", file=sys.stderr)
    return OK if all(row["status"] == "pass" for row in rows) else FAILED


def _add(subparsers, name: str, help_text: str, description: str, example: str) -> argparse.ArgumentParser:
    return subparsers.add_parser(name, help=help_text, description=description, epilog=f"example:\n  {example}",
                                 formatter_class=argparse.RawDescriptionHelpFormatter)


def register(subparsers) -> None:
    """Add ``run``, ``batch`` and ``reference`` to the ``hookload`` argument parser's subparsers."""
    run = _add(subparsers, "run", "co-simulate one scenario and check it",
               "Co-simulate one scenario file (TOML, see scenarios/README.md), compare it with its references "
               "and write OUT/<scenario>/trace.csv, summary.json and plot.png. Exit 0 if every deciding check "
               "passes, 1 if one fails or the run fails, 2 if the scenario is invalid.",
               "hookload run scenarios/test01_20Hz.toml --stop-time 10")
    run.add_argument("scenario", metavar="SCENARIO", help="a scenario .toml file")
    run.add_argument("--out", type=Path, default=Path("results"), metavar="DIR",
                     help="folder for the results (default: %(default)s)")
    _common_arguments(run)
    _native_argument(run)
    _fmi_argument(run)
    run.set_defaults(run=_run)

    batch = _add(subparsers, "batch", "co-simulate many scenarios in parallel and check them",
                 "Co-simulate every scenario named (a folder stands for its *.toml files), each in its own "
                 "process, and print one table: scenario, pass/fail, worst check, wall time. Writes "
                 "OUT/<scenario>/... per scenario and OUT/index.html with the table and every plot. Every file "
                 "is validated before anything runs. Each scenario's folder is written whole or not at all, and an "
                 "OUT that another run or batch is writing into is refused. Exit 0 if all pass, 1 if a check or a "
                 "run failed, 2 for bad input.",
                 "hookload batch scenarios --jobs 2")
    batch.add_argument("paths", nargs="*", metavar="DIR|FILE", help="scenario folders or files (default: scenarios)")
    batch.add_argument("--jobs", "-j", type=positive_int, metavar="N", help="parallel processes (default: CPU count)")
    batch.add_argument("--out", type=Path, default=Path("results"), metavar="DIR",
                       help="folder for the results (default: %(default)s)")
    _common_arguments(batch)
    _native_argument(batch)
    _fmi_argument(batch)
    batch.set_defaults(run=_batch)

    reference = _add(subparsers, "reference", "regenerate the regression reference traces",
                     "Run every regression reference of the scenarios named (their [references.*] tables of "
                     "kind 'regression': the same scenario at a smaller step and with the listed overrides) "
                     "and write the CSV each names, with a header saying how and from which version it was "
                     "made. This is the only way those files change, so that a physics change shows as a diff.",
                     "hookload reference scenarios/test01_20Hz.toml")
    reference.add_argument("paths", nargs="*", metavar="DIR|FILE", help="scenario folders or files (default: scenarios)")
    reference.add_argument("--jobs", "-j", type=positive_int, metavar="N", help="parallel processes (default: CPU count)")
    _common_arguments(reference)
    reference.set_defaults(run=_reference)

    validate = _add(subparsers, "validate", "measure the laboratory observations and targets on all 18 tests",
                    "Run the 18 test scenarios and the field scenario (into OUT/runs), measure observations 1-9 "
                    "of the thesis and the numeric targets on their traces (the 18 tests also with seeds 2-5 of the "
                    "friction fluctuation, into OUT/runs/seed<N>: a row passes only if it holds for every seed; "
                    "tests 1-3 and 7-9 also, at every seed, with top-spring dampings of 10 and 30 N s/m and "
                    "with the friction fluctuation drawn in time, into OUT/runs/<variant>/seed<N>), and write "
                    "OUT/README.md with one "
                    "row per observation and target (thesis value, ours, tolerance, pass/fail), the damping's "
                    "trade-off between targets 5 and 7, and the figures. "
                    "Exit 0 when the report is written, whatever its rows' verdicts (with --strict: 1 if a row "
                    "fails), 1 if a run failed (then no report is written), 2 for bad input.",
                    "hookload validate --out docs/validation")
    validate.add_argument("--out", type=Path, default=Path("validation"), metavar="DIR",
                          help="folder for the report and the runs (default: %(default)s)")
    validate.add_argument("--scenarios", type=Path, default=Path("scenarios"), metavar="DIR",
                          help="folder with the test scenarios (default: %(default)s)")
    validate.add_argument("--jobs", "-j", type=positive_int, metavar="N", help="parallel processes (default: CPU count)")
    validate.add_argument("--fmu-dir", type=Path, default=Path("build"), metavar="DIR",
                          help="where the FMUs are built if missing or stale (default: %(default)s)")
    validate.add_argument("--no-progress", action="store_true", help="no progress bar")
    validate.add_argument("--strict", action="store_true", help="exit 1 if a row of the report fails")
    _native_argument(validate)
    validate.set_defaults(run=_validate)
