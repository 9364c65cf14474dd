"""Atomic file output: a file (or a folder of files) is written under a temporary name beside its
target and moved into place with :func:`os.replace`, so that a crash or Ctrl-C never leaves half a
file or a folder of old and new files; the files of one :func:`output_set` moved into place
together; and an exclusive lock on an output folder."""
from __future__ import annotations

import contextlib
import contextvars
import json
import os
import shutil
import signal
import tempfile
from pathlib import Path
from typing import Any, Callable, Iterator

# The files written in the present output_set and not yet in place: (temporary, target).
_SET: contextvars.ContextVar[list[tuple[Path, Path]] | None] = contextvars.ContextVar("output_set", default=None)


@contextlib.contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; on success it replaces ``target`` (in an
    :func:`output_set`, when the set ends)."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    os.close(handle)
    temporary = Path(name)
    os.chmod(temporary, 0o644)
    pending = _SET.get()
    try:
        yield temporary
        if pending is not None:
            pending.append((temporary, target))
            return
        os.replace(temporary, target)
    finally:
        if pending is None or (temporary, target) not in pending:
            temporary.unlink(missing_ok=True)


@contextlib.contextmanager
def output_set() -> Iterator[None]:
    """The files written in the block (by the writers of this module) are moved into place
    together when it ends, with Ctrl-C and SIGTERM held meanwhile; if it ends by an exception or
    an interruption none is, so that a command's outputs (a table, its summary, its plots) are
    either all the earlier ones or all new."""
    pending: list[tuple[Path, Path]] = []
    token = _SET.set(pending)
    try:
        yield
    except BaseException:
        for temporary, _ in pending:
            temporary.unlink(missing_ok=True)
        raise
    finally:
        _SET.reset(token)
    held = {signal.SIGINT, signal.SIGTERM}
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        for temporary, target in pending:
            os.replace(temporary, target)
    finally:   # a rename that failed (the file system) leaves no temporary file behind
        for temporary, _ in pending:
            temporary.unlink(missing_ok=True)
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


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
