"""Coefficients of the Runge-Kutta methods, as the arrays the compiled steppers read.

The explicit pairs are Dormand and Prince's: DOPRI5 (order 5 with a 4th-order error estimate and
a 4th-order dense output, the method of MATLAB's ode45) and DOP853 (order 8, error estimates of
orders 5 and 3, 7th-order dense output from three extra stages), taken from SciPy's public
``RK45`` and ``DOP853`` classes so that no coefficient is retyped. Radau IIA of order 5 (three
stages, stiffly accurate, L-stable) follows Hairer and Wanner, *Solving ODEs II*, Sec. IV.8,
with the eigen-decomposition of its matrix used by the simplified Newton iteration.
"""

from typing import NamedTuple

import numpy as np
from scipy.integrate import DOP853, RK45

METHOD_RK4 = 0
METHOD_DOPRI5 = 1
METHOD_DOP853 = 2
METHOD_RADAU = 3
METHOD_VERLET = 4

#: public names of the methods, as ``simulate(method=...)`` takes them
METHODS = {"rk4": METHOD_RK4, "dopri5": METHOD_DOPRI5, "dop853": METHOD_DOP853,
           "radau": METHOD_RADAU, "verlet": METHOD_VERLET}
#: order of each method (position Verlet's with velocity-dependent forces too, by its predicted
#: midpoint velocities: :mod:`softloco.integrate.verlet`)
ORDERS = {"rk4": 4, "dopri5": 5, "dop853": 8, "radau": 5, "verlet": 2}
#: the methods that take fixed steps only (``dt`` is required)
FIXED_STEP = ("rk4", "verlet")


class Tableau(NamedTuple):
    """An explicit Runge-Kutta method with its error estimators and dense output.

    a (s, s), b (s,), c (s,): Butcher tableau (the last stage of DOPRI5 and DOP853 is evaluated
    at the new point, the "first same as last" stage, stored as row s of the stage array).
    e (s + 1,): weights of the error estimate (DOPRI5; DOP853's fifth-order one).
    e3 (s + 1,): DOP853's third-order error weights (zeros otherwise).
    dense (s + 1, k): DOPRI5: ``y(t + x h) = y + h K^T dense [x, x^2, ..]``; DOP853: the (4, 16)
    matrix D of the extra stages.
    a_extra (3, 16), c_extra (3,): DOP853's three extra stages for the dense output.
    error_exponent: -1 / (order of the error estimate + 1).
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    e: np.ndarray
    e3: np.ndarray
    dense: np.ndarray
    a_extra: np.ndarray
    c_extra: np.ndarray
    error_exponent: float


def _square(a, s):
    out = np.zeros((s, s))
    out[: a.shape[0], : a.shape[1]] = a
    return out


def _rk4():
    a = np.zeros((4, 4))
    a[1, 0], a[2, 1], a[3, 2] = 0.5, 0.5, 1.0
    return Tableau(a, np.array([1.0, 2.0, 2.0, 1.0]) / 6.0, np.array([0.0, 0.5, 0.5, 1.0]),
                   np.zeros(5), np.zeros(5), np.zeros((5, 1)), np.zeros((3, 16)), np.zeros(3),
                   -0.2)


def _dopri5():
    s = RK45.n_stages
    return Tableau(_square(RK45.A, s), RK45.B.copy(), RK45.C.copy(), RK45.E.copy(),
                   np.zeros(s + 1), RK45.P.copy(), np.zeros((3, 16)), np.zeros(3),
                   -1.0 / (RK45.error_estimator_order + 1))


def _dop853():
    s = DOP853.n_stages
    return Tableau(_square(DOP853.A, s), DOP853.B.copy(), DOP853.C.copy(), DOP853.E5.copy(),
                   DOP853.E3.copy(), DOP853.D.copy(), DOP853.A_EXTRA.copy(),
                   DOP853.C_EXTRA.copy(), -1.0 / (DOP853.error_estimator_order + 1))


def tableau(method):
    """The :class:`Tableau` of an explicit method code (Radau, position Verlet: a placeholder of
    RK4's shape)."""
    if method == METHOD_DOPRI5:
        return _dopri5()
    if method == METHOD_DOP853:
        return _dop853()
    return _rk4()


_S6 = 6.0**0.5
#: Radau IIA (order 5) nodes, error weights, eigenvalues and transformation (Hairer-Wanner IV.8)
RADAU_C = np.array([(4.0 - _S6) / 10.0, (4.0 + _S6) / 10.0, 1.0])
RADAU_E = np.array([-13.0 - 7.0 * _S6, -13.0 + 7.0 * _S6, -1.0]) / 3.0
RADAU_MU_REAL = 3.0 + 3.0 ** (2.0 / 3.0) - 3.0 ** (1.0 / 3.0)
RADAU_MU_COMPLEX = (3.0 + 0.5 * (3.0 ** (1.0 / 3.0) - 3.0 ** (2.0 / 3.0))
                    - 0.5j * (3.0 ** (5.0 / 6.0) + 3.0 ** (7.0 / 6.0)))
RADAU_T = np.array([
    [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
    [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
    [1.0, 1.0, 0.0]])
RADAU_TI = np.array([
    [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
    [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
    [0.50287263494578682, -2.57192694985560522, 0.59603920482822492]])
#: collocation polynomial: y(t + x h) = y + Z^T RADAU_P [x, x^2, x^3]
RADAU_P = np.array([
    [13.0 / 3.0 + 7.0 * _S6 / 3.0, -23.0 / 3.0 - 22.0 * _S6 / 3.0, 10.0 / 3.0 + 5.0 * _S6],
    [13.0 / 3.0 - 7.0 * _S6 / 3.0, -23.0 / 3.0 + 22.0 * _S6 / 3.0, 10.0 / 3.0 - 5.0 * _S6],
    [1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0]])
