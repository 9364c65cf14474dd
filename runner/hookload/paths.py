"""Paths as messages show them (relative to the working folder where they lie inside it), and the
check that an input file is one that can be read whole."""
from __future__ import annotations

import os
import stat
from pathlib import Path

MAX_INPUT_BYTES = 200_000_000
"""The largest scenario, trip or log file read (bytes)."""
INPUT_FILE_TEXT = f"a regular file of at most {MAX_INPUT_BYTES / 1e6:.0f} MB"


class InputFileError(ValueError):
    """A file named as input that is not a regular file, or is too large to read whole."""


def display_path(path: Path) -> str:
    """A path relative to the working folder where it lies inside it, else as it is."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a named pipe (FIFO)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def check_input_file(path: str | Path, limit: int = MAX_INPUT_BYTES) -> None:
    """Raise :class:`InputFileError` if ``path`` is not a regular file (a folder, a FIFO, a device
    such as /dev/zero) or is larger than ``limit`` bytes, seen with :func:`os.stat` before it is
    opened, so that reading it can neither block nor fill the memory; FileNotFoundError (an
    OSError) if it does not exist."""
    info = os.stat(path)
    if not stat.S_ISREG(info.st_mode):
        raise InputFileError(f"is {_kind(info.st_mode)}, not a regular file")
    if info.st_size > limit:
        raise InputFileError(f"is {info.st_size / 1e6:.0f} MB, above the limit of {limit / 1e6:.0f} MB")
