"""Drawworks and travelling block: from the load on the hook to the deadline tension.

The formulas are C (``hl_deadline_tension`` and ``hl_indicated_hook_load`` in model.c), the
code the model's outputs use in both builds.
"""
from __future__ import annotations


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


def indicated_hook_load(deadline: float, lines: int) -> float:
    """Thesis eq. 1: the hook load a rig reads from its deadline sensor, HKL = F_dl n, N."""
    from .model import library
    return library().hl_indicated_hook_load(deadline, int(lines))
