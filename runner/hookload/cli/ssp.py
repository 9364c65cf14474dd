"""``hookload export-ssp``: a scenario as an SSP 1.0 package for other co-simulation tools.

Exit status: 0 when the package was written, 1 when it could not be written, 2 for bad input
(a scenario file that does not validate; then nothing is written).
"""
from __future__ import annotations

import argparse

from .run import _export_arguments, _run_export

NAME = "export-ssp"
HELP = "write a scenario as an SSP 1.0 package (.ssp) for fmpy, libcosim and other SSP tools"
DESCRIPTION = (
    "Write SCENARIO as an SSP 1.0 package: SystemStructure.ssd with one component per scenario "
    "component, the connections, the start and stop time and the fixed step (as the Open Simulation "
    "Platform annotation libcosim reads), the FMUs under resources/ and the scenario's parameter "
    "values as one SSV parameter set per component (resources/<component>.ssv); the String values "
    "(tables) of a project model's component travel in its own copy of the FMU "
    "(resources/<component>/<FMU file>) as start values it reads, for importers that pass no String "
    "value. The project's FMUs "
    "are built first if missing or stale. Exit 0 when written, 1 if the file cannot be written, 2 if "
    "the scenario is invalid.")
EXAMPLE = "hookload export-ssp scenarios/test01_20Hz.toml -o test01.ssp --stop-time 10"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    _export_arguments(parser, "FILE.ssp", "package")


def run(args: argparse.Namespace) -> int:
    from ..cosim.ssp import export_ssp

    return _run_export(args, export_ssp)
