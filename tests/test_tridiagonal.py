"""The tridiagonal solvers against numpy.linalg.solve on random diagonally dominant systems."""
import numpy as np
import pytest

from hookload_physics.tridiagonal import (CYCLIC_REDUCTION_ABOVE, solve_cyclic_reduction, solve_thomas,
                                          solve_tridiagonal)

SIZES = [*range(1, 70), 127, 128, 129, 255, 256, 257, 300, 511, 512, 513, 777, 1000, 1024, 1025, 1100]


def random_system(n: int, seed: int, decoupled: bool = False):
    """A strictly diagonally dominant system with diagonals of either sign; ``decoupled`` zeroes
    random couplings, as the stuck elements of a friction step do."""
    rng = np.random.default_rng(seed)
    lower, upper = rng.uniform(-1.0, 1.0, n - 1), rng.uniform(-1.0, 1.0, n - 1)
    if decoupled:
        lower[rng.random(n - 1) < 0.3] = 0.0
        upper[rng.random(n - 1) < 0.3] = 0.0
    diagonal = rng.uniform(2.05, 6.0, n) * rng.choice([-1.0, 1.0], n)
    rhs = rng.normal(0.0, 1e3, n)
    matrix = np.diag(diagonal) + np.diag(lower, -1) + np.diag(upper, 1)
    return lower, diagonal, upper, rhs, np.linalg.solve(matrix, rhs)


@pytest.mark.parametrize("n", SIZES)
def test_cyclic_reduction_matches_dense_solve(n):
    for seed, decoupled in ((n, False), (n + 5000, True)):
        lower, diagonal, upper, rhs, expected = random_system(n, seed, decoupled)
        x = solve_cyclic_reduction(lower, diagonal, upper, rhs)
        assert x.shape == (n,)
        np.testing.assert_allclose(x, expected, rtol=1e-11, atol=1e-11 * np.abs(expected).max())


@pytest.mark.parametrize("n", [1, 2, 3, 10, 64, 65, 200, 1000])
def test_thomas_matches_dense_solve(n):
    lower, diagonal, upper, rhs, expected = random_system(n, 7 * n)
    np.testing.assert_allclose(solve_thomas(lower, diagonal, upper, rhs), expected, rtol=1e-11,
                               atol=1e-11 * np.abs(expected).max())


def test_inputs_are_left_unchanged():
    lower, diagonal, upper, rhs, _ = random_system(600, 3)
    copies = [array.copy() for array in (lower, diagonal, upper, rhs)]
    solve_cyclic_reduction(lower, diagonal, upper, rhs)
    for array, copy in zip((lower, diagonal, upper, rhs), copies):
        assert np.array_equal(array, copy)


@pytest.mark.parametrize("n", [1, 10, CYCLIC_REDUCTION_ABOVE])
def test_small_systems_keep_the_thomas_algorithm_bit_for_bit(n):
    lower, diagonal, upper, rhs, _ = random_system(n, 11)
    assert np.array_equal(solve_tridiagonal(lower, diagonal, upper, rhs), solve_thomas(lower, diagonal, upper, rhs))


def test_long_systems_use_cyclic_reduction():
    lower, diagonal, upper, rhs, _ = random_system(CYCLIC_REDUCTION_ABOVE + 1, 13)
    assert np.array_equal(solve_tridiagonal(lower, diagonal, upper, rhs),
                          solve_cyclic_reduction(lower, diagonal, upper, rhs))
