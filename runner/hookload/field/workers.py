"""Independent parts of a computation run in worker processes: each part a call of a function on
arguments the parent holds, the workers forked from it (so that they start with its trips and
compared pulls, nothing sent to them but a part's index), each result sent back.  Every part is
computed as it would be in the parent, on its own (each makes its own caches of predictions), so
the results are the same numbers whatever the number of workers.

Each worker has a pipe of its own to the parent, which hands it the next part's index as it
sends a result back: no lock is shared between processes, so that a worker ended at any moment
(an interruption) cannot leave another, or the parent, waiting for a lock it held.  A pool of
``multiprocessing`` shares a task queue with a lock, and its terminate holds that lock while it
ends the workers: a worker waiting for it was left hanging and the parent joining it (seen with
py-spy when Ctrl-C came at random moments of many short runs: the worker in SemLock.__enter__,
the parent in Popen.wait), and an interruption while the pool was being made left its first
workers running.  The workers are started with Ctrl-C ignored (:func:`cosim.interrupts.ignored`,
as the batch's are): one pressed in the millisecond of a fork is lost, none leaves a child that
the parent does not know.
"""
from __future__ import annotations

import multiprocessing
import os
import signal
from multiprocessing.connection import wait
from typing import Callable

from ..cosim import interrupts

# The parts of the present run_parts call, for the forked workers to find by their index.
_PARTS: list[tuple[Callable, tuple]] = []
END_WAIT_S = 30.0   # s an interrupted worker has to unwind its part (SIGTERM) before it is killed


class WorkerLost(RuntimeError):
    """A worker process that ended without sending its part's result back."""


def _stop(number: int, frame) -> None:
    raise SystemExit(128 + number)


def _serve(connection, parents_end) -> None:
    """A worker: leaves Ctrl-C to the parent (a terminal sends it to all), which ends the workers
    with SIGTERM: that unwinds the part, so that the files it was writing leave no temporary one.
    Runs the parts whose indices the parent sends on ``connection`` until it sends None, or goes
    away: the copy of the parent's end of the pipe that the fork gave it is closed, so that the
    pipe ends with the parent's."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _stop)
    parents_end.close()
    while True:
        try:
            index = connection.recv()
        except EOFError:
            return
        if index is None:
            return
        function, arguments = _PARTS[index]
        try:
            outcome = (index, None, function(*arguments))
        except Exception as error:
            outcome = (index, error, None)
        try:
            connection.send(outcome)
        except Exception as error:   # a result or an error that cannot be sent: say so instead
            connection.send((index, WorkerLost(f"part {index}: its outcome could not be sent back: {error!r}"), None))


def _end(workers: list, interrupted: bool) -> None:
    """End the workers: those done are told to leave; if ``interrupted``, every one still running
    gets a SIGTERM and END_WAIT_S to unwind, then a SIGKILL."""
    for process, connection in workers:
        if process.pid is None:   # interrupted before it started
            continue
        if not interrupted and process.is_alive():
            try:
                connection.send(None)
            except OSError:
                pass
        elif process.is_alive():
            try:
                os.kill(process.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
    for process, connection in workers:
        if process.pid is not None:
            process.join(END_WAIT_S)
            if process.is_alive():
                process.kill()
                process.join()
        connection.close()


def run_parts(parts: list[tuple[Callable, tuple]], jobs: int,
              finished: Callable[[int, object], None] | None = None) -> list:
    """The result of every ``(function, arguments)`` of ``parts``, in their order, computed in up
    to ``jobs`` worker processes (in this process with one job, or one part); ``finished(index,
    result)`` is called here as each part ends.  A part's exception is raised here once the parts
    under way are done (no part is begun after it), and the workers are ended where they are when
    the parent is interrupted.  Raises WorkerLost if a worker ends without its part's result."""
    results: list = [None] * len(parts)
    if jobs <= 1 or len(parts) <= 1:
        for index, (function, arguments) in enumerate(parts):
            results[index] = function(*arguments)
            if finished:
                finished(index, results[index])
        return results
    global _PARTS
    _PARTS = list(parts)
    context = multiprocessing.get_context("fork")
    workers: list = []
    interrupted = True   # until the parts are done or one has failed: end the workers where they are
    try:
        for _ in range(min(jobs, len(parts))):
            ours, theirs = context.Pipe()
            process = context.Process(target=_serve, args=(theirs, ours), daemon=True)
            workers.append((process, ours))
            with interrupts.ignored():   # a Ctrl-C as it forks would leave the child outside the bookkeeping
                process.start()
            theirs.close()
        waiting = iter(range(len(parts)))
        busy = {}
        for process, connection in workers:
            index = next(waiting, None)
            if index is not None:
                connection.send(index)
                busy[connection] = (process, index)
        failure = None
        while busy:
            sentinels = {process.sentinel: connection for connection, (process, _) in busy.items()}
            for ready in wait([*busy, *sentinels]):
                connection = sentinels.get(ready, ready)
                if connection not in busy:
                    continue
                process, index = busy.pop(connection)
                try:
                    _, error, result = connection.recv()
                except (EOFError, OSError):
                    raise WorkerLost(f"part {index}: its worker (pid {process.pid}) ended without its result, "
                                     f"exit code {process.exitcode}") from None
                if error is None:
                    results[index] = result
                    if finished:
                        finished(index, result)
                elif failure is None:
                    failure = error
                following = next(waiting, None) if failure is None else None
                if following is not None:
                    try:
                        connection.send(following)
                    except OSError:
                        raise WorkerLost(f"part {following}: its worker (pid {process.pid}) has ended, exit code "
                                         f"{process.exitcode}") from None
                    busy[connection] = (process, following)
        interrupted = False
        if failure is not None:
            raise failure
    finally:
        _end(workers, interrupted)
        _PARTS = []
    return results
