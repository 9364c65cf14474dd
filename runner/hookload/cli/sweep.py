"""``hookload sweep``: one scenario over a grid or Monte Carlo sample of parameters, on Dask.

Exit status: 0 when every variant ran (whether its checks passed or not: the table says), 1
when a variant failed to run (its row says why; the others ran and the table is written), 2 for
bad input (a grid value or draw the scenario refuses among them; nothing is run), 130 when interrupted with Ctrl-C (no table is written).
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .run import (BAD_INPUT, FAILED, INTERRUPTED, OK, _common_arguments, _fmi_argument, _load_all, _native_argument,
                  _overrides, _report_bad_input, positive_int, whole_number)

NAME = "sweep"
HELP = "run one scenario over a parameter grid or Monte Carlo sample on Dask, one table"
DESCRIPTION = (
    "Run one scenario for every variant of its parameters: the cartesian product of the --grid "
    "axes, and with --samples N, N seeded uniform draws over the --range intervals for each grid "
    "point. A key is simulation.NAME, COMPONENT.PARAMETER, components.C.parameters.P or a "
    "parameter name only one component has. The variants run on a Dask cluster: a local one of "
    "--workers single-threaded processes, or the scheduler at --scheduler, whose workers need only this "
    "hookload installed: the scenario, the references and the FMUs are read here once and sent to each "
    "worker. Writes OUT/sweep.csv "
    "(one row per variant: its values, pass/fail of its checks and which failed, the mean and "
    "lowest hook load over the steady part of the pull (the block at full speed) and the peak over "
    "the run, wall time, the error of a variant that failed) and OUT/sweep.png (those against the "
    "first swept key). A variant is judged by the checks that do not compare it with the base "
    "scenario's regression references, the model's own trace of the unchanged scenario "
    "(--references: by those too); a variant no check judges is 'ran'. Nothing is written per "
    "variant unless --traces asks for the traces. Exit 0 if every variant ran, 1 if one failed to run, 2 for bad input.")
LARGE_SWEEP = 1000  # variants from which resolving them (about 1.5 ms each) shows a progress bar
MAX_WORKERS = 256   # processes of a local cluster: more than the machine's cores only wait their turn
EXAMPLE = ("hookload sweep scenarios/test01_20Hz.toml --grid mu_kinetic_bha=0.6,0.7,0.8,0.9 "
           "--grid mu_kinetic_pipe=0.2,0.3 --workers 2")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", type=Path, metavar="SCENARIO", help="a scenario .toml file")
    parser.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2,...",
                        help="a grid axis: the values (TOML) of one key; repeatable, the axes multiply")
    parser.add_argument("--samples", type=positive_int, metavar="N", help="Monte Carlo draws per grid point")
    parser.add_argument("--seed", type=whole_number(0, 2 ** 63 - 1), default=0, metavar="S",
                        help="seed of the Monte Carlo draws (default: %(default)s)")
    parser.add_argument("--range", action="append", default=[], dest="ranges", metavar="KEY=LOW:HIGH",
                        help="a Monte Carlo axis: a uniform draw from [LOW, HIGH]; repeatable")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                        help="address of a running Dask scheduler whose workers have this hookload installed; "
                             "they get the scenario and the FMUs from here (default: a local cluster)")
    parser.add_argument("--workers", type=whole_number(1, MAX_WORKERS), metavar="N",
                        help="processes of the local cluster (default: CPU count, at most one per variant)")
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="folder for sweep.csv and sweep.png (default: results/sweep_<scenario>)")
    parser.add_argument("--references", action="store_true",
                        help="also judge every variant by the base scenario's regression references, as "
                             "`hookload run` judges the scenario (default: by its other checks only)")
    parser.add_argument("--traces", type=Path, metavar="DIR",
                        help="also write each variant's trace as DIR/variant_NNNN.csv (default: no traces)")
    _common_arguments(parser)
    _native_argument(parser)
    _fmi_argument(parser)


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from ..cosim import sweep
    from ..scenarios.scenario import ScenarioError

    base_overrides = _overrides(args)
    try:
        scenarios, fmu_paths = _load_all([args.scenario], base_overrides, args.fmu_dir, args.native, args.fmi)
        scenario = scenarios[0]
        grid_axes, random_axes = sweep.build_axes(scenario, args.grid, args.ranges, args.samples)
    except ScenarioError as error:
        return _report_bad_input(error)
    except sweep.SweepError as error:
        print(f"error: {error}", file=sys.stderr)
        return BAD_INPUT
    if args.workers is not None and args.workers < 1:
        print(f"error: --workers {args.workers}: accepted: an integer >= 1", file=sys.stderr)
        return BAD_INPUT
    axes = [*grid_axes, *random_axes]
    plan = sweep.variants(grid_axes, random_axes, args.samples, args.seed)
    try:
        with tqdm(total=len(plan), unit="variant", desc="resolve", disable=args.no_progress or len(plan) < LARGE_SWEEP,
                  file=sys.stderr, dynamic_ncols=True) as bar:
            prepared = sweep.prepare(args.scenario, base_overrides, plan, fmu_paths, args.traces is not None,
                                     args.references, lambda: bar.update(1))
    except ScenarioError as error:
        return _report_bad_input(error)
    if prepared.rejected:
        # A grid value or draw the scenario refuses is bad input, found before a cluster starts.
        for message in dict.fromkeys(row["error"] for row in prepared.rejected):
            print(f"error: {message}", file=sys.stderr)
        return BAD_INPUT
    workers = args.workers or max(1, min(len(plan), os.cpu_count() or 1))
    out = args.out or Path("results") / f"sweep_{scenario.name}"
    where = args.scheduler or f"a local cluster of {workers} worker processes"
    print(f"{len(plan)} variants of {scenario.name} on {where}", file=sys.stderr)
    try:
        with tqdm(total=len(plan), unit="variant", desc="sweep", disable=args.no_progress, file=sys.stderr,
                  dynamic_ncols=True) as bar:
            rows = sweep.run_on_dask(prepared, args.scheduler, workers, lambda row: bar.update(1), args.traces)
    except KeyboardInterrupt:
        print("interrupted: the variants still running were stopped; no table was written", file=sys.stderr)
        return INTERRUPTED
    except OSError as error:
        print(f"error: --scheduler {args.scheduler}: cannot be reached: {error}", file=sys.stderr)
        return BAD_INPUT
    frame = sweep.table(rows, axes)
    table_path = sweep.write_table(out / sweep.TABLE_FILE, frame)
    plot_path = sweep.write_summary_plot(out / sweep.PLOT_FILE, frame, axes, f"{scenario.title}: sweep")
    sweep.print_rows(rows, sys.stderr)
    counts = {status: sum(row["status"] == status for row in rows) for status in (sweep.RAN, "pass", "fail", "error")}
    print(f"{len(rows)} variants: {counts['pass']} pass, {counts['fail']} fail, {counts[sweep.RAN]} ran with no "
          f"check to judge them, {counts['error']} did not run; "
          f"table: {table_path}; plot: {plot_path}")
    return FAILED if counts["error"] else OK
