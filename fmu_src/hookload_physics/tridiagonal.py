"""Solution of tridiagonal linear systems (the implicit step of a lumped chain).

Small systems (the laboratory string's few elements) are solved by the Thomas algorithm in
plain Python, which is fastest there; above :data:`CYCLIC_REDUCTION_ABOVE` unknowns the
Python loop dominates a long string's step, and parallel cyclic reduction in numpy takes over.
"""
from __future__ import annotations

import numpy as np

CYCLIC_REDUCTION_ABOVE = 256


def solve_tridiagonal(lower, diagonal, upper, rhs):
    """Solve T x = rhs for T with sub-diagonal ``lower`` (n-1), ``diagonal`` (n) and
    super-diagonal ``upper`` (n-1); stable without pivoting for the diagonally dominant
    matrices of this model.  Thomas algorithm up to :data:`CYCLIC_REDUCTION_ABOVE` unknowns,
    parallel cyclic reduction above."""
    if len(diagonal) > CYCLIC_REDUCTION_ABOVE:
        return solve_cyclic_reduction(lower, diagonal, upper, rhs)
    return solve_thomas(lower, diagonal, upper, rhs)


def solve_thomas(lower, diagonal, upper, rhs):
    """The Thomas algorithm (Golub & Van Loan, Matrix Computations, 4.3.6).  O(n)."""
    n = len(diagonal)
    lower = lower.tolist()
    upper = upper.tolist()
    c = [0.0] * n
    d = [0.0] * n
    pivot = float(diagonal[0])
    c[0] = upper[0] / pivot if n > 1 else 0.0
    d[0] = float(rhs[0]) / pivot
    diagonal_list = diagonal.tolist()
    rhs_list = rhs.tolist()
    for i in range(1, n):
        pivot = diagonal_list[i] - lower[i - 1] * c[i - 1]
        if i < n - 1:
            c[i] = upper[i] / pivot
        d[i] = (rhs_list[i] - lower[i - 1] * d[i - 1]) / pivot
    x = [0.0] * n
    x[-1] = d[-1]
    for i in range(n - 2, -1, -1):
        x[i] = d[i] - c[i] * x[i + 1]
    return np.array(x)


def solve_cyclic_reduction(lower, diagonal, upper, rhs):
    """Parallel cyclic reduction (Hockney & Jesshope, Parallel Computers).  Every row,
    scaled to a unit diagonal, is combined at stride s = 1, 2, 4, ... with rows i - s and
    i + s so that its couplings move to rows i - 2s and i + 2s; after ceil(log2 n) levels
    every row stands alone.  O(n log n) work in O(log n) vector operations."""
    n = len(diagonal)
    pad = 1 << (n - 1).bit_length()
    inside = slice(pad, pad + n)
    # Rows outside the matrix are identity rows with a zero right-hand side.
    a, c, d = np.zeros(n + 2 * pad), np.zeros(n + 2 * pad), np.zeros(n + 2 * pad)
    scale = np.asarray(diagonal, dtype=float)
    a[pad + 1:pad + n] = lower / scale[1:]
    c[pad:pad + n - 1] = upper / scale[:-1]
    d[inside] = rhs / scale
    own_a, own_c, own_d = a[inside], c[inside], d[inside]
    pivot, term, new_a, new_c, new_d = (np.empty(n) for _ in range(5))
    stride = 1
    while stride < n:
        below = slice(pad - stride, pad - stride + n)
        above = slice(pad + stride, pad + stride + n)
        np.multiply(own_a, c[below], out=pivot)
        np.multiply(own_c, a[above], out=term)
        pivot += term
        pivot -= 1.0
        np.multiply(own_a, d[below], out=new_d)
        np.multiply(own_c, d[above], out=term)
        new_d += term
        new_d -= own_d
        np.multiply(own_a, a[below], out=new_a)
        np.multiply(own_c, c[above], out=new_c)
        np.divide(new_a, pivot, out=own_a)
        np.divide(new_c, pivot, out=own_c)
        np.divide(new_d, pivot, out=own_d)
        stride *= 2
    return own_d.copy()
