"""The timers the benchmarks of this folder share (``python benchmarks/NAME.py`` puts the folder on
the path; standard library only, so that a peer's own environment imports it too)."""
from __future__ import annotations

import time


def interleaved(measured: list[tuple], repeat: int) -> list[float]:
    """Seconds per call of each (function, number of calls) of ``measured``: the best of ``repeat``
    rounds, each timing every function in turn (so that a busy spell of the machine falls on all;
    the best, not the mean: a busy machine only ever adds time)."""
    best = [float("inf")] * len(measured)
    for _ in range(repeat):
        for k, (function, number) in enumerate(measured):
            started = time.perf_counter()
            for _ in range(number):
                function()
            best[k] = min(best[k], (time.perf_counter() - started) / number)
    return best


def per_call(function, number: int, repeat: int = 5) -> float:
    """Seconds per call: the best of ``repeat`` means over ``number`` calls."""
    return interleaved([(function, number)], repeat)[0]
