"""Time stepping of the lumped string with Coulomb friction (stick-slip).

Scheme (Moreau-Jean time stepping for non-smooth mechanics; Jean 1999, "The non-smooth
contact dynamics method", Comput. Methods Appl. Mech. Engrg. 177): over a step h,

    M (v+ - v) = h [F_spring(x_theta) + F_ext + F_fluid(v+)] + h phi,
    x+ = x + h [(1 - theta) v + theta v+],   x_theta = (1 - theta) x + theta x+,

with every spring implicit at x_theta, the fluid forces linearised about v and taken at v+,
and the friction force phi_i in the Coulomb set: |phi_i| <= c_i, phi_i = -c_i sign(v+_i)
when v+_i != 0.  For theta >= 1/2 the scheme is unconditionally stable for the linear
chain, so steel stiffness needs no tiny step; theta > 1/2 damps the unresolved stiff modes
(numerical damping ratio about (theta - 1/2) omega h for a resolved mode omega).  An element
at rest whose required friction stays within the bound stays exactly at rest: true stick.

The friction problem of a step is convex (a tridiagonal M-matrix plus an l1 term) and is
solved by the primal-dual active-set strategy (Hintermueller, Ito & Kunisch 2002, SIAM J.
Optim. 13), each iteration one O(N) tridiagonal solve.  Should the active set cycle, it goes on
changing one element at a time, the lowest-numbered violation first (Murty's least-index rule,
which cannot cycle for the positive definite matrices here; Murty 1974, Math. Programming 6),
with projected Gauss-Seidel as the last safeguard.
"""
from __future__ import annotations

import numpy as np

from .tridiagonal import solve_tridiagonal


def chain_stiffness_product(springs, top_spring, velocity):
    """K v for the chain: springs between neighbours (N-1) and one spring from the hook to element 0."""
    kv = np.empty_like(velocity)
    kv[:] = 0.0
    kv[0] = top_spring * velocity[0]
    if velocity.size > 1:
        stretch_rate = velocity[:-1] - velocity[1:]
        kv[:-1] += springs * stretch_rate
        kv[1:] -= springs * stretch_rate
    return kv


def solve_friction_step(off_diagonal, diagonal, rhs, impulse_bound, at_rest, velocity):
    """Find v with A v = rhs + p, |p_i| <= b_i and p_i = -b_i sign(v_i) where v_i != 0.

    A is the symmetric tridiagonal matrix (``diagonal``, ``off_diagonal``), ``impulse_bound``
    b = h c the friction impulse bound (N s), ``at_rest`` the elements at rest at the start
    and ``velocity`` their velocities then (the sliding directions guessed first).
    Returns v and the friction impulse p.
    """
    n = diagonal.size
    stuck = at_rest.copy()
    direction = np.sign(velocity)
    seen = set()
    one_at_a_time = False
    for _ in range(8 * n + 40):
        key = (stuck.tobytes(), direction.tobytes())
        if key in seen:
            one_at_a_time = True
        seen.add(key)
        v = _solve_active_set(off_diagonal, diagonal, rhs, impulse_bound, stuck, direction)
        impulse = _matvec(off_diagonal, diagonal, v) - rhs
        release = stuck & (np.abs(impulse) > impulse_bound * (1.0 + 1e-12) + 1e-300)
        reverse = ~stuck & (v * direction <= 0.0)
        if not release.any() and not reverse.any():
            impulse[~stuck] = -impulse_bound[~stuck] * direction[~stuck]
            return v, impulse
        if one_at_a_time:
            first = int(np.argmax(release | reverse))
            release = release & (np.arange(n) == first)
            reverse = reverse & (np.arange(n) == first)
        direction[release] = -np.sign(impulse[release])
        stuck[release] = False
        stuck[reverse] = True
        v[reverse] = 0.0
    return _projected_gauss_seidel(off_diagonal, diagonal, rhs, impulse_bound, np.where(stuck, 0.0, v))


def _solve_active_set(off_diagonal, diagonal, rhs, impulse_bound, stuck, direction):
    """Solve with v_i = 0 on stuck elements and p_i = -b_i direction_i on sliding ones."""
    diag = np.where(stuck, 1.0, diagonal)
    b = np.where(stuck, 0.0, rhs - impulse_bound * direction)
    if diag.size == 1:
        return b / diag
    upper = np.where(stuck[:-1], 0.0, off_diagonal)
    lower = np.where(stuck[1:], 0.0, off_diagonal)
    return solve_tridiagonal(lower, diag, upper, b)


def _matvec(off_diagonal, diagonal, v):
    product = diagonal * v
    if v.size > 1:
        product[:-1] += off_diagonal * v[1:]
        product[1:] += off_diagonal * v[:-1]
    return product


def _projected_gauss_seidel(off_diagonal, diagonal, rhs, impulse_bound, v, sweeps=10000, tolerance=1e-14):
    """Coordinate descent on 1/2 v'Av - rhs'v + sum b|v| (converges for SPD A)."""
    n = v.size
    off = np.concatenate([[0.0], off_diagonal, [0.0]])
    v = v.copy()
    scale = np.abs(rhs).max() + impulse_bound.max() + 1e-300
    for _ in range(sweeps):
        largest_change = 0.0
        for i in range(n):
            neighbours = off[i] * (v[i - 1] if i > 0 else 0.0) + off[i + 1] * (v[i + 1] if i < n - 1 else 0.0)
            residual = rhs[i] - neighbours
            new = np.sign(residual) * max(abs(residual) - impulse_bound[i], 0.0) / diagonal[i]
            largest_change = max(largest_change, abs(new - v[i]) * diagonal[i])
            v[i] = new
        if largest_change <= tolerance * scale:
            break
    impulse = _matvec(off_diagonal, diagonal, v) - rhs
    return v, impulse
