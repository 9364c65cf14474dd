"""Ctrl-C and worker processes.

A terminal sends SIGINT to every process of a command, so a worker process that is still
starting (importing, unpickling its task) would print a KeyboardInterrupt traceback of its own
beside the command's one line.  Workers are therefore started with SIGINT ignored, which a
process keeps through fork and exec (and Python then installs no handler of its own).  While
they are started the command ignores SIGINT too (a disposition belongs to the whole process):
a Ctrl-C in that moment is lost - a few milliseconds per batch worker, the second or two in
which a local Dask cluster starts.  A batch worker takes Ctrl-C again once it runs its task,
so that it ends its half-written folder; a Dask worker never does: the command stops it.
"""
from __future__ import annotations

import contextlib
import signal
import threading
from typing import Iterator


@contextlib.contextmanager
def ignored() -> Iterator[None]:
    """SIGINT ignored while the body starts worker processes, which keep it ignored; the
    command's own handler is back as the body ends."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    handler = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, handler)


def taken() -> None:
    """In a worker started under :func:`ignored`: Ctrl-C raises KeyboardInterrupt again."""
    signal.signal(signal.SIGINT, signal.default_int_handler)
