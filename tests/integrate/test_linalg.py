"""The compiled LU factorisation of Radau's Newton matrices against LAPACK's."""

import numpy as np
import pytest
import scipy.linalg

from softloco.integrate.linalg import lu_factor, lu_solve


@pytest.mark.parametrize("n", [1, 7, 55])
def test_real_factors_and_pivots_equal_lapacks(n):
    a = np.random.default_rng(n).normal(size=(n, n))
    lu, pivots = a.copy(), np.zeros(n, dtype=np.int64)
    assert lu_factor(lu, pivots)
    expected_lu, expected_pivots = scipy.linalg.lu_factor(a)    # LAPACK getrf, same pivoting
    np.testing.assert_array_equal(pivots, expected_pivots)
    assert np.abs(lu - expected_lu).max() < 1e-13 * np.abs(expected_lu).max()


@pytest.mark.parametrize("dtype", [float, complex])
@pytest.mark.parametrize("n", [1, 7, 55])
def test_solve_equals_a_dense_solve(n, dtype):
    rng = np.random.default_rng(3 * n)
    a = rng.normal(size=(n, n)).astype(dtype)
    b = rng.normal(size=n).astype(dtype)
    if dtype is complex:
        a += 1j * rng.normal(size=(n, n))
        b += 1j * rng.normal(size=n)
    lu, pivots = a.copy(), np.zeros(n, dtype=np.int64)
    assert lu_factor(lu, pivots)
    x = b.copy()
    lu_solve(lu, pivots, x)
    expected = np.linalg.solve(a, b)
    assert np.abs(x - expected).max() < 1e-12 * np.abs(expected).max()


def test_a_zero_column_is_singular():
    a = np.random.default_rng(0).normal(size=(5, 5))
    a[:, 2] = 0.0
    assert not lu_factor(a, np.zeros(5, dtype=np.int64))
