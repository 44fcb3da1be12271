"""Dense LU factorisation with partial pivoting, compiled, for real and complex matrices.

The implicit integrator factors its Newton matrices once and solves with them many times;
Numba offers ``np.linalg.solve`` (which refactors every call) but no separate factor and solve.
Both functions compile for float64 and complex128 arrays alike.
"""

import numba
import numpy as np


@numba.njit(cache=True)
def lu_factor(a, pivots):
    """Factor ``a`` (n, n) in place into L U (unit lower L below the diagonal); ``pivots`` (n,)
    int64 receives the row swaps. Returns False if a pivot is exactly zero (singular)."""
    n = a.shape[0]
    for k in range(n):
        p = k
        largest = abs(a[k, k])
        for r in range(k + 1, n):
            if abs(a[r, k]) > largest:
                largest, p = abs(a[r, k]), r
        pivots[k] = p
        if largest == 0.0:
            return False
        if p != k:
            for col in range(n):
                a[k, col], a[p, col] = a[p, col], a[k, col]
        inverse = 1.0 / a[k, k]
        for r in range(k + 1, n):
            factor = a[r, k] * inverse
            a[r, k] = factor
            if factor != 0.0:
                _eliminate(a[r], a[k], factor, np.uint64(k + 1), np.uint64(n))
    return True


@numba.njit(cache=True)
def _eliminate(row, pivot_row, factor, start, stop):
    """``row[start:stop] -= factor * pivot_row[start:stop]`` (1-D rows). The bounds are
    unsigned so that the indices need no wrap-around test: LLVM then vectorises the loop (the
    same operations element by element, so the same numbers to the bit), which it does not
    for the signed indices of the 2-D loop (a 55 x 55 real factorisation 34 -> 13 us, a
    complex one 75 -> 52 us in compiled loops)."""
    for col in range(start, stop):
        row[col] -= factor * pivot_row[col]


@numba.njit(cache=True)
def lu_solve(lu, pivots, b):
    """Solve ``A x = b`` in place in ``b`` (n,) from the factors of :func:`lu_factor`."""
    n = lu.shape[0]
    for k in range(n):
        p = pivots[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for r in range(n):
        acc = b[r]
        for col in range(r):
            acc -= lu[r, col] * b[col]
        b[r] = acc
    for r in range(n - 1, -1, -1):
        acc = b[r]
        for col in range(r + 1, n):
            acc -= lu[r, col] * b[col]
        b[r] = acc / lu[r, r]

