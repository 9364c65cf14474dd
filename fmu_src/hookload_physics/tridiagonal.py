"""Solution of tridiagonal linear systems (the implicit step of a lumped chain)."""
from __future__ import annotations

import numpy as np


def solve_tridiagonal(lower, diagonal, upper, rhs):
    """Solve T x = rhs for T with sub-diagonal ``lower`` (n-1), ``diagonal`` (n) and
    super-diagonal ``upper`` (n-1) by the Thomas algorithm (Golub & Van Loan, Matrix
    Computations, 4.3.6); stable without pivoting for the diagonally dominant matrices of
    this model.  O(n)."""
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
