"""``hookload export-fmu``: a scenario's whole system as one FMI 2.0 co-simulation FMU.

Exit status: 0 when the FMU was written, 1 when it could not be written, 2 for bad input
(a scenario file that does not validate; then nothing is written).
"""
from __future__ import annotations

import argparse

from .run import _export_arguments, _run_export

NAME = "export-fmu"
HELP = "write a scenario's system (block, pump, hook load) as one FMU for hosts that take a single FMU"
DESCRIPTION = (
    "Write SCENARIO as one FMI 2.0 co-simulation FMU (a container FMU): the scenario's FMUs "
    "inside, their connections, every parameter as <component>.<parameter> starting at the "
    "scenario's value, every output as <component>.<output>, and inputs no connection feeds as "
    "inputs. The container steps its components Jacobi-style at the scenario's step, a step of any "
    "other length as whole steps and a shorter last one; its binary is compiled for every platform "
    "all its FMUs carry whose C compiler is here (linux64 without one: the installed package's). The project's "
    "FMUs are built first if missing or stale. Exit 0 when written, 1 if the file cannot be "
    "written, 2 if the scenario is invalid.")
EXAMPLE = "hookload export-fmu scenarios/test01_20Hz.toml -o test01_system.fmu"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    _export_arguments(parser, "FILE.fmu", "FMU")


def run(args: argparse.Namespace) -> int:
    from ..cosim.container import export_container

    return _run_export(args, export_container)
