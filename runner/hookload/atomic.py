"""Atomic file output: a file (or a folder of files) is written under a temporary name beside its
target and moved into place with :func:`os.replace`, so that a crash or Ctrl-C never leaves half a
file or a folder of old and new files; and an exclusive lock on an output folder."""
from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Callable, Iterator


@contextlib.contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; on success it replaces ``target``."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    os.close(handle)
    temporary = Path(name)
    os.chmod(temporary, 0o644)
    try:
        yield temporary
        os.replace(temporary, target)
    finally:
        temporary.unlink(missing_ok=True)


def write_text(target: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``target`` atomically."""
    with atomic_path(target) as temporary:
        temporary.write_text(text, encoding="utf-8")
    return Path(target)


def write_json(target: str | Path, data: Any) -> Path:
    """Write ``data`` as indented JSON to ``target`` atomically."""
    return write_text(target, json.dumps(data, indent=2, sort_keys=False, default=str) + "\n")


def write_with(target: str | Path, writer: Callable[[Path], None]) -> Path:
    """Let ``writer`` fill a temporary file, then move it to ``target``."""
    with atomic_path(target) as temporary:
        writer(temporary)
    return Path(target)


@contextlib.contextmanager
def atomic_folder(target: str | Path) -> Iterator[Path]:
    """Yield a new temporary folder beside ``target``; on success it takes the place of ``target``
    (an older folder there is replaced whole), and on any failure or interruption it is removed,
    so that ``target`` is either the old folder untouched or the new one complete."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    temporary = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent))
    os.chmod(temporary, 0o755)
    try:
        yield temporary
        if target.is_dir() and not target.is_symlink():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=target.parent))
            os.replace(target, old / target.name)
            os.replace(temporary, target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(temporary, target)
    finally:
        shutil.rmtree(temporary, ignore_errors=True)


def remove_stale_folders(parent: str | Path) -> list[Path]:
    """Remove the temporary folders that :func:`atomic_folder` left in ``parent`` when its process
    was killed outright (``.NAME.*.part`` and ``.NAME.*.old``); call it only while holding
    :func:`folder_lock` on ``parent``, so that no live run owns them.  Returns what was removed."""
    stale = sorted(path for pattern in (".*.part", ".*.old") for path in Path(parent).glob(pattern)
                   if path.is_dir() and not path.is_symlink())
    for path in stale:
        shutil.rmtree(path, ignore_errors=True)
    return stale


class FolderBusy(Exception):
    """Another process holds the lock of an output folder."""


@contextlib.contextmanager
def folder_lock(folder: str | Path, name: str = ".hookload.lock") -> Iterator[Path]:
    """Hold an exclusive :func:`fcntl.flock` on ``folder/name`` (the folder is made if missing)
    while the block runs; raises :class:`FolderBusy` at once if another process holds it.  The
    kernel releases the lock when its holder exits, however it ends, so a stale lock file never
    blocks."""
    import fcntl

    path = Path(folder) / name
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a+") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().strip()
            raise FolderBusy(f"held by process {holder}" if holder.isdigit() else "held by another process") from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"{os.getpid()}\n")
        handle.flush()
        try:
            yield path
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
