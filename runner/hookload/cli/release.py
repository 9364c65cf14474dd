"""``hookload export-release``: the native FMUs as a release bundle in the FMI cross-check's layout.

Exit status: 0 when the bundle was written, 1 when the native FMUs are missing or stale or a
model's files break the rules (then nothing is written).
"""
from __future__ import annotations

import argparse
from pathlib import Path

NAME = "export-release"
HELP = "write the native FMUs as a release bundle (fmi-standard.org's layout: .fmu, _ref.csv, _in.csv, _ref.opt, ReadMe)"
DESCRIPTION = (
    "Write DIR/fmus/<FMI version>/cs/<platform>/hookload/<version>/<model>/ for HookLoad, Pump and "
    "BlockMotion, for every platform the FMUs carry a binary for (by the FMI version's names): the "
    "native FMU as built in FMU_DIR/native (FMU_DIR/native_fmi3 with --fmi 3), its reference result "
    "<model>_ref.csv computed with fmpy at the step of <model>_ref.opt, HookLoad's inputs <model>_in.csv, the "
    "simulation options <model>_ref.opt and a ReadMe.md naming how the result was made, the validator "
    "used and the importers the FMU runs in. Each model's files are checked against the FMI "
    "cross-check's rules; the version's folder is written whole or not at all. The model folders are "
    "printed.")
EXAMPLE = "hookload build --native --platforms all && hookload export-release --out release"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=Path("release"), metavar="DIR",
                        help="folder that receives fmus/... (default: %(default)s)")
    parser.add_argument("--fmu-dir", type=Path, default=Path("build"), metavar="FMU_DIR",
                        help="folder whose native/ (native_fmi3/) holds the built FMUs (default: %(default)s)")
    parser.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                        help="the FMI version of the FMUs to release (default: %(default)s)")


def run(args: argparse.Namespace) -> int:
    from ..fmus.release import export_release

    for folder in export_release(args.fmu_dir, args.out, args.fmi):
        print(folder)
    return 0
