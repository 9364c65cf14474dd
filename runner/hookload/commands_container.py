"""``hookload export-fmu``: a scenario's whole system as one FMI 2.0 co-simulation FMU.

Exit status: 0 when the FMU was written, 1 when it could not be written, 2 for bad input
(a scenario file that does not validate; then nothing is written).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .commands import FAILED, OK, _overrides, _report_bad_input, _scenario_arguments
from .container import export_container
from .scenario import ScenarioError

NAME = "export-fmu"
HELP = "write a scenario's system (block, pump, hook load) as one FMU for hosts that take a single FMU"
DESCRIPTION = (
    "Write SCENARIO as one FMI 2.0 co-simulation FMU (fmpy's container FMU): the scenario's FMUs "
    "inside, their connections, every parameter as <component>.<parameter> starting at the "
    "scenario's value, every output as <component>.<output>, and inputs no connection feeds as "
    "inputs. The container steps its components Jacobi-style at the scenario's step. The project's "
    "FMUs are built first if missing or stale. Exit 0 when written, 1 if the file cannot be "
    "written, 2 if the scenario is invalid.")
EXAMPLE = "hookload export-fmu scenarios/test01_20Hz.toml -o test01_system.fmu"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", type=Path, metavar="SCENARIO", help="a scenario .toml file")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="FILE.fmu",
                        help="the FMU to write")
    _scenario_arguments(parser)


def run(args: argparse.Namespace) -> int:
    try:
        path = export_container(args.scenario, args.output, _overrides(args), args.fmu_dir)
    except ScenarioError as error:
        return _report_bad_input(error)
    except OSError as error:
        print(f"error: {args.output}: cannot be written: {error.strerror or error}", file=sys.stderr)
        return FAILED
    print(path)
    return OK
