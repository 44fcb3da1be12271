"""Lie-group algebra of SO(3) and SE(3): hat/vee, exponential and logarithm, adjoints, tangents.

Conventions (the whole library relies on them):

* A twist is ``xi = (v, w)`` in R^6, LINEAR part first, then angular, both in the body frame
  (m/s and rad/s, or 1/m for strains). A wrench ``(f, m)`` uses the same order (N, N m).
* A pose ``g`` (4, 4) = ``[[R, p], [0, 0, 0, 1]]`` maps body coordinates to world (parent)
  coordinates; the body twist is ``hat6(eta) = g^-1 dg/dt``.
* ``hat6(xi) = [[hat3(w), v], [0, 0]]``; ``Ad(g) = [[R, hat3(p) R], [0, R]]``;
  ``ad(xi) = [[hat3(w), hat3(v)], [0, hat3(w)]]``; ``coad(xi) = ad(xi).T``.
* Tangent operators are the RIGHT (body-frame) ones:
  ``vee3(R^T dR/dt) = tangent_so3(w) @ w_dot`` for ``R = exp_so3(w)`` and
  ``vee6(g^-1 dg/dt) = tangent_se3(xi) @ xi_dot`` for ``g = exp_se3(xi)``, i.e.
  ``T(xi) = sum_k (-1)^k ad(xi)^k / (k+1)! = (I - exp(-ad)) / ad``.
* Quaternions are scalar first ``(w, x, y, z)``, unit norm, active rotation.

Every public function is ``numba.njit(cache=True)``: it takes float64 arrays, returns new arrays
and can be called from plain Python or from other jitted code.

Numerics. Each coefficient of the closed forms is an analytic function of ``y = theta^2``
(``theta = |w|``). Below ``theta = _THETA_SERIES`` it is evaluated from its exact power series
in ``y`` (rational coefficients computed below with :mod:`fractions`, summed by Horner), above it
from the trigonometric closed form. See the comment at ``_THETA_SERIES`` for the choice.
"""

import math
from fractions import Fraction

import numba
import numpy as np

from softloco.spatial.action import ad_twist_into

# ---------------------------------------------------------------------------------------------
# Coefficient series
# ---------------------------------------------------------------------------------------------
# Threshold between power series and closed forms. The closed forms of the higher coefficients
# are ratios whose numerators cancel: e.g. a4 = (2 t - 3 sin t + t cos t) / (2 t^5) has terms of
# size t but value t^5 / 60, so rounding gives a relative error ~ 60 eps / t^4 (~1e-14 at t = 1);
# b4 (its y-derivative) is worse, ~ 600 eps / t^6, and c4 ~ 720 eps / t^4. Measured against a
# high-precision decimal reference these closed forms reach ~1e-15 relative only above t ~ 2-2.5.
# The series, on the other hand, are alternating with terms decreasing from the first, so
# Horner's scheme is accurate to a few ulp; with _N_SERIES = 24 terms the truncation error at
# t = 2.5 is < 1e-40 for the sin/cos-type series (y^24 / 49!) and ~ (2.5 / 2 pi)^48 ~ 6e-20 for
# the cot-type (Bernoulli) series D, c2, c4, whose radius of convergence is t = 2 pi. Measured
# relative error of every coefficient (tests/unit/test_spatial.py checks it): <= 4e-16 from the
# series for t <= 2.5; from the closed forms for t >= 2.5, <= 4e-16 for A..a4, <= 3e-15 for
# c4, b1..b4 (absolute <= 4e-17 for c2 near its zero at t ~ 4.7). Hence t_s = 2.5, and no 0/0
# anywhere (the series are used at t = 0).
_THETA_SERIES = 2.5
_Y_SERIES = _THETA_SERIES * _THETA_SERIES
_N_SERIES = 24
# The series of A, B, C, a1..a4 and their y-derivatives are those of sines and cosines: the
# coefficient of y^j falls as 1 / (2j + 1)!, so at t = 2.5 the terms from y^16 on are below
# 1e-23 of the first (y^16 / 33! = 6e-25), and 16 terms give them to the same ulp as 24 (measured
# against the decimal reference of tests/unit/test_spatial.py: 2.1e-16 relative either way,
# for 2.5 times fewer products).
_N_ENTIRE = 16

# Row indices into _SERIES (one row per coefficient, column j = coefficient of y^j).
_A, _B, _C, _D = 0, 1, 2, 3  # sin t/t, (1-cos t)/t^2, (t-sin t)/t^3, (1-(t/2)cot(t/2))/t^2
_A1, _A2, _A3, _A4 = 4, 5, 6, 7  # tangent_se3:  T = I + a1 ad + a2 ad^2 + a3 ad^3 + a4 ad^4
_B1, _B2, _B3, _B4 = 8, 9, 10, 11  # b_k = d a_k / d y  (y = t^2)
_C2, _C4 = 12, 13  # tangent_se3_inv:  T^-1 = I + ad/2 + c2 ad^2 + c4 ad^4
_DB, _DC = 14, 15  # dB/dy and dC/dy (tangent_so3_rate)


def _bernoulli_abs(nmax):
    """|B_{2n}| for n = 0..nmax as exact fractions (B_m = -1/(m+1) sum_k C(m+1,k) B_k)."""
    b = [Fraction(1)]
    for m in range(1, 2 * nmax + 1):
        b.append(-sum(math.comb(m + 1, k) * b[k] for k in range(m)) / (m + 1))
    return [abs(b[2 * n]) for n in range(nmax + 1)]


def _series_table(n):
    """Exact series coefficients (in y = theta^2) of every coefficient function, as float64.

    Derivations (f even/odd parts interpolated on the spectrum {0, +-i theta (double)} of ad):
      A  = sum_j (-1)^j y^j / (2j+1)!           B  = sum_j (-1)^j y^j / (2j+2)!
      C  = sum_j (-1)^j y^j / (2j+3)!           D  = sum_{n>=1} |B_2n| / (2n)! y^(n-1)
      a1 = -sum_{k>=1} (-1)^k (k-2) / (2k)! y^(k-1)
      a2 = sum_{k>=1} (-1)^k (k-2) / (2k+1)! y^(k-1)
      a3 = -sum_{k>=2} (-1)^k (k-1) / (2k)! y^(k-2)
      a4 = sum_{k>=2} (-1)^k (k-1) / (2k+1)! y^(k-2)
      c2 = sum_{n>=1} (2-n) |B_2n| / (2n)! y^(n-1)
      c4 = -sum_{n>=2} (n-1) |B_2n| / (2n)! y^(n-2)
    and b_k = d a_k / d y, dB/dy and dC/dy term by term.
    """
    f = math.factorial
    bern = _bernoulli_abs(n + 3)
    rows = [None] * 16
    rows[_A] = [Fraction((-1) ** j, f(2 * j + 1)) for j in range(n + 1)]
    rows[_B] = [Fraction((-1) ** j, f(2 * j + 2)) for j in range(n + 1)]
    rows[_C] = [Fraction((-1) ** j, f(2 * j + 3)) for j in range(n + 1)]
    rows[_D] = [bern[j + 1] / f(2 * j + 2) for j in range(n + 1)]
    rows[_A1] = [-Fraction((-1) ** k * (k - 2), f(2 * k)) for k in range(1, n + 2)]
    rows[_A2] = [Fraction((-1) ** k * (k - 2), f(2 * k + 1)) for k in range(1, n + 2)]
    rows[_A3] = [-Fraction((-1) ** k * (k - 1), f(2 * k)) for k in range(2, n + 3)]
    rows[_A4] = [Fraction((-1) ** k * (k - 1), f(2 * k + 1)) for k in range(2, n + 3)]
    for src, dst in ((_A1, _B1), (_A2, _B2), (_A3, _B3), (_A4, _B4)):
        rows[dst] = [(j + 1) * rows[src][j + 1] for j in range(n)]
    rows[_DB] = [(j + 1) * rows[_B][j + 1] for j in range(n)]
    rows[_DC] = [(j + 1) * rows[_C][j + 1] for j in range(n)]
    rows[_C2] = [(2 - k) * bern[k] / f(2 * k) for k in range(1, n + 2)]
    rows[_C4] = [-(k - 1) * bern[k] / f(2 * k) for k in range(2, n + 3)]
    table = np.empty((16, n))
    for i, row in enumerate(rows):
        for j in range(n):
            table[i, j] = float(row[j])
    return table


_SERIES = _series_table(_N_SERIES)


@numba.njit(cache=True, inline="always")
def _horner(row, y, terms=_N_SERIES):
    """Sum of the first ``terms`` terms of the series ``row`` of _SERIES at y (Horner, highest
    power first)."""
    r = 0.0
    for j in range(terms - 1, -1, -1):
        r = r * y + _SERIES[row, j]
    return r


@numba.njit(cache=True, inline="always")
def _entire(row, y):
    """The series ``row`` of a sine-and-cosine coefficient at y, to :data:`_N_ENTIRE` terms."""
    return _horner(row, y, _N_ENTIRE)


@numba.njit(cache=True, inline="always")
def _trig(y):
    """(t, sin t, cos t, sin t/2) at y = t^2: what the closed forms below take."""
    t = math.sqrt(y)
    return t, math.sin(t), math.cos(t), math.sin(0.5 * t)


@numba.njit(cache=True, inline="always")
def _abc_closed(y, t, s, c, sh):
    return s / t, 2.0 * sh * sh / y, (t - s) / (y * t)


@numba.njit(cache=True, inline="always")
def _coef_abc(y):
    """(A, B, C) = (sin t / t, (1 - cos t) / t^2, (t - sin t) / t^3) at y = t^2."""
    if y < _Y_SERIES:
        return _entire(_A, y), _entire(_B, y), _entire(_C, y)
    t, s, c, sh = _trig(y)
    return _abc_closed(y, t, s, c, sh)


@numba.njit(cache=True)
def _coef_d(y):
    """D = (1 - (t/2) cot(t/2)) / t^2 at y = t^2 (singular at t = 2 pi)."""
    if y < _Y_SERIES:
        return _horner(_D, y)
    t = math.sqrt(y)
    h = 0.5 * t
    return (1.0 - h * math.cos(h) / math.sin(h)) / y


@numba.njit(cache=True, inline="always")
def _coef_tangent(y):
    """(a1, a2, a3, a4) of T = I + a1 ad + a2 ad^2 + a3 ad^3 + a4 ad^4 at y = t^2."""
    if y < _Y_SERIES:
        return _entire(_A1, y), _entire(_A2, y), _entire(_A3, y), _entire(_A4, y)
    t, s, c, sh = _trig(y)
    return _tangent_closed(y, t, s, c, sh)


@numba.njit(cache=True, inline="always")
def _tangent_closed(y, t, s, c, sh):
    omc2 = 4.0 * sh * sh  # 2 (1 - cos t), without cancellation
    a1 = -(2.0 * omc2 - t * s) / (2.0 * y)
    a2 = (4.0 * t - 5.0 * s + t * c) / (2.0 * y * t)
    a3 = -(omc2 - t * s) / (2.0 * y * y)
    a4 = (2.0 * t - 3.0 * s + t * c) / (2.0 * y * y * t)
    return a1, a2, a3, a4


@numba.njit(cache=True, inline="always")
def _coef_tangent_dy(y):
    """(b1, b2, b3, b4) = d(a1, a2, a3, a4)/dy at y = t^2 (note b1 = y b3, b2 = y b4)."""
    if y < _Y_SERIES:
        return _entire(_B1, y), _entire(_B2, y), _entire(_B3, y), _entire(_B4, y)
    t, s, c, sh = _trig(y)
    return _tangent_dy_closed(y, t, s, c, sh)


@numba.njit(cache=True, inline="always")
def _tangent_dy_closed(y, t, s, c, sh):
    # d a_k/dt / (2 t): a1' and a3' share the numerator 8 - 8 cos t - 5 t sin t + t^2 cos t,
    # a2' and a4' share -8 t + 15 sin t - 7 t cos t - t^2 sin t.
    n13 = 16.0 * sh * sh - 5.0 * t * s + y * c
    n24 = -8.0 * t + 15.0 * s - 7.0 * t * c - y * s
    b3 = n13 / (4.0 * y * y * y)
    b4 = n24 / (4.0 * y * y * y * t)
    return y * b3, y * b4, b3, b4


@numba.njit(cache=True, inline="always")
def exponential_coefficients(y):
    """``(A, B, C), (a1, a2, a3, a4), (b1, b2, b3, b4)`` of :func:`_coef_abc`,
    :func:`_coef_tangent` and :func:`_coef_tangent_dy` at y = t^2, from one evaluation of the
    sines and cosine: what an exponential joint needs (its pose, motion subspace and the
    subspace's rate)."""
    if y < _Y_SERIES:
        # seven series instead of eleven: the rotation block of T, I + alpha W + beta W^2, is
        # the tangent of SO(3), so alpha = a1 - y a3 = -B and beta = a2 - y a4 = C, and
        # b1 = y b3, b2 = y b4 (as in the closed forms)
        A, B, C = _entire(_A, y), _entire(_B, y), _entire(_C, y)
        a3, a4, b3, b4 = _entire(_A3, y), _entire(_A4, y), _entire(_B3, y), _entire(_B4, y)
        return (A, B, C), (y * a3 - B, C + y * a4, a3, a4), (y * b3, y * b4, b3, b4)
    t, s, c, sh = _trig(y)
    return (_abc_closed(y, t, s, c, sh), _tangent_closed(y, t, s, c, sh),
            _tangent_dy_closed(y, t, s, c, sh))


@numba.njit(cache=True)
def _coef_tangent_inv(y):
    """(c2, c4) of T^-1 = I + ad/2 + c2 ad^2 + c4 ad^4 at y = t^2 (singular at t = 2 pi)."""
    if y < _Y_SERIES:
        return _horner(_C2, y), _horner(_C4, y)
    t = math.sqrt(y)
    h = 0.5 * t
    sh = math.sin(h)
    cot = math.cos(h) / sh
    q = y / (8.0 * sh * sh)
    c2 = (2.0 - 0.75 * t * cot - q) / y
    c4 = (1.0 - 0.25 * t * cot - q) / (y * y)
    return c2, c4


# ---------------------------------------------------------------------------------------------
# Small dense helpers
# ---------------------------------------------------------------------------------------------
# inlined: called with literal sizes and messages, each call would compile a specialization
@numba.njit(cache=True, inline="always")
def _check_vec(x, n, msg):
    if x.ndim != 1 or x.shape[0] != n:
        raise ValueError(msg)


@numba.njit(cache=True, inline="always")
def _check_mat(x, n, msg):
    if x.shape[0] != n or x.shape[1] != n:
        raise ValueError(msg)


@numba.njit(cache=True)
def _mm(a, b):
    """a @ b for small square matrices of equal size (plain loops, any memory layout)."""
    n = a.shape[0]
    out = np.zeros((n, n))
    for i in range(n):
        for k in range(n):
            aik = a[i, k]
            if aik != 0.0:
                for j in range(n):
                    out[i, j] += aik * b[k, j]
    return out


@numba.njit(cache=True, inline="always")
def so3_poly_into(w, c0, c1, c2, out):
    """out (3, 3) = c0 I + c1 hat3(w) + c2 hat3(w)^2, using hat3(w)^2 = w w^T - |w|^2 I."""
    y = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    for i in range(3):
        for j in range(3):
            out[i, j] = c2 * w[i] * w[j]
        out[i, i] += c0 - c2 * y
    out[0, 1] -= c1 * w[2]
    out[0, 2] += c1 * w[1]
    out[1, 0] += c1 * w[2]
    out[1, 2] -= c1 * w[0]
    out[2, 0] -= c1 * w[1]
    out[2, 1] += c1 * w[0]


@numba.njit(cache=True)
def _so3_poly(w, c0, c1, c2):
    """c0 I + c1 hat3(w) + c2 hat3(w)^2 (3, 3)."""
    out = np.empty((3, 3))
    so3_poly_into(w, c0, c1, c2, out)
    return out


@numba.njit(cache=True)
def _ad_poly(x, c1, c2, c3, c4):
    """I + c1 ad + c2 ad^2 + c3 ad^3 + c4 ad^4 (6, 6) with ad = ad(x)."""
    a = ad(x)
    a2 = _mm(a, a)
    a3 = _mm(a2, a)
    a4 = _mm(a2, a2)
    out = c1 * a + c2 * a2 + c3 * a3 + c4 * a4
    for i in range(6):
        out[i, i] += 1.0
    return out


# ---------------------------------------------------------------------------------------------
# hat / vee
# ---------------------------------------------------------------------------------------------
@numba.njit(cache=True)
def hat3(w):
    """Skew matrix (3, 3) of w (3,): ``hat3(w) @ u == cross(w, u)``."""
    _check_vec(w, 3, "hat3: w must have shape (3,)")
    out = np.zeros((3, 3))
    out[0, 1] = -w[2]
    out[0, 2] = w[1]
    out[1, 0] = w[2]
    out[1, 2] = -w[0]
    out[2, 0] = -w[1]
    out[2, 1] = w[0]
    return out


@numba.njit(cache=True)
def vee3(W):
    """Vector (3,) of a skew matrix W (3, 3); the skew part 0.5 (W - W^T) is used."""
    _check_mat(W, 3, "vee3: W must have shape (3, 3)")
    out = np.empty(3)
    out[0] = 0.5 * (W[2, 1] - W[1, 2])
    out[1] = 0.5 * (W[0, 2] - W[2, 0])
    out[2] = 0.5 * (W[1, 0] - W[0, 1])
    return out


@numba.njit(cache=True)
def hat6(xi):
    """se(3) matrix (4, 4) ``[[hat3(w), v], [0, 0]]`` of the twist xi = (v, w) (6,)."""
    _check_vec(xi, 6, "hat6: xi must have shape (6,)")
    out = np.zeros((4, 4))
    out[0, 1] = -xi[5]
    out[0, 2] = xi[4]
    out[1, 0] = xi[5]
    out[1, 2] = -xi[3]
    out[2, 0] = -xi[4]
    out[2, 1] = xi[3]
    out[0, 3] = xi[0]
    out[1, 3] = xi[1]
    out[2, 3] = xi[2]
    return out


@numba.njit(cache=True)
def vee6(X):
    """Twist (6,) = (v, w) of an se(3) matrix X (4, 4); the rotation block's skew part is used."""
    _check_mat(X, 4, "vee6: X must have shape (4, 4)")
    out = np.empty(6)
    out[0] = X[0, 3]
    out[1] = X[1, 3]
    out[2] = X[2, 3]
    out[3] = 0.5 * (X[2, 1] - X[1, 2])
    out[4] = 0.5 * (X[0, 2] - X[2, 0])
    out[5] = 0.5 * (X[1, 0] - X[0, 1])
    return out


# ---------------------------------------------------------------------------------------------
# Quaternions
# ---------------------------------------------------------------------------------------------
@numba.njit(cache=True)
def quat_to_rot(q):
    """Rotation matrix (3, 3) of the quaternion q = (w, x, y, z) (4,), normalised first."""
    _check_vec(q, 4, "quat_to_rot: q must have shape (4,)")
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if not n > 0.0:
        raise ValueError("quat_to_rot: q must have a nonzero finite norm")
    w, x, y, z = q[0] / n, q[1] / n, q[2] / n, q[3] / n
    R = np.empty((3, 3))
    R[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    R[0, 1] = 2.0 * (x * y - w * z)
    R[0, 2] = 2.0 * (x * z + w * y)
    R[1, 0] = 2.0 * (x * y + w * z)
    R[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    R[1, 2] = 2.0 * (y * z - w * x)
    R[2, 0] = 2.0 * (x * z - w * y)
    R[2, 1] = 2.0 * (y * z + w * x)
    R[2, 2] = 1.0 - 2.0 * (x * x + y * y)
    return R


@numba.njit(cache=True)
def rot_to_quat(R):
    """Unit quaternion (4,) = (w, x, y, z) with w >= 0 of a rotation matrix R (3, 3).

    Shepperd's method: the largest of 4 w^2, 4 x^2, 4 y^2, 4 z^2 (from the trace and diagonal)
    is taken from a square root, the others from sums/differences of off-diagonal entries.
    """
    _check_mat(R, 3, "rot_to_quat: R must have shape (3, 3)")
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    q = np.empty(4)
    if tr >= R[0, 0] and tr >= R[1, 1] and tr >= R[2, 2]:
        s = 2.0 * math.sqrt(max(1.0 + tr, 0.0))  # 4 w
        q[0] = 0.25 * s
        q[1] = (R[2, 1] - R[1, 2]) / s
        q[2] = (R[0, 2] - R[2, 0]) / s
        q[3] = (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] >= R[1, 1] and R[0, 0] >= R[2, 2]:
        s = 2.0 * math.sqrt(max(1.0 + R[0, 0] - R[1, 1] - R[2, 2], 0.0))  # 4 x
        q[0] = (R[2, 1] - R[1, 2]) / s
        q[1] = 0.25 * s
        q[2] = (R[0, 1] + R[1, 0]) / s
        q[3] = (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] >= R[2, 2]:
        s = 2.0 * math.sqrt(max(1.0 + R[1, 1] - R[0, 0] - R[2, 2], 0.0))  # 4 y
        q[0] = (R[0, 2] - R[2, 0]) / s
        q[1] = (R[0, 1] + R[1, 0]) / s
        q[2] = 0.25 * s
        q[3] = (R[1, 2] + R[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(max(1.0 + R[2, 2] - R[0, 0] - R[1, 1], 0.0))  # 4 z
        q[0] = (R[1, 0] - R[0, 1]) / s
        q[1] = (R[0, 2] + R[2, 0]) / s
        q[2] = (R[1, 2] + R[2, 1]) / s
        q[3] = 0.25 * s
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if q[0] < 0.0:
        n = -n
    for i in range(4):
        q[i] /= n
    return q


# ---------------------------------------------------------------------------------------------
# SO(3)
# ---------------------------------------------------------------------------------------------
@numba.njit(cache=True)
def exp_so3(w):
    """Rotation matrix (3, 3) exp(hat3(w)) of the rotation vector w (3,) in rad (Rodrigues)."""
    _check_vec(w, 3, "exp_so3: w must have shape (3,)")
    A, B, _ = _coef_abc(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    return _so3_poly(w, 1.0, A, B)


@numba.njit(cache=True)
def log_so3(R):
    """Rotation vector w (3,), |w| in [0, pi], with exp_so3(w) = R (3, 3).

    Computed from the quaternion (Shepperd): theta = 2 atan2(|q_v|, q_w), w = theta q_v / |q_v|.
    This is accurate to a few ulp at every angle: near 0 the vector part comes from the skew part
    of R divided by 4 q_w ~ 4, near pi from a diagonal square root (no division by sin theta).
    At theta = pi exactly either of the two opposite vectors may be returned.
    """
    _check_mat(R, 3, "log_so3: R must have shape (3, 3)")
    q = rot_to_quat(R)
    n = math.sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if n < 1e-6 * q[0]:
        # theta / n = (2 / q_w) atan(x) / x with x = n / q_w < 1e-6: 4 terms exact to < 1e-48.
        x2 = (n / q[0]) ** 2
        f = 2.0 / q[0] * (1.0 - x2 * (1.0 / 3.0 - x2 * (0.2 - x2 / 7.0)))
    else:
        f = 2.0 * math.atan2(n, q[0]) / n
    out = np.empty(3)
    out[0] = f * q[1]
    out[1] = f * q[2]
    out[2] = f * q[3]
    return out


@numba.njit(cache=True)
def tangent_so3(w):
    """Right tangent (3, 3) of SO(3): vee3(R^T dR/dt) = tangent_so3(w) @ w_dot, R = exp_so3(w).

    T = I - (1 - cos t)/t^2 hat3(w) + (t - sin t)/t^3 hat3(w)^2, t = |w|.
    """
    _check_vec(w, 3, "tangent_so3: w must have shape (3,)")
    _, B, C = _coef_abc(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    return _so3_poly(w, 1.0, -B, C)


@numba.njit(cache=True, inline="always")
def so3_exp_tangent_into(w, R, T):
    """R (3, 3) = exp_so3(w) and T (3, 3) = tangent_so3(w), without allocating."""
    A, B, C = _coef_abc(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    so3_poly_into(w, 1.0, A, B, R)
    so3_poly_into(w, 1.0, -B, C, T)


@numba.njit(cache=True)
def tangent_so3_rate(w, w_dot):
    """(d/dt tangent_so3(w(t))) @ w_dot (3,) along a curve with dw/dt = w_dot (3,).

    With T = I - B hat3(w) + C hat3(w)^2 and y = |w|^2 (so dy/dt = 2 w . w_dot):
    dT/dt w_dot = -B'(y) y_dot (w x w_dot) + C'(y) y_dot w x (w x w_dot) + C w_dot x (w x w_dot).
    """
    _check_vec(w, 3, "tangent_so3_rate: w must have shape (3,)")
    _check_vec(w_dot, 3, "tangent_so3_rate: w_dot must have shape (3,)")
    out = np.empty(3)
    tangent_so3_rate_into(w, w_dot, out)
    return out


@numba.njit(cache=True, inline="always")
def tangent_so3_rate_into(w, w_dot, out):
    """out (3,) = :func:`tangent_so3_rate` (w, w_dot), without allocating."""
    y = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    y_dot = 2.0 * (w[0] * w_dot[0] + w[1] * w_dot[1] + w[2] * w_dot[2])
    _, _, C = _coef_abc(y)
    if y < _Y_SERIES:
        dB, dC = _entire(_DB, y), _entire(_DC, y)
    else:
        t = math.sqrt(y)
        dB = (t * math.sin(t) - 2.0 * (1.0 - math.cos(t))) / (2.0 * y * y)
        dC = (t * (1.0 - math.cos(t)) - 3.0 * (t - math.sin(t))) / (2.0 * y * y * t)
    c0 = w[1] * w_dot[2] - w[2] * w_dot[1]          # w x w_dot
    c1 = w[2] * w_dot[0] - w[0] * w_dot[2]
    c2 = w[0] * w_dot[1] - w[1] * w_dot[0]
    out[0] = (-dB * y_dot * c0 + dC * y_dot * (w[1] * c2 - w[2] * c1)
              + C * (w_dot[1] * c2 - w_dot[2] * c1))
    out[1] = (-dB * y_dot * c1 + dC * y_dot * (w[2] * c0 - w[0] * c2)
              + C * (w_dot[2] * c0 - w_dot[0] * c2))
    out[2] = (-dB * y_dot * c2 + dC * y_dot * (w[0] * c1 - w[1] * c0)
              + C * (w_dot[0] * c1 - w_dot[1] * c0))


@numba.njit(cache=True)
def tangent_so3_inv(w):
    """Inverse (3, 3) of tangent_so3(w): I + hat3(w)/2 + (1 - (t/2)cot(t/2))/t^2 hat3(w)^2.

    Defined for |w| < 2 pi (the tangent is singular at |w| = 2 pi).
    """
    _check_vec(w, 3, "tangent_so3_inv: w must have shape (3,)")
    D = _coef_d(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    return _so3_poly(w, 1.0, 0.5, D)


# ---------------------------------------------------------------------------------------------
# SE(3)
# ---------------------------------------------------------------------------------------------
@numba.njit(cache=True)
def exp_se3(xi):
    """Pose (4, 4) exp(hat6(xi)) of the twist xi = (v, w) (6,).

    R = exp_so3(w), p = V(w) v with V = I + (1 - cos t)/t^2 W + (t - sin t)/t^3 W^2.
    """
    _check_vec(xi, 6, "exp_se3: xi must have shape (6,)")
    w = np.empty(3)
    w[0], w[1], w[2] = xi[3], xi[4], xi[5]
    A, B, C = _coef_abc(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    R = _so3_poly(w, 1.0, A, B)
    V = _so3_poly(w, 1.0, B, C)
    g = np.zeros((4, 4))
    for i in range(3):
        for j in range(3):
            g[i, j] = R[i, j]
        g[i, 3] = V[i, 0] * xi[0] + V[i, 1] * xi[1] + V[i, 2] * xi[2]
    g[3, 3] = 1.0
    return g


@numba.njit(cache=True)
def log_se3(g):
    """Twist xi = (v, w) (6,), |w| in [0, pi], with exp_se3(xi) = g (4, 4).

    w = log_so3(R), v = V(w)^-1 p with V^-1 = I - W/2 + (1 - (t/2)cot(t/2))/t^2 W^2.
    """
    _check_mat(g, 4, "log_se3: g must have shape (4, 4)")
    w = log_so3(g[:3, :3])
    D = _coef_d(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    Vi = _so3_poly(w, 1.0, -0.5, D)
    out = np.empty(6)
    for i in range(3):
        out[i] = Vi[i, 0] * g[0, 3] + Vi[i, 1] * g[1, 3] + Vi[i, 2] * g[2, 3]
        out[3 + i] = w[i]
    return out


@numba.njit(cache=True)
def inverse_se3(g):
    """Inverse pose (4, 4) [[R^T, -R^T p], [0, 1]] of g (4, 4)."""
    _check_mat(g, 4, "inverse_se3: g must have shape (4, 4)")
    out = np.zeros((4, 4))
    for i in range(3):
        for j in range(3):
            out[i, j] = g[j, i]
        out[i, 3] = -(g[0, i] * g[0, 3] + g[1, i] * g[1, 3] + g[2, i] * g[2, 3])
    out[3, 3] = 1.0
    return out


@numba.njit(cache=True)
def Ad(g):
    """Adjoint (6, 6) [[R, hat3(p) R], [0, R]] of g (4, 4): maps body twists to parent twists."""
    _check_mat(g, 4, "Ad: g must have shape (4, 4)")
    out = np.zeros((6, 6))
    px, py, pz = g[0, 3], g[1, 3], g[2, 3]
    for j in range(3):
        r0, r1, r2 = g[0, j], g[1, j], g[2, j]
        for i in range(3):
            out[i, j] = g[i, j]
            out[3 + i, 3 + j] = g[i, j]
        # column j of hat3(p) R = p x (column j of R)
        out[0, 3 + j] = py * r2 - pz * r1
        out[1, 3 + j] = pz * r0 - px * r2
        out[2, 3 + j] = px * r1 - py * r0
    return out


@numba.njit(cache=True)
def Ad_inv(g):
    """Ad(g)^-1 = Ad(inverse_se3(g)) (6, 6) = [[R^T, -R^T hat3(p)], [0, R^T]], computed directly."""
    _check_mat(g, 4, "Ad_inv: g must have shape (4, 4)")
    out = np.zeros((6, 6))
    px, py, pz = g[0, 3], g[1, 3], g[2, 3]
    for i in range(3):
        r0, r1, r2 = g[0, i], g[1, i], g[2, i]  # row i of R^T
        for j in range(3):
            out[i, j] = g[j, i]
            out[3 + i, 3 + j] = g[j, i]
        # row i of -R^T hat3(p) is -(r x p) with r = column i of R
        out[i, 3] = -(r1 * pz - r2 * py)
        out[i, 4] = -(r2 * px - r0 * pz)
        out[i, 5] = -(r0 * py - r1 * px)
    return out


@numba.njit(cache=True)
def ad(xi):
    """Small adjoint (6, 6) [[hat3(w), hat3(v)], [0, hat3(w)]] of xi = (v, w): ad(x) y = [x, y]."""
    _check_vec(xi, 6, "ad: xi must have shape (6,)")
    out = np.zeros((6, 6))
    for o in (0, 3):
        out[o + 0, o + 1] = -xi[5]
        out[o + 0, o + 2] = xi[4]
        out[o + 1, o + 0] = xi[5]
        out[o + 1, o + 2] = -xi[3]
        out[o + 2, o + 0] = -xi[4]
        out[o + 2, o + 1] = xi[3]
    out[0, 4] = -xi[2]
    out[0, 5] = xi[1]
    out[1, 3] = xi[2]
    out[1, 5] = -xi[0]
    out[2, 3] = -xi[1]
    out[2, 4] = xi[0]
    return out


@numba.njit(cache=True)
def coad(xi):
    """Co-adjoint (6, 6) ad(xi)^T acting on wrenches (f, m): M eta_dot = coad(eta) M eta + F."""
    return np.ascontiguousarray(ad(xi).T)


@numba.njit(cache=True)
def tangent_se3(xi):
    """Right tangent (6, 6) of SE(3): vee6(g^-1 dg/dt) = tangent_se3(xi) @ xi_dot, g = exp_se3(xi).

    T = sum_k (-1)^k ad^k / (k+1)! = I + a1 ad + a2 ad^2 + a3 ad^3 + a4 ad^4 (t = |w|) with
    a1 = -(4 - 4 cos t - t sin t)/(2 t^2),  a2 = (4 t - 5 sin t + t cos t)/(2 t^3),
    a3 = -(2 - 2 cos t - t sin t)/(2 t^4),  a4 = (2 t - 3 sin t + t cos t)/(2 t^5).
    """
    _check_vec(xi, 6, "tangent_se3: xi must have shape (6,)")
    a1, a2, a3, a4 = _coef_tangent(xi[3] * xi[3] + xi[4] * xi[4] + xi[5] * xi[5])
    return _ad_poly(xi, a1, a2, a3, a4)


@numba.njit(cache=True)
def tangent_se3_inv(xi):
    """Inverse (6, 6) of tangent_se3(xi): I + ad/2 + c2 ad^2 + c4 ad^4, for |w| < 2 pi.

    c2 = (2 - (3t/4) cot(t/2) - t^2/(8 sin^2(t/2))) / t^2,
    c4 = (1 - (t/4) cot(t/2) - t^2/(8 sin^2(t/2))) / t^4.
    """
    _check_vec(xi, 6, "tangent_se3_inv: xi must have shape (6,)")
    c2, c4 = _coef_tangent_inv(xi[3] * xi[3] + xi[4] * xi[4] + xi[5] * xi[5])
    return _ad_poly(xi, 0.5, c2, 0.0, c4)


@numba.njit(cache=True, inline="always")
def tangent_se3_inv_into(xi, x, out, work):
    """out (6,) = tangent_se3_inv(xi) @ x by four actions of ad(xi) on vectors (Horner:
    ``x + A(x/2 + A(c2 x + A(A c4 x)))``, A = ad(xi)), no 6x6 matrix: the chart's
    ``d theta/dt = T(theta)^-1 eta`` in the integrators. ``work`` is (2, 6) scratch; ``out``
    must not be ``x``."""
    c2, c4 = _coef_tangent_inv(xi[3] * xi[3] + xi[4] * xi[4] + xi[5] * xi[5])
    inner, outer = work[0], work[1]
    for r in range(6):
        inner[r] = c4 * x[r]
    for coefficient in (0.0, c2, 0.5):
        ad_twist_into(xi, inner, outer)
        for r in range(6):
            inner[r] = coefficient * x[r] + outer[r]
    ad_twist_into(xi, inner, outer)
    for r in range(6):
        out[r] = x[r] + outer[r]


@numba.njit(cache=True)
def tangent_se3_dot(xi, xi_dot):
    """Time derivative (6, 6) of tangent_se3(xi(t)) along a curve with dxi/dt = xi_dot (6,).

    dT/dt = sum_k (da_k/dt ad^k + a_k d(ad^k)/dt), where d(ad^k)/dt is the sum of the k products
    with ad(xi_dot) in each position, and da_k/dt = (da_k/dy) dy/dt with y = t^2 and
    dy/dt = 2 w . w_dot. (This equals (da_k/dtheta) theta_dot with theta_dot = w . w_dot / theta,
    but the y form is an analytic series with no division by theta, so it is exact at theta = 0.)
    """
    _check_vec(xi, 6, "tangent_se3_dot: xi must have shape (6,)")
    _check_vec(xi_dot, 6, "tangent_se3_dot: xi_dot must have shape (6,)")
    y = xi[3] * xi[3] + xi[4] * xi[4] + xi[5] * xi[5]
    ydot = 2.0 * (xi[3] * xi_dot[3] + xi[4] * xi_dot[4] + xi[5] * xi_dot[5])
    a1, a2, a3, a4 = _coef_tangent(y)
    b1, b2, b3, b4 = _coef_tangent_dy(y)
    a = ad(xi)
    d = ad(xi_dot)
    a2m = _mm(a, a)
    a3m = _mm(a2m, a)
    a4m = _mm(a2m, a2m)
    d2 = _mm(d, a) + _mm(a, d)  # d(ad^2)/dt
    d3 = _mm(d2, a) + _mm(a2m, d)  # d(ad^3)/dt = d(ad^2) ad + ad^2 d(ad)
    d4 = _mm(d2, a2m) + _mm(a2m, d2)  # d(ad^4)/dt
    return ydot * (b1 * a + b2 * a2m + b3 * a3m + b4 * a4m) + a1 * d + a2 * d2 + a3 * d3 + a4 * d4


# ---------------------------------------------------------------------------------------------
# Allocation-free forms for the kernels: the same maps applied to vectors, written into outputs
# ---------------------------------------------------------------------------------------------
@numba.njit(cache=True, inline="always")
def exp_se3_into(xi, out):
    """out (4, 4) = exp_se3(xi) for a twist xi (6,), without allocating: R = I + A W + B W^2,
    p = (I + B W + C W^2) v with W = hat3(w) and (W^2)_ij = w_i w_j - |w|^2 delta_ij."""
    exp_se3_with_into(xi, _coef_abc(xi[3] * xi[3] + xi[4] * xi[4] + xi[5] * xi[5]), out)


@numba.njit(cache=True, inline="always")
def exp_se3_with_into(xi, abc, out):
    """:func:`exp_se3_into` with its coefficients ``abc = (A, B, C)`` given
    (:func:`exponential_coefficients`)."""
    A, B, C = abc
    w0, w1, w2 = xi[3], xi[4], xi[5]
    y = w0 * w0 + w1 * w1 + w2 * w2
    w = (w0, w1, w2)
    W = ((0.0, -w2, w1), (w2, 0.0, -w0), (-w1, w0, 0.0))
    for i in range(3):
        p = 0.0
        for j in range(3):
            square = w[i] * w[j] - (y if i == j else 0.0)
            identity = 1.0 if i == j else 0.0
            out[i, j] = identity + A * W[i][j] + B * square
            p += (identity + B * W[i][j] + C * square) * xi[j]
        out[i, 3] = p
        out[3, i] = 0.0
    out[3, 3] = 1.0


# ---------------------------------------------------------------------------------------------
# The SE(3) tangent in 3x3 blocks: T(xi) = [[Tw, Q], [0, Tw]] for xi = [v; w]
# ---------------------------------------------------------------------------------------------
# With A = ad(xi) = [[W, V], [0, W]] (W, V the skew matrices of w, v), A^k = [[W^k, P_k],
# [0, W^k]] and P_k = sum_i W^i V W^(k-1-i). By the identity a^ b^ = b a^T - (a.b) I and
# W^3 = -y W (y = |w|^2): P_2 = v w^T + w v^T - 2 (v.w) I, P_3 = u w^T - w u^T - 3 (v.w) W with
# u = w x v, and P_4 = -y P_2 - 2 (v.w) W^2. So T = I + a1 A + a2 A^2 + a3 A^3 + a4 A^4 has
#   Tw = I + alpha W + beta W^2,  alpha = a1 - y a3,  beta = a2 - y a4,
#   Q  = a1 V + beta P_2 + a3 P_3 - 2 a4 (v.w) W^2,
# applied below to vectors with cross and dot products (no 6x6 matrix, no 3x3 product).
@numba.njit(cache=True, inline="always")
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@numba.njit(cache=True, inline="always")
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@numba.njit(cache=True, inline="always")
def _rotation_block(alpha, beta, w, x):
    """(I + alpha W + beta W^2) x (3-tuple), W the skew matrix of w."""
    wx = _cross(w, x)
    wwx = _cross(w, wx)
    return (x[0] + alpha * wx[0] + beta * wwx[0], x[1] + alpha * wx[1] + beta * wwx[1],
            x[2] + alpha * wx[2] + beta * wwx[2])


@numba.njit(cache=True, inline="always")
def _coupling_block(a1, beta, a3, a4, v, w, u, vw, y, x):
    """Q x (3-tuple) for Q = a1 V + beta P_2 + a3 P_3 - 2 a4 (v.w) W^2 (see above)."""
    vx, wx, ux = _dot(v, x), _dot(w, x), _dot(u, x)
    v_cross, w_cross = _cross(v, x), _cross(w, x)
    return (_coupling_row(0, a1, beta, a3, a4, v, w, u, vw, y, x, vx, wx, ux, v_cross, w_cross),
            _coupling_row(1, a1, beta, a3, a4, v, w, u, vw, y, x, vx, wx, ux, v_cross, w_cross),
            _coupling_row(2, a1, beta, a3, a4, v, w, u, vw, y, x, vx, wx, ux, v_cross, w_cross))


@numba.njit(cache=True, inline="always")
def _coupling_row(r, a1, beta, a3, a4, v, w, u, vw, y, x, vx, wx, ux, v_cross, w_cross):
    P2 = v[r] * wx + w[r] * vx - 2.0 * vw * x[r]
    P3 = u[r] * wx - w[r] * ux - 3.0 * vw * w_cross[r]
    W2 = w[r] * wx - y * x[r]
    return a1 * v_cross[r] + beta * P2 + a3 * P3 - 2.0 * a4 * vw * W2


@numba.njit(cache=True, inline="always")
def tangent_se3_columns_into(xi, a, B, d, out):
    """out[:, k] (6, d) = tangent_se3(xi) @ B[:, k] for k < d, by the 3x3 blocks of T (above),
    with ``a = (a1, .., a4)`` of :func:`exponential_coefficients`: the motion subspace
    ``T(psi) B`` of an exponential joint, about 60 products per column after about 20 shared
    ones."""
    a1, a2, a3, a4 = a
    v = (xi[0], xi[1], xi[2])
    w = (xi[3], xi[4], xi[5])
    y, vw = _dot(w, w), _dot(v, w)
    u = _cross(w, v)
    alpha, beta = a1 - y * a3, a2 - y * a4
    for k in range(d):
        bv = (B[0, k], B[1, k], B[2, k])
        bw = (B[3, k], B[4, k], B[5, k])
        top = _rotation_block(alpha, beta, w, bv)
        coupling = _coupling_block(a1, beta, a3, a4, v, w, u, vw, y, bw)
        bottom = _rotation_block(alpha, beta, w, bw)
        for r in range(3):
            out[r, k] = top[r] + coupling[r]
            out[3 + r, k] = bottom[r]


@numba.njit(cache=True, inline="always")
def _rate_row(r, c, v, w, u, v_dot, w_dot, u_dot, vw, vw_dot, y, y_dot):
    """Row r of the top block of (dT/dt) xi_dot, ``dTw/dt v_dot + dQ/dt w_dot``, by the
    derivatives of the block forms above (x = w_dot: w_dot x x = 0). dQ/dt is the block Q
    with its coefficients' rates (:func:`_coupling_row`), plus the coefficients times the
    rates of V, P_2, P_3 and (v.w) W^2."""
    a1, a3, a4, alpha, beta, alpha_dot, beta_dot, a1_dot, a3_dot, a4_dot = c
    x = w_dot
    wx, w_dot_x, vx, v_dot_x = _dot(w, x), _dot(w_dot, x), _dot(v, x), _dot(v_dot, x)
    ux, u_dot_x = _dot(u, x), _dot(u_dot, x)
    w_cross, v_cross, v_dot_cross = _cross(w, x), _cross(v, x), _cross(v_dot, x)
    coefficients_rate = _coupling_row(r, a1_dot, beta_dot, a3_dot, a4_dot, v, w, u, vw, y, x,
                                      vx, wx, ux, v_cross, w_cross)
    P2_dot = (v_dot[r] * wx + v[r] * w_dot_x + w_dot[r] * vx + w[r] * v_dot_x
              - 2.0 * vw_dot * x[r])
    P3_dot = (u_dot[r] * wx + u[r] * w_dot_x - w_dot[r] * ux - w[r] * u_dot_x
              - 3.0 * vw_dot * w_cross[r])
    W2 = w[r] * wx - y * x[r]
    W2_dot = w_dot[r] * wx + w[r] * w_dot_x - y_dot * x[r]
    return (coefficients_rate + a1 * v_dot_cross[r] + beta * P2_dot + a3 * P3_dot
            - 2.0 * a4 * (vw_dot * W2 + vw * W2_dot))


@numba.njit(cache=True, inline="always")
def _rotation_block_rate(alpha, beta, alpha_dot, beta_dot, w, w_dot, x):
    """(dTw/dt) x (3-tuple): alpha' W x + alpha W' x + beta' W^2 x + beta (W' W + W W') x."""
    wx, w_dot_x = _cross(w, x), _cross(w_dot, x)
    wwx, w_dot_wx, w_w_dot_x = _cross(w, wx), _cross(w_dot, wx), _cross(w, w_dot_x)
    return (alpha_dot * wx[0] + alpha * w_dot_x[0] + beta_dot * wwx[0]
            + beta * (w_dot_wx[0] + w_w_dot_x[0]),
            alpha_dot * wx[1] + alpha * w_dot_x[1] + beta_dot * wwx[1]
            + beta * (w_dot_wx[1] + w_w_dot_x[1]),
            alpha_dot * wx[2] + alpha * w_dot_x[2] + beta_dot * wwx[2]
            + beta * (w_dot_wx[2] + w_w_dot_x[2]))


@numba.njit(cache=True, inline="always")
def tangent_se3_rate_blocks_into(xi, xi_dot, a, b, out):
    """out (6,) = tangent_se3_dot(xi, xi_dot) @ xi_dot (:func:`tangent_se3_rate_into`) by the
    time derivatives of the 3x3 blocks: ``[dTw/dt v_dot + dQ/dt w_dot; dTw/dt w_dot]``, with
    ``a``, ``b`` of :func:`exponential_coefficients`."""
    a1, a2, a3, a4 = a
    b1, b2, b3, b4 = b
    v, w = (xi[0], xi[1], xi[2]), (xi[3], xi[4], xi[5])
    v_dot, w_dot = (xi_dot[0], xi_dot[1], xi_dot[2]), (xi_dot[3], xi_dot[4], xi_dot[5])
    y, vw = _dot(w, w), _dot(v, w)
    y_dot, vw_dot = 2.0 * _dot(w, w_dot), _dot(v_dot, w) + _dot(v, w_dot)
    u = _cross(w, v)
    u_dot_1, u_dot_2 = _cross(w_dot, v), _cross(w, v_dot)
    u_dot = (u_dot_1[0] + u_dot_2[0], u_dot_1[1] + u_dot_2[1], u_dot_1[2] + u_dot_2[2])
    alpha, beta = a1 - y * a3, a2 - y * a4
    alpha_dot = y_dot * (b1 - a3 - y * b3)
    beta_dot = y_dot * (b2 - a4 - y * b4)
    c = (a1, a3, a4, alpha, beta, alpha_dot, beta_dot, b1 * y_dot, b3 * y_dot, b4 * y_dot)
    top = _rotation_block_rate(alpha, beta, alpha_dot, beta_dot, w, w_dot, v_dot)
    bottom = _rotation_block_rate(alpha, beta, alpha_dot, beta_dot, w, w_dot, w_dot)
    for r in range(3):
        out[r] = top[r] + _rate_row(r, c, v, w, u, v_dot, w_dot, u_dot, vw, vw_dot, y, y_dot)
        out[3 + r] = bottom[r]
