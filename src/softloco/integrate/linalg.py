"""Dense LU factorisation with partial pivoting, compiled, for real and complex matrices.

The implicit integrator factors its Newton matrices once and solves with them many times;
Numba offers ``np.linalg.solve`` (which refactors every call) but no separate factor and solve.
Both functions compile for float64 and complex128 arrays alike.
"""

import numba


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
                for col in range(k + 1, n):
                    a[r, col] -= factor * a[k, col]
    return True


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

