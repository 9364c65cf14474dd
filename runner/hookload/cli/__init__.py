"""The ``hookload`` command line.

Every subcommand is a :class:`Command` in :data:`COMMANDS`; adding a command means adding an
entry there.  ``run`` receives the parsed arguments and returns the process exit status.
"""
from __future__ import annotations

import argparse
import errno
import logging
import os
import sys
import tempfile
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ..fmus.errors import FmuBuildError
from ..fmus.platforms import HOST, PLATFORMS, parse_platforms
from . import calibrate, container, diagnose, field, forecast, linear, monitor, release, replay, run, ssp, sweep


@dataclass(frozen=True)
class Command:
    """One subcommand: its name, one-line help, longer description and a usage example."""

    name: str
    help: str
    description: str
    example: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


def _build_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=Path("build"), metavar="DIR",
                        help="folder that receives the FMUs (default: %(default)s)")
    parser.add_argument("--force", action="store_true",
                        help="rebuild every FMU even if its sources are unchanged")
    parser.add_argument("--native", action="store_true",
                        help="build the native FMUs (plain C, no Python in the host) into DIR/native: "
                             "HookLoad, Pump and BlockMotion")
    parser.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                        help="with --native: the FMI version, 2 (into DIR/native) or 3 (FMI 3.0 co-simulation, "
                             "into DIR/native_fmi3) (default: %(default)s)")
    parser.add_argument("--platforms", default=HOST, metavar="LIST",
                        help="with --native: the platforms to compile each FMU's binary for, comma-separated, "
                             f"or 'all': {', '.join(f'{p.name} ({p.runs_on})' for p in PLATFORMS.values())} "
                             "(default: %(default)s)")


def _build(args: argparse.Namespace) -> int:
    if not args.native and (args.platforms != HOST or args.fmi != 2):   # bad options: exit 2, nothing built
        logging.getLogger("hookload").error("--platforms and --fmi are for the native FMUs: add --native (the "
                                            "pythonfmu FMUs are FMI 2.0 for %s only)", HOST)
        return run.BAD_INPUT
    if args.native:
        from ..fmus.native_build import NATIVE_FOLDERS, build_native_fmus
        try:
            platform_names = parse_platforms(args.platforms)
        except FmuBuildError as error:
            logging.getLogger("hookload").error("%s", error)
            return run.BAD_INPUT
        paths = build_native_fmus(args.out / NATIVE_FOLDERS[args.fmi], force=args.force,
                                  platform_names=platform_names, fmi_version=args.fmi)
    else:
        from ..fmus.build import build_fmus
        paths = build_fmus(args.out, force=args.force)
    for path in paths:
        print(path)
    return 0


BUILD = Command(
    name="build",
    help="build the FMUs HookLoad, BlockMotion and Pump",
    description="Build HookLoad.fmu, BlockMotion.fmu and Pump.fmu (FMI 2.0 co-simulation) from "
                "fmu_src/. An FMU whose sources are unchanged since its last build is kept; the "
                "paths of the FMUs are printed. With --native, the three are built in plain C instead "
                "(linux64, their C sources inside under sources/) into DIR/native; --platforms adds "
                "binaries cross-compiled for Windows, Linux on ARM and macOS (each platform built is "
                "logged); the pythonfmu build stays the reference and the default of the scenario commands.",
    example="hookload build --out build\n  hookload build --native\n  hookload build --native --platforms all",
    add_arguments=_build_arguments,
    run=_build,
)

def _variables(args: argparse.Namespace) -> int:
    from ..fmus.interface import markdown_tables
    print(markdown_tables())
    return 0


VARIABLES = Command(
    name="variables",
    help="print every FMU's variables (name, causality, unit, start, range) as Markdown",
    description="Print the variable table of HookLoad.fmu, BlockMotion.fmu and Pump.fmu, taken from the "
                "same tables the FMUs are built from, as Markdown.",
    example="hookload variables > variables.md",
    add_arguments=lambda parser: None,
    run=_variables,
)

def _from_module(module) -> Command:
    """A subcommand defined by a module's NAME, HELP, DESCRIPTION, EXAMPLE, add_arguments and run."""
    return Command(module.NAME, module.HELP, module.DESCRIPTION, module.EXAMPLE, module.add_arguments, module.run)


COMMANDS: tuple[Command, ...] = (BUILD, VARIABLES,
                                 *(_from_module(m) for m in (linear, ssp, container, release, sweep, replay,
                                                             calibrate, forecast, diagnose, field, monitor)))


class _Console(logging.Handler):
    """Log records on the current standard error, warnings and errors with their level in front."""

    def emit(self, record: logging.LogRecord) -> None:
        message = record.getMessage()
        if record.levelno >= logging.WARNING:
            message = f"{record.levelname.lower()}: {message}"
        print(message, file=sys.stderr)


def _log_to_console() -> logging.Logger:
    log = logging.getLogger("hookload")
    log.setLevel(logging.INFO)
    if not any(isinstance(handler, _Console) for handler in log.handlers):
        log.addHandler(_Console())
    return log


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with one subparser per entry of :data:`COMMANDS`."""
    parser = argparse.ArgumentParser(prog="hookload", description="Drill-string hook-load simulator.")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for command in COMMANDS:
        sub = subparsers.add_parser(command.name, help=command.help,
                                    description=textwrap.fill(command.description, width=79),
                                    epilog=f"example:\n  {command.example}",
                                    formatter_class=argparse.RawDescriptionHelpFormatter)
        command.add_arguments(sub)
        sub.set_defaults(run=command.run)
    run.register(subparsers)
    return parser


FOLDER_OPTIONS = (("out", "--out"), ("fmu_dir", "--fmu-dir"), ("plot", "--plot"))
"""The options that name a folder to write into, by their attribute on the parsed arguments."""
OUTPUT_OPTIONS = ("--out", "--plot")
"""Those that are always written into (--fmu-dir only when its FMUs are stale)."""
_WRITE_ERRORS = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS, errno.EACCES, errno.EPERM)


def _unwritable(folder: Path) -> str | None:
    """Why no folder can be made in ``folder`` (a read-only file system, no permission), found
    by making and removing one; None if one can."""
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".hookload-probe.", dir=folder))
    except OSError as error:
        return error.strerror or str(error)
    return None


def _folder_problem(args: argparse.Namespace) -> str | None:
    """A one-line message if a folder option names an existing file or a path under one, or an
    output folder cannot be made or written."""
    for attribute, option in FOLDER_OPTIONS:
        folder = getattr(args, attribute, None)
        if not isinstance(folder, Path):
            continue
        existing = next((part for part in (folder, *folder.parents) if part.exists()), None)
        if existing is not None and not existing.is_dir():
            where = "is a file" if existing == folder else f"lies under {existing}, which is a file"
            return f"{option} {folder}: {where}; accepted: a folder (made if missing)"
        reason = _unwritable(existing) if existing is not None and option in OUTPUT_OPTIONS else None
        if reason:
            where = "" if existing == folder else f" ({existing})"
            return f"{option} {folder}: cannot be written{where}: {reason}; accepted: a folder this user can write"
    return None


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``hookload``; returns the exit status (2 for a folder option that names a
    file or an output folder that cannot be written, before anything runs; 1 with one line for a
    file that cannot be written as the command runs, such as on a full disk; 1, quietly, when
    standard output is a pipe closed early; 130 with one line for Ctrl-C)."""
    # The fits' linear algebra is of a few parameters, too small for BLAS's threads, which only
    # spin beside the physics' C solves and the field report's worker processes (5 % of `hookload
    # forecast`'s processor time on F-4); a value the user sets is kept.  Before numpy is imported.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    args = build_parser().parse_args(argv)
    log = _log_to_console()
    problem = _folder_problem(args)
    if problem:
        log.error("%s", problem)
        return run.BAD_INPUT
    try:
        status = args.run(args)
        sys.stdout.flush()
        return status
    except FmuBuildError as error:
        log.error("%s", error)
        return 1
    except KeyboardInterrupt:
        # Ctrl-C before a command's own account of it (while it imports its libraries, say).
        print("interrupted", file=sys.stderr)
        return run.INTERRUPTED
    except BrokenPipeError:
        # The reader of standard output has gone (e.g. `hookload linear --json | head -1`): point
        # standard output at /dev/null so that the interpreter's final flush does not fail again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
        return run.FAILED
    except OSError as error:
        # A file that could not be written as the command ran (a full disk, say); what it was
        # writing was written under a temporary name and removed (hookload.atomic).
        output = next((f"{option} {getattr(args, attribute)}" for attribute, option in FOLDER_OPTIONS
                       if option in OUTPUT_OPTIONS and getattr(args, attribute, None) is not None), None)
        writing = error.errno in _WRITE_ERRORS
        where = (output if writing else None) or error.filename or output or "a file"
        log.error("%s", f"{where}: {'cannot be written: ' if writing else ''}{error.strerror or error}")
        return run.FAILED
