"""Drawworks and travelling block: from the load on the hook to the line tensions and the
hook load the rig reads.

The formulas are C (``hl_deadline_tension``, ``hl_fast_line_tension``, ``hl_sensed_line_tension``
and ``hl_indicated_hook_load`` in model.c), the code the model's outputs use in both builds.
"""
from __future__ import annotations

DEADLINE, FAST_LINE = 1, 2   # values of the parameter hook_load_sensor


def deadline_tension(hook_load: float, lines: int, sheave_efficiency: float, block_velocity: float) -> float:
    """Deadline tension F_dl (N) for a hook load W (N) hanging on ``lines`` lines.

    With ideal sheaves this is the thesis's eq. 1, HKL = F_dl n.  With a sheave efficiency K
    (tension ratio across one sheave in the direction the line runs; Luke & Juvkam-Wold 1992,
    the thesis's source for eq. 1) the line tensions from the fast line to the deadline are
    T_i = T_fast r^i, i = 1..n, with r = K while hoisting and 1/K while lowering; W = sum T_i,
    the deadline is the n-th line, so F_dl = W r^n / sum_i r^i.  At rest r = 1: F_dl = W / n.
    """
    from .model import library
    return library().hl_deadline_tension(hook_load, int(lines), sheave_efficiency, block_velocity)


def fast_line_tension(hook_load: float, lines: int, sheave_efficiency: float, block_velocity: float) -> float:
    """Fast-line tension T_fast = W / sum_i r^i (N), the same reeving as :func:`deadline_tension`:
    n T_fast reads high while hoisting and low while lowering."""
    from .model import library
    return library().hl_fast_line_tension(hook_load, int(lines), sheave_efficiency, block_velocity)


def sensed_line_tension(hook_load: float, lines: int, sheave_efficiency: float, block_velocity: float,
                        sensor: int) -> float:
    """Tension (N) of the line the hook-load sensor is on: ``DEADLINE`` or ``FAST_LINE``."""
    from .model import library
    return library().hl_sensed_line_tension(hook_load, int(lines), sheave_efficiency, block_velocity, int(sensor))


def indicated_hook_load(line_tension: float, lines: int) -> float:
    """Thesis eq. 1: the hook load a rig reads, n times the sensed line's tension (HKL = F_dl n on a
    deadline sensor), N."""
    from .model import library
    return library().hl_indicated_hook_load(line_tension, int(lines))


def reading_gain(lines: int, sheave_efficiency: float, block_velocity: float, sensor: int) -> float:
    """Hook load read per newton on the hook, for the direction of ``block_velocity`` (m/s)."""
    return indicated_hook_load(sensed_line_tension(1.0, lines, sheave_efficiency, block_velocity, sensor), lines)
