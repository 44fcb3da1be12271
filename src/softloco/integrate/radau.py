"""Compiled Radau IIA (order 5) for stiff systems: Jacobian, simplified Newton, one step.

The algorithm is Hairer and Wanner's RADAU5 (*Solving ODEs II*, Sec. IV.8) as SciPy's ``Radau``
writes it, compiled, with two changes for the Lie-group state:

* every step starts in the chart of its initial pose (theta = 0), so the Newton starting guess
  extrapolated from the last step's collocation polynomial is shifted by that polynomial's end
  value (a first-order change of chart, enough for a starting guess);
* the Jacobian is structured: the kinematic rows are exact (``d theta_dot / d theta =
  -ad(eta_0) / 2`` and ``I`` at theta = 0, ``dq_dot / d dq = I`` for free coordinates), the
  dynamic rows are forward differences, one evaluation per free column (12 + 2 n_free);
  the Newton matrices are factored by blocks on these kinematic rows (a Schur complement on
  the n - 6 - nq velocity rows: for the 50-segment fish 55 x 55 instead of 110 x 110 LU
  factors, about a fifth of the work).
"""

import math

import numba
import numpy as np

from softloco._numba_cache import opaque
from softloco.integrate.carry import (
    C_JAC_CURRENT,
    C_NFEV,
    C_NJEV,
    C_NLU,
)
from softloco.integrate.explicit import rms_norm
from softloco.integrate.linalg import lu_factor, lu_solve
from softloco.integrate.system import Q_START, derivative, state_rates
from softloco.integrate.tableaus import (
    RADAU_C,
    RADAU_E,
    RADAU_MU_COMPLEX,
    RADAU_MU_REAL,
    RADAU_P,
    RADAU_T,
    RADAU_TI,
)
from softloco.spatial.lie import ad

NEWTON_MAXITER = 6
_EPS = np.finfo(np.float64).eps
_SQRT_EPS = math.sqrt(_EPS)


#: values of ``counters[C_JAC_CURRENT]``: the Jacobian was not computed at the current state,
#: computed there whole, or only its velocity columns were (its position columns are older)
JAC_STALE = 0
JAC_FULL = 1
JAC_VELOCITIES = 2


@numba.njit(cache=True, inline="always")
def _is_position(col, nq):
    """True for the columns of the positions (theta, q) of the state."""
    return col < 6 or Q_START <= col < Q_START + nq


@numba.njit(cache=True, inline="always")
def jacobian(system, t, anchor, y, f, rtol, atol, jac, counters, velocities_only=False):
    """Structured Jacobian (n, n) of dy/dt at (t, y), theta = 0, written into ``jac``.

    ``velocities_only``: recompute the kinematic rows and the columns of the velocities
    (eta_0, dq, z) only, keeping the position columns of ``jac`` (n - 6 - nq evaluations
    instead of n, one more where the point loads have a flow). On the dead fish in the vortex
    street the velocity columns are where the Jacobian changes (the hydrodynamic forces'
    dependence on the relative velocity): over one to three samples of the run they move the
    Newton contraction rate by 1e-3 to 6e-3, the position columns by 3e-5 to 1.4e-4.

    The position columns come first; the velocity columns, which do not move the material
    points, then reuse the ambient flow that one evaluation at y samples for them
    (:func:`~softloco.integrate.system.state_rates`, ``flow_given``): the same values, without
    the flow's cost per column (the vortex street: 14.5 of the fish's 57 us per evaluation).
    """
    n = y.shape[0]
    nq = system.nq
    if not velocities_only:
        jac[:, :] = 0.0
        for r in range(6):
            jac[r, 6 + r] = 1.0
        for k in range(system.nv):
            if not system.imposed[k]:
                jac[Q_START + k, Q_START + nq + k] = 1.0
    half_ad = -0.5 * ad(y[6:12])
    for r in range(6):
        for col in range(6):
            jac[r, col] = half_ad[r, col]
    perturbed = y.copy()
    fp = np.empty(n)
    if not velocities_only:
        for col in range(n):
            if _is_position(col, nq):
                _difference_column(system, t, anchor, y, f, rtol, atol, jac, counters, col,
                                   perturbed, fp, opaque(False))
    flow_given = system.point_loads.flows.kind.shape[0] > 0
    if flow_given:                 # the flow at y's points, for the velocity columns
        derivative(system, t, anchor, y, fp)
        counters[C_NFEV] += 1
    for col in range(n):
        if not _is_position(col, nq):
            _difference_column(system, t, anchor, y, f, rtol, atol, jac, counters, col,
                               perturbed, fp, opaque(flow_given))
    counters[C_NJEV] += 1
    counters[C_JAC_CURRENT] = JAC_VELOCITIES if velocities_only else JAC_FULL


@numba.njit(cache=True, inline="always")
def _difference_column(system, t, anchor, y, f, rtol, atol, jac, counters, col, perturbed, fp,
                       flow_given):
    """Column ``col`` of the dynamic rows of ``jac`` by a forward difference from (y, f);
    ``perturbed`` is y on entry and on return, ``fp`` work (n,)."""
    nq = system.nq
    if Q_START <= col < Q_START + 2 * nq and system.imposed[(col - Q_START) % nq]:
        return     # imposed coordinates: the right-hand side does not depend on them
    delta = _SQRT_EPS * max(abs(y[col]), atol[col] / rtol)
    perturbed[col] = y[col] + delta
    delta = perturbed[col] - y[col]
    state_rates(system, t, anchor, perturbed, fp, flow_given)
    perturbed[col] = y[col]
    counters[C_NFEV] += 1
    for r in range(6, 12):
        jac[r, col] = (fp[r] - f[r]) / delta
    for r in range(Q_START + nq, y.shape[0]):
        jac[r, col] = (fp[r] - f[r]) / delta


@numba.njit(cache=True, inline="always")
def _velocity_row(j, nq):
    """Row in the state of the j-th velocity component (eta_0, then dq and the controller)."""
    return 6 + j if j < 6 else 6 + nq + j


@numba.njit(cache=True)
def _factor_blocks(jac, nq, gamma, lu, pivots, block):
    """Factor ``gamma I - J`` by blocks, using the kinematic rows :func:`jacobian` writes.

    With the positions p = (theta, q) (6 + nq) and the velocities v = (eta_0, dq, z) (m), J is
    [[A, E], [J_p, J_v]]: A = J[:6, :6] on theta (zero on q), E = I on eta_0 and the 0/1
    diagonal of ``dq_dot / d dq`` on dq. So D = gamma I - A is block diagonal and the Newton
    system reduces to the Schur complement ``S = gamma I - J_v - J_p D^-1 E`` (m, m), factored
    into ``lu``, ``pivots``; ``block`` (6, 6) receives ``(gamma I - A_theta)^-1``. False if
    singular.
    """
    d = np.empty_like(block)
    for r in range(6):
        for col in range(6):
            d[r, col] = -jac[r, col]
        d[r, r] += gamma
    p6 = np.empty(6, dtype=np.int64)
    if not lu_factor(d, p6):
        return False
    e = np.empty_like(block[0])
    for col in range(6):
        e[:] = 0.0
        e[col] = 1.0
        lu_solve(d, p6, e)
        for r in range(6):
            block[r, col] = e[r]
    m = lu.shape[0]
    for j in range(m):
        row = _velocity_row(j, nq)
        for col in range(m):
            lu[j, col] = -jac[row, _velocity_row(col, nq)]
        lu[j, j] += gamma
        for col in range(6):
            acc = 0.0 * gamma
            for i in range(6):
                acc += jac[row, i] * block[i, col]
            lu[j, col] -= acc
        for k in range(nq):
            lu[j, 6 + k] -= jac[row, Q_START + k] * jac[Q_START + k, Q_START + nq + k] / gamma
    return lu_factor(lu, pivots)


@numba.njit(cache=True)
def newton_solve(jac, nq, gamma, lu, pivots, block, b):
    """Solve ``(gamma I - J) x = b`` (n,) in place from the factors of :func:`_factor_blocks`:
    u = D^-1 b_p, then S x_v = b_v + J_p u, then x_p = u + D^-1 E x_v."""
    m = lu.shape[0]
    u = np.empty_like(b)
    for i in range(6):
        acc = 0.0 * b[0]
        for col in range(6):
            acc += block[i, col] * b[col]
        u[i] = acc
    for k in range(nq):
        u[6 + k] = b[Q_START + k] / gamma
    s = np.empty_like(b)
    for j in range(m):
        row = _velocity_row(j, nq)
        acc = b[row]
        for i in range(6):
            acc += jac[row, i] * u[i]
        for k in range(nq):
            acc += jac[row, Q_START + k] * u[6 + k]
        s[j] = acc
    lu_solve(lu, pivots, s)
    for i in range(6):
        acc = u[i]
        for col in range(6):
            acc += block[i, col] * s[col]
        b[i] = acc
    for k in range(nq):
        b[Q_START + k] = u[6 + k] + jac[Q_START + k, Q_START + nq + k] * s[6 + k] / gamma
    for j in range(m):
        b[_velocity_row(j, nq)] = s[j]


@numba.njit(cache=True)
def factor_newton_matrices(jac, nq, h, work, counters):
    """Factor ``mu_real / h I - J`` and ``mu_complex / h I - J`` (by blocks, ``nq`` joint
    coordinates); False if singular."""
    counters[C_NLU] += 1
    ok = _factor_blocks(jac, nq, RADAU_MU_REAL / h, work.lu_real, work.pivots_real,
                        work.block_real)
    ok = _factor_blocks(jac, nq, RADAU_MU_COMPLEX / h, work.lu_complex, work.pivots_complex,
                        work.block_complex) and ok
    work.valid[0] = 1 if ok else 0
    return ok


@numba.njit(cache=True)
def starting_guess(sol, have_sol, h, h_prev, Z):
    """Newton starting guess Z (3, n): the last step's collocation polynomial extrapolated to
    ``t + c_i h``, minus its value at the step's end (the change of chart); zero if none."""
    Z[:, :] = 0.0
    if not have_sol:
        return
    n = sol.shape[0]
    for i in range(3):
        x = 1.0 + h * RADAU_C[i] / h_prev
        for r in range(n):
            Z[i, r] = (sol[r, 0] * (x - 1.0) + sol[r, 1] * (x * x - 1.0)
                       + sol[r, 2] * (x * x * x - 1.0))


@numba.njit(cache=True, inline="always")
def solve_collocation(system, t, anchor, y, h, Z, scale, tol, jac, work, counters):
    """Simplified Newton iteration on the collocation system (Z (3, n) updated in place), with
    the Jacobian ``jac`` (n, n) whose Newton matrices ``work`` holds factored.

    Returns (converged, iterations, rate of convergence or NaN).
    """
    n = y.shape[0]
    W = RADAU_TI @ Z
    F = np.empty((3, n))
    stage = np.empty(n)
    f_real = np.empty(n)
    f_complex = np.empty(n, dtype=np.complex128)
    mu_real = RADAU_MU_REAL / h
    mu_complex = RADAU_MU_COMPLEX / h
    dw_norm_old, rate = math.nan, math.nan
    for k in range(NEWTON_MAXITER):
        for i in range(3):
            for r in range(n):
                stage[r] = y[r] + Z[i, r]
            derivative(system, t + RADAU_C[i] * h, anchor, stage, F[i])
        counters[C_NFEV] += 3
        if not np.all(np.isfinite(F)):
            return False, k + 1, rate
        for r in range(n):
            f_real[r] = (RADAU_TI[0, 0] * F[0, r] + RADAU_TI[0, 1] * F[1, r]
                         + RADAU_TI[0, 2] * F[2, r] - mu_real * W[0, r])
            f_complex[r] = (complex(RADAU_TI[1, 0], RADAU_TI[2, 0]) * F[0, r]
                            + complex(RADAU_TI[1, 1], RADAU_TI[2, 1]) * F[1, r]
                            + complex(RADAU_TI[1, 2], RADAU_TI[2, 2]) * F[2, r]
                            - mu_complex * complex(W[1, r], W[2, r]))
        newton_solve(jac, system.nq, mu_real, work.lu_real, work.pivots_real,
                     work.block_real, f_real)
        newton_solve(jac, system.nq, mu_complex, work.lu_complex, work.pivots_complex,
                     work.block_complex, f_complex)
        total = 0.0
        for r in range(n):
            total += ((f_real[r] / scale[r]) ** 2 + (f_complex[r].real / scale[r]) ** 2
                      + (f_complex[r].imag / scale[r]) ** 2)
        dw_norm = math.sqrt(total / (3 * n))
        if not math.isnan(dw_norm_old):
            rate = dw_norm / dw_norm_old
        if not math.isnan(rate) and (
                rate >= 1.0 or rate ** (NEWTON_MAXITER - k) / (1.0 - rate) * dw_norm > tol):
            return False, k + 1, rate
        for r in range(n):
            W[0, r] += f_real[r]
            W[1, r] += f_complex[r].real
            W[2, r] += f_complex[r].imag
        Z[:, :] = RADAU_T @ W
        if dw_norm == 0.0 or (not math.isnan(rate) and rate / (1.0 - rate) * dw_norm < tol):
            return True, k + 1, rate
        dw_norm_old = dw_norm
    return False, NEWTON_MAXITER, rate


@numba.njit(cache=True, inline="always")
def newton_tolerance(rtol):
    """Stopping tolerance ``kappa`` of the Newton iteration in the step's error norm (the norm
    in which an accepted step's error estimate is below 1): SciPy's ``min(0.03, sqrt(rtol))``,
    never below 10 eps / rtol. (A looser 0.03 at every rtol, inside Hairer and Wanner's range
    of 0.01-0.1, with RADAU5's test of the first iteration, halved the dead fish's evaluations
    at rtol 1e-5 but moved its centre line 77 times further from a run at rtol 1e-7: its stage
    errors then exceed the truncation errors, which the error estimate bounds very
    conservatively there. RADAU5's first-iteration test alone gained 3.5 % of the fish's
    evaluations, and cost the eel 15 times its accuracy.)"""
    return max(10.0 * _EPS / rtol, min(0.03, math.sqrt(rtol)))


@numba.njit(cache=True)
def predict_factor(h_abs, h_abs_old, error, error_old):
    """Gustafsson's predictive step-size factor (Hairer-Wanner IV.8 (8.21))."""
    if math.isnan(error_old) or math.isnan(h_abs_old) or error == 0.0:
        multiplier = 1.0
    else:
        multiplier = h_abs / h_abs_old * (error_old / error) ** 0.25
    if error == 0.0:
        return math.inf
    return min(1.0, multiplier) * error ** -0.25


@numba.njit(cache=True, inline="always")
def error_estimate(system, t, anchor, y, f, Z, h, y_new, rtol, atol, retry, jac, work,
                   counters):
    """Radau's embedded error norm of the step (Z the converged stages, ``jac`` the Jacobian
    of the factors in ``work``)."""
    n = y.shape[0]
    ze = np.empty(n)
    for r in range(n):
        ze[r] = (Z[0, r] * RADAU_E[0] + Z[1, r] * RADAU_E[1] + Z[2, r] * RADAU_E[2]) / h
    error = f + ze
    mu_real = RADAU_MU_REAL / h
    newton_solve(jac, system.nq, mu_real, work.lu_real, work.pivots_real, work.block_real,
                 error)
    scale = np.empty(n)
    for r in range(n):
        scale[r] = atol[r] + rtol * max(abs(y[r]), abs(y_new[r]))
    norm = rms_norm(error, scale)
    if retry and norm > 1.0:
        # after a rejection, one more solve with f(y + error) filters stiff components
        fe = np.empty(n)
        derivative(system, t, anchor, y + error, fe)
        counters[C_NFEV] += 1
        error = fe + ze
        newton_solve(jac, system.nq, mu_real, work.lu_real, work.pivots_real,
                     work.block_real, error)
        norm = rms_norm(error, scale)
    return norm


@numba.njit(cache=True)
def dense_coefficients(Z, out):
    """Collocation polynomial ``Z^T P`` (n, 3): y(t + x h) = y + out @ [x, x^2, x^3]."""
    out[:, :] = Z.T @ RADAU_P


@numba.njit(cache=True)
def dense_value(sol, y, x, out):
    """State at the fraction x of the last step from its collocation polynomial ``sol``."""
    for r in range(y.shape[0]):
        out[r] = y[r] + x * (sol[r, 0] + x * (sol[r, 1] + x * sol[r, 2]))
