"""``hookload export-ssp``: a scenario as an SSP 1.0 package for other co-simulation tools.

Exit status: 0 when the package was written, 1 when it could not be written, 2 for bad input
(a scenario file that does not validate; then nothing is written).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .scenario import ScenarioError
from .ssp import export_ssp

NAME = "export-ssp"
HELP = "write a scenario as an SSP 1.0 package (.ssp) for fmpy, libcosim and other SSP tools"
DESCRIPTION = (
    "Write SCENARIO as an SSP 1.0 package: SystemStructure.ssd with one component per scenario "
    "component, the connections, the start and stop time and the fixed step (as the Open Simulation "
    "Platform annotation libcosim reads), the FMUs under resources/ and the scenario's parameter "
    "values as one SSV parameter set per component (resources/<component>.ssv). The project's FMUs "
    "are built first if missing or stale. Exit 0 when written, 1 if the file cannot be written, 2 if "
    "the scenario is invalid.")
EXAMPLE = "hookload export-ssp scenarios/test01_20Hz.toml -o test01.ssp --stop-time 10"

OK, FAILED, BAD_INPUT = 0, 1, 2


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", type=Path, metavar="SCENARIO", help="a scenario .toml file")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="FILE.ssp",
                        help="the package to write")
    parser.add_argument("--fmu-dir", type=Path, default=Path("build"), metavar="DIR",
                        help="where the project's FMUs are built if missing or stale (default: %(default)s)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides",
                        help="override a scenario key, e.g. --set simulation.stop_time_s=5 (repeatable; "
                             "VALUE is TOML)")
    parser.add_argument("--stop-time", type=float, metavar="S",
                        help="shorthand for --set simulation.stop_time_s=S")


def run(args: argparse.Namespace) -> int:
    overrides = list(args.overrides)
    if args.stop_time is not None:
        overrides.append(f"simulation.stop_time_s={args.stop_time!r}")
    try:
        path = export_ssp(args.scenario, args.output, overrides, args.fmu_dir)
    except ScenarioError as error:
        for line in error.lines:
            print(f"error: {line}", file=sys.stderr)
        return BAD_INPUT
    except OSError as error:
        print(f"error: {args.output}: cannot be written: {error.strerror or error}", file=sys.stderr)
        return FAILED
    print(path)
    return OK
