"""Compiled explicit Runge-Kutta steps: RK4, DOPRI5 and DOP853, with their dense outputs.

One attempt computes the stages of a step in the chart of the step's start (Munthe-Kaas), the
new state and, for the adaptive pairs, the error norm; the step-size control is in
:mod:`softloco.integrate.driver`. Notation: ``K`` (stages + extras, n) holds the stage
derivatives, ``K[s]`` the derivative at the new point (first same as last).
"""

import math

import numba
import numpy as np

from softloco.integrate.system import derivative
from softloco.integrate.tableaus import METHOD_DOP853, METHOD_DOPRI5


@numba.njit(cache=True)
def rms_norm(x, scale):
    """Root-mean-square norm of ``x / scale`` (both (n,))."""
    total = 0.0
    for i in range(x.shape[0]):
        r = x[i] / scale[i]
        total += r * r
    return math.sqrt(total / x.shape[0])


@numba.njit(cache=True)
def _combine(y, h, weights, K, count, out):
    """out = y + h sum_{j < count} weights[j] K[j]."""
    out[:] = y
    for j in range(count):
        w = h * weights[j]
        if w != 0.0:
            for i in range(y.shape[0]):
                out[i] += w * K[j, i]


@numba.njit(cache=True, inline="always")
def erk_attempt(system, tab, t, anchor, y, f, h, K, y_new):
    """Stages of one explicit step of size h (s) from (t, y); writes ``y_new`` and ``K[:s+1]``.

    Returns the number of right-hand-side evaluations made (s).
    """
    s = tab.b.shape[0]
    stage = np.empty_like(y)
    K[0] = f
    for i in range(1, s):
        _combine(y, h, tab.a[i], K, i, stage)
        derivative(system, t + tab.c[i] * h, anchor, stage, K[i])
    _combine(y, h, tab.b, K, s, y_new)
    derivative(system, t + h, anchor, y_new, K[s])
    return s


@numba.njit(cache=True)
def error_norm(method, tab, K, h, y, y_new, rtol, atol):
    """Scaled error norm of the embedded estimate (< 1: accept); NaN/inf if not finite.

    DOPRI5: RMS norm of ``h K^T e``; DOP853: Hairer's combination of its 5th- and 3rd-order
    estimates, ``|h| |e5|^2 / sqrt(|e5|^2 + 0.01 |e3|^2) / sqrt(n)``.
    """
    n = y.shape[0]
    s1 = tab.e.shape[0]
    err5, err3 = 0.0, 0.0
    for i in range(n):
        scale = atol[i] + rtol * max(abs(y[i]), abs(y_new[i]))
        e5, e3 = 0.0, 0.0
        for j in range(s1):
            e5 += tab.e[j] * K[j, i]
            e3 += tab.e3[j] * K[j, i]
        err5 += (e5 / scale) ** 2
        err3 += (e3 / scale) ** 2
    if method == METHOD_DOP853:
        if err5 == 0.0 and err3 == 0.0:
            return 0.0
        return abs(h) * err5 / math.sqrt((err5 + 0.01 * err3) * n)
    return abs(h) * math.sqrt(err5 / n)


@numba.njit(cache=True, inline="always")
def prepare_dense(system, method, tab, t, anchor, y, y_new, h, K, dense):
    """Dense-output coefficients of the step just taken, in ``dense`` (7, n).

    DOPRI5: ``h K^T P`` (4 rows); DOP853: the 7 rows of Hairer's interpolant (3 extra stages,
    counted in the returned number of evaluations); RK4 and others: cubic Hermite data
    ``[y_new - y, h f, h f_new]``.
    """
    n = y.shape[0]
    s = tab.b.shape[0]
    if method == METHOD_DOPRI5:
        for k in range(tab.dense.shape[1]):
            for i in range(n):
                acc = 0.0
                for j in range(s + 1):
                    acc += K[j, i] * tab.dense[j, k]
                dense[k, i] = h * acc
        return 0
    if method == METHOD_DOP853:
        stage = np.empty(n)
        for e in range(tab.c_extra.shape[0]):
            _combine(y, h, tab.a_extra[e], K, s + 1 + e, stage)
            derivative(system, t + tab.c_extra[e] * h, anchor, stage, K[s + 1 + e])
        for i in range(n):
            delta = y_new[i] - y[i]
            dense[0, i] = delta
            dense[1, i] = h * K[0, i] - delta
            dense[2, i] = 2.0 * delta - h * (K[s, i] + K[0, i])
        for k in range(tab.dense.shape[0]):
            for i in range(n):
                acc = 0.0
                for j in range(tab.dense.shape[1]):
                    acc += tab.dense[k, j] * K[j, i]
                dense[3 + k, i] = h * acc
        return tab.c_extra.shape[0]
    for i in range(n):
        dense[0, i] = y_new[i] - y[i]
        dense[1, i] = h * K[0, i]
        dense[2, i] = h * K[s, i]
    return 0


@numba.njit(cache=True)
def dense_value(method, dense, y, x, out):
    """State at the fraction x in [0, 1] of the step, from :func:`prepare_dense`'s ``dense``."""
    n = y.shape[0]
    if method == METHOD_DOPRI5:
        for i in range(n):
            acc = 0.0
            for k in range(3, -1, -1):
                acc = (acc + dense[k, i]) * x
            out[i] = y[i] + acc
    elif method == METHOD_DOP853:
        for i in range(n):
            acc = 0.0
            for k in range(6, -1, -1):
                acc += dense[k, i]
                acc *= x if k % 2 == 0 else 1.0 - x
            out[i] = y[i] + acc
    else:
        # cubic Hermite on (y, h f) at x = 0 and (y_new, h f_new) at x = 1
        h00 = 1.0 - x * x * (3.0 - 2.0 * x)
        h10 = x * (1.0 - x) * (1.0 - x)
        h11 = x * x * (x - 1.0)
        for i in range(n):
            out[i] = (y[i] * h00 + (y[i] + dense[0, i]) * (1.0 - h00) + dense[1, i] * h10
                      + dense[2, i] * h11)
