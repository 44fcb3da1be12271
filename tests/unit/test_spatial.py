"""Unit tests of softloco.spatial.lie: identities, round trips, tangents, small angles, Pinocchio.

References are computed independently of lie.py wherever possible: hat/ad matrices are rebuilt
here from their definitions, matrix exponentials and tangent operators come from
scipy.linalg.expm (block-matrix forms) or from float64 power series at small angles, and
derivatives from 4th-order central finite differences.
"""

import math
from decimal import Decimal, localcontext

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from softloco.spatial import (
    Ad,
    Ad_inv,
    ad,
    coad,
    exp_se3,
    exp_so3,
    hat3,
    hat6,
    inverse_se3,
    lie,
    log_se3,
    log_so3,
    quat_to_rot,
    rot_to_quat,
    tangent_se3,
    tangent_se3_dot,
    tangent_se3_inv,
    tangent_so3,
    tangent_so3_inv,
    tangent_so3_rate,
    vee3,
    vee6,
)

PI = math.pi
FAST = settings(max_examples=60, deadline=None)
SLOW = settings(max_examples=25, deadline=None)

# ---------------------------------------------------------------------------------------------
# Independent references
# ---------------------------------------------------------------------------------------------


def skew(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def se3_mat(xi):
    X = np.zeros((4, 4))
    X[:3, :3] = skew(xi[3:])
    X[:3, 3] = xi[:3]
    return X


def ad_ref(xi):
    A = np.zeros((6, 6))
    A[:3, :3] = A[3:, 3:] = skew(xi[3:])
    A[:3, 3:] = skew(xi[:3])
    return A


def Ad_ref(g):
    R, p = g[:3, :3], g[:3, 3]
    A = np.zeros((6, 6))
    A[:3, :3] = A[3:, 3:] = R
    A[:3, 3:] = skew(p) @ R
    return A


def phi1_expm(A):
    """sum_k A^k/(k+1)! = (e^A - I)/A via expm([[A, I], [0, 0]])."""
    n = A.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = A
    M[:n, n:] = np.eye(n)
    return scipy.linalg.expm(M)[:n, n:]


def tangent_ref(xi):
    """Right tangent sum_k (-1)^k ad^k/(k+1)! from expm."""
    return phi1_expm(-ad_ref(xi))


def tangent_dot_ref(xi, xd):
    """d/dt tangent_ref(xi + t xd) at t = 0, exactly, via the block [[A, dA], [0, A]] trick."""
    A, dA = -ad_ref(xi), -ad_ref(xd)
    big = np.zeros((12, 12))
    big[:6, :6] = big[6:, 6:] = A
    big[:6, 6:] = dA
    return phi1_expm(big)[:6, 6:]


def tangent_so3_ref(w):
    return phi1_expm(-skew(w))


def power_series(A, coef, nterms=30):
    """sum_k coef(k) A^k, k < nterms, in float64."""
    out = np.zeros_like(A)
    P = np.eye(A.shape[0])
    for k in range(nterms):
        out += coef(k) * P
        P = P @ A
    return out


def tangent_series(xi, nterms=30):
    return power_series(ad_ref(xi), lambda k: (-1) ** k / math.factorial(k + 1), nterms)


def tangent_dot_series(xi, xd, nterms=30):
    A, D = ad_ref(xi), ad_ref(xd)
    out = np.zeros((6, 6))
    powers = [np.eye(6)]
    for _ in range(nterms):
        powers.append(powers[-1] @ A)
    for k in range(1, nterms):
        dk = sum(powers[i] @ D @ powers[k - 1 - i] for i in range(k))
        out += (-1) ** k / math.factorial(k + 1) * dk
    return out


def fd4(f, h):
    """4th-order central difference of f at 0."""
    return (-f(2 * h) + 8 * f(h) - 8 * f(-h) + f(-2 * h)) / (12 * h)


def axis_angle(n, theta):
    n = np.asarray(n, dtype=float)
    return theta * n / np.linalg.norm(n)


# ---------------------------------------------------------------------------------------------
# Strategies
# ---------------------------------------------------------------------------------------------
coord = st.floats(-1.0, 1.0)
unit3 = (
    st.tuples(coord, coord, coord)
    .map(np.array)
    .filter(lambda a: np.linalg.norm(a) > 0.1)
    .map(lambda a: a / np.linalg.norm(a))
)
vec3 = st.tuples(*[st.floats(-2.0, 2.0)] * 3).map(np.array)


def rotvec(angles):
    return st.tuples(unit3, angles).map(lambda t: t[0] * t[1])


generic_angle = st.floats(0.0, PI - 1e-6)
tiny_angle = st.floats(0.0, 1e-9)
below_pi_angle = st.floats(PI - 2e-6, PI - 1e-6)  # within 1e-6 of the log's validity limit
near_pi_angle = st.floats(PI - 1e-6, PI)
log_angle = st.one_of(generic_angle, tiny_angle, below_pi_angle)
any_angle = st.one_of(generic_angle, tiny_angle, near_pi_angle)

w_log = rotvec(log_angle)
w_any = rotvec(any_angle)
w_near_pi = rotvec(near_pi_angle)
w_wide = rotvec(st.one_of(st.floats(0.0, 3.5), tiny_angle))  # crosses pi and the series switch


def twist(ws):
    return st.tuples(vec3, ws).map(lambda t: np.concatenate(t))


xi_log = twist(w_log)
xi_any = twist(w_any)
xi_wide = twist(w_wide)
xi_dir = st.tuples(vec3, vec3).map(lambda t: np.concatenate(t))
pose = xi_any.map(exp_se3)
quat = (
    st.tuples(st.floats(-1, 1), coord, coord, coord)
    .map(np.array)
    .filter(lambda q: np.linalg.norm(q) > 0.1)
)


# ---------------------------------------------------------------------------------------------
# hat / vee, algebraic identities
# ---------------------------------------------------------------------------------------------
@FAST
@given(vec3, vec3)
def test_hat3_vee3(w, u):
    W = hat3(w)
    np.testing.assert_array_equal(W, skew(w))
    np.testing.assert_array_equal(vee3(W), w)
    np.testing.assert_allclose(W @ u, np.cross(w, u), atol=1e-15)
    np.testing.assert_array_equal(hat3(vee3(skew(u))), skew(u))


@FAST
@given(xi_dir)
def test_hat6_vee6(xi):
    X = hat6(xi)
    np.testing.assert_array_equal(X, se3_mat(xi))
    np.testing.assert_array_equal(vee6(X), xi)
    np.testing.assert_array_equal(hat6(vee6(X)), X)


@FAST
@given(xi_dir, xi_dir)
def test_ad_is_commutator(x, y):
    X, Y = hat6(x), hat6(y)
    np.testing.assert_allclose(hat6(ad(x) @ y), X @ Y - Y @ X, atol=1e-14)
    np.testing.assert_array_equal(ad(x), ad_ref(x))
    np.testing.assert_array_equal(coad(x), ad(x).T)
    # Newton-Euler power: ad(eta) eta = 0, hence eta . coad(eta) (M eta) = 0.
    np.testing.assert_allclose(ad(x) @ x, 0.0, atol=1e-14)


@FAST
@given(pose, xi_dir)
def test_Ad_conjugates_ad(g, x):
    np.testing.assert_allclose(Ad(g), Ad_ref(g), rtol=0, atol=1e-15)
    np.testing.assert_allclose(Ad(g) @ ad(x) @ Ad_inv(g), ad(Ad(g) @ x), atol=1e-12)
    # Ad(g) x is the twist of g hat6(x) g^-1
    np.testing.assert_allclose(hat6(Ad(g) @ x), g @ hat6(x) @ np.linalg.inv(g), atol=1e-12)


@FAST
@given(pose, pose)
def test_Ad_homomorphism_and_inverse(g1, g2):
    np.testing.assert_allclose(Ad(g1 @ g2), Ad(g1) @ Ad(g2), atol=1e-12)
    np.testing.assert_allclose(Ad_inv(g1), np.linalg.inv(Ad(g1)), atol=1e-12)
    np.testing.assert_allclose(Ad_inv(g1), Ad(inverse_se3(g1)), atol=1e-14)
    np.testing.assert_allclose(inverse_se3(g1) @ g1, np.eye(4), atol=1e-14)
    np.testing.assert_allclose(inverse_se3(g1), np.linalg.inv(g1), atol=1e-13)


# ---------------------------------------------------------------------------------------------
# exp / log
# ---------------------------------------------------------------------------------------------
@FAST
@given(w_any)
def test_exp_so3_matches_expm(w):
    R = exp_so3(w)
    np.testing.assert_allclose(R, scipy.linalg.expm(skew(w)), atol=1e-14)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
    assert abs(np.linalg.det(R) - 1.0) < 1e-14


@FAST
@given(xi_any)
def test_exp_se3_matches_expm(xi):
    np.testing.assert_allclose(exp_se3(xi), scipy.linalg.expm(se3_mat(xi)), atol=1e-13)


@FAST
@given(w_log)
def test_log_exp_so3(w):
    np.testing.assert_allclose(log_so3(exp_so3(w)), w, rtol=0, atol=1e-14)


@FAST
@given(xi_log)
def test_log_exp_se3(xi):
    np.testing.assert_allclose(log_se3(exp_se3(xi)), xi, rtol=0, atol=1e-13)


@FAST
@given(w_any)
def test_exp_log_so3(w):
    R = exp_so3(w)
    w2 = log_so3(R)
    assert np.linalg.norm(w2) <= PI + 1e-15
    np.testing.assert_allclose(exp_so3(w2), R, atol=1e-14)


@FAST
@given(w_near_pi)
def test_log_so3_near_pi(w):
    R = exp_so3(w)
    w2 = log_so3(R)
    # round trip of the rotation (required ~1e-9; achieved to rounding)
    np.testing.assert_allclose(exp_so3(w2), R, atol=1e-13)
    # the angle and the axis are recovered (the axis up to sign at pi)
    assert abs(np.linalg.norm(w2) - np.linalg.norm(w)) < 1e-13
    assert abs(abs(w2 @ w) - np.linalg.norm(w) ** 2) < 1e-12


@FAST
@given(twist(w_any))
def test_exp_log_se3(xi):
    g = exp_se3(xi)
    np.testing.assert_allclose(exp_se3(log_se3(g)), g, atol=1e-13)


@pytest.mark.parametrize(
    "n", [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (1, -2, 3), (-0.3, 0.1, -0.9)]
)
def test_log_at_exactly_pi(n):
    n = np.asarray(n, float) / np.linalg.norm(n)
    R = 2.0 * np.outer(n, n) - np.eye(3)  # rotation by pi about n
    w = log_so3(R)
    assert abs(np.linalg.norm(w) - PI) < 1e-15
    np.testing.assert_allclose(abs(w @ n), PI, atol=1e-14)
    np.testing.assert_allclose(exp_so3(w), R, atol=1e-15)
    g = np.eye(4)
    g[:3, :3] = R
    g[:3, 3] = (0.3, -1.0, 2.0)
    np.testing.assert_allclose(exp_se3(log_se3(g)), g, atol=1e-14)


@FAST
@given(quat)
def test_exp_log_random_rotations(q):
    R = quat_to_rot(q)
    np.testing.assert_allclose(exp_so3(log_so3(R)), R, atol=1e-14)


def test_log_zero_and_tiny():
    np.testing.assert_array_equal(log_so3(np.eye(3)), np.zeros(3))
    np.testing.assert_array_equal(log_se3(np.eye(4)), np.zeros(6))
    for theta in (1e-300, 1e-12, 1e-9):
        w = axis_angle((0.2, -0.5, 0.7), theta)
        np.testing.assert_allclose(log_so3(exp_so3(w)), w, rtol=1e-14, atol=1e-300)


def test_strided_inputs():
    xi = np.array([0.3, -0.2, 0.5, 0.4, -1.1, 0.7])
    g = exp_se3(xi)
    np.testing.assert_allclose(log_so3(g[:3, :3]), xi[3:], atol=1e-15)
    big = np.zeros(12)
    big[::2] = xi
    np.testing.assert_array_equal(exp_se3(big[::2]), g)


def test_shape_errors():
    with pytest.raises(ValueError):
        hat3(np.zeros(4))
    with pytest.raises(ValueError):
        exp_se3(np.zeros(5))
    with pytest.raises(ValueError):
        Ad(np.eye(3))
    with pytest.raises(ValueError):
        quat_to_rot(np.zeros(4))


# ---------------------------------------------------------------------------------------------
# Tangent operators
# ---------------------------------------------------------------------------------------------
def _body_rate_so3(w, wd, h=1e-3):
    R0 = exp_so3(w)
    Rd = fd4(lambda t: exp_so3(w + t * wd), h)
    return vee3(R0.T @ Rd)


def _body_rate_se3(xi, xd, h=1e-3):
    g0 = exp_se3(xi)
    gd = fd4(lambda t: exp_se3(xi + t * xd), h)
    return vee6(inverse_se3(g0) @ gd)


@pytest.mark.parametrize("theta", [0.0, 1e-8, 0.7, 2.0, 2.5, 3.0, 3.1415, 4.0])
def test_tangent_so3_finite_difference(theta):
    rng = np.random.default_rng(int(1e3 * theta) + 1)
    for _ in range(5):
        w = axis_angle(rng.normal(size=3), theta)
        wd = rng.normal(size=3)
        np.testing.assert_allclose(tangent_so3(w) @ wd, _body_rate_so3(w, wd), atol=1e-10)


@pytest.mark.parametrize("theta", [0.0, 1e-8, 0.7, 2.0, 2.5, 3.0, 3.1415, 4.0])
def test_tangent_se3_finite_difference(theta):
    rng = np.random.default_rng(int(1e3 * theta) + 2)
    for _ in range(5):
        xi = np.concatenate([rng.normal(size=3), axis_angle(rng.normal(size=3), theta)])
        xd = rng.normal(size=6)
        np.testing.assert_allclose(tangent_se3(xi) @ xd, _body_rate_se3(xi, xd), atol=1e-9)


@FAST
@given(w_wide, vec3)
def test_tangent_so3_hypothesis(w, wd):
    T = tangent_so3(w)
    np.testing.assert_allclose(T, tangent_so3_ref(w), atol=1e-14)
    np.testing.assert_allclose(T @ wd, _body_rate_so3(w, wd), atol=1e-9)


@FAST
@given(xi_wide, xi_dir)
def test_tangent_se3_hypothesis(xi, xd):
    T = tangent_se3(xi)
    np.testing.assert_allclose(T, tangent_ref(xi), atol=1e-13)
    np.testing.assert_allclose(T @ xd, _body_rate_se3(xi, xd), atol=1e-8)


@FAST
@given(w_wide)
def test_tangent_so3_inv(w):
    Ti = tangent_so3_inv(w)
    np.testing.assert_allclose(Ti, np.linalg.inv(tangent_so3(w)), atol=1e-13)
    np.testing.assert_allclose(Ti @ tangent_so3_ref(w), np.eye(3), atol=1e-13)


@FAST
@given(xi_wide)
def test_tangent_se3_inv(xi):
    Ti = tangent_se3_inv(xi)
    np.testing.assert_allclose(Ti, np.linalg.inv(tangent_se3(xi)), atol=1e-12)
    np.testing.assert_allclose(Ti @ tangent_ref(xi), np.eye(6), atol=1e-12)


def test_tangent_rotation_blocks():
    """The rotation blocks of the SE(3) tangents are the SO(3) tangents; V(w) = T_so3(-w)."""
    xi = np.array([0.4, -1.2, 0.3, 1.1, 0.6, -1.9])
    w = xi[3:]
    for T6, T3 in ((tangent_se3(xi), tangent_so3(w)), (tangent_se3_inv(xi), tangent_so3_inv(w))):
        np.testing.assert_allclose(T6[:3, :3], T3, atol=1e-15)
        np.testing.assert_allclose(T6[3:, 3:], T3, atol=1e-15)
        np.testing.assert_array_equal(T6[3:, :3], np.zeros((3, 3)))
    np.testing.assert_allclose(exp_se3(xi)[:3, 3], tangent_so3(-w) @ xi[:3], atol=1e-15)


@pytest.mark.parametrize("factor", [1 - 1e-9, 1.0, 1 + 1e-9])
def test_series_switch_is_continuous(factor):
    """tangent_se3/_inv/_dot agree with expm references on both sides of the series switch."""
    rng = np.random.default_rng(7)
    for _ in range(5):
        xi = np.concatenate([rng.normal(size=3), axis_angle(rng.normal(size=3), 2.5 * factor)])
        xd = rng.normal(size=6)
        np.testing.assert_allclose(tangent_se3(xi), tangent_ref(xi), atol=1e-14)
        np.testing.assert_allclose(tangent_se3_inv(xi) @ tangent_ref(xi), np.eye(6), atol=1e-14)
        np.testing.assert_allclose(tangent_se3_dot(xi, xd), tangent_dot_ref(xi, xd), atol=1e-13)
        np.testing.assert_allclose(exp_so3(xi[3:]), scipy.linalg.expm(skew(xi[3:])), atol=1e-15)


# ---------------------------------------------------------------------------------------------
# tangent_se3_dot
# ---------------------------------------------------------------------------------------------
def _tangent_dot_fd(xi, xd, h=1e-3):
    return fd4(lambda t: tangent_se3(xi + t * xd), h)


@pytest.mark.parametrize("theta", [0.0, 1e-6, 1e-3, 0.5, 2.0, 2.5, 3.0, 4.5])
def test_tangent_se3_dot_finite_difference(theta):
    rng = np.random.default_rng(int(1e3 * theta) + 3)
    for _ in range(5):
        xi = np.concatenate([rng.normal(size=3), axis_angle(rng.normal(size=3), theta)])
        xd = rng.normal(size=6)
        dT = tangent_se3_dot(xi, xd)
        np.testing.assert_allclose(dT, _tangent_dot_fd(xi, xd), atol=1e-9)
        np.testing.assert_allclose(dT, tangent_dot_ref(xi, xd), atol=1e-12)


@FAST
@given(xi_wide, xi_dir)
def test_tangent_se3_dot_hypothesis(xi, xd):
    dT = tangent_se3_dot(xi, xd)
    np.testing.assert_allclose(dT, tangent_dot_ref(xi, xd), atol=1e-12)
    np.testing.assert_allclose(dT, _tangent_dot_fd(xi, xd), atol=1e-8)


@pytest.mark.parametrize("theta", [0.0, 1e-6, 1e-3, 0.5, 2.0, 2.49, 2.51, 3.0, 4.5])
def test_tangent_so3_rate_against_finite_differences(theta):
    """(d/dt tangent_so3) w_dot against a fourth-order finite difference of tangent_so3 along
    w + t w_dot, on both sides of the series / closed-form switch (theta = 2.5)."""
    rng = np.random.default_rng(int(1e3 * theta) + 11)
    for _ in range(5):
        w, w_dot = axis_angle(rng.normal(size=3), theta), rng.normal(size=3)
        reference = fd4(lambda t, w=w, w_dot=w_dot: tangent_so3(w + t * w_dot), 1e-3) @ w_dot
        np.testing.assert_allclose(tangent_so3_rate(w, w_dot), reference, atol=1e-9)


def test_tangent_se3_dot_linear_in_rate():
    xi = np.array([0.4, -1.2, 0.3, 1.1, 0.6, -1.9])
    a, b = np.array([1.0, 2, 3, 4, 5, 6]), np.array([-0.5, 0.1, 0.2, -0.3, 0.7, 0.0])
    np.testing.assert_allclose(
        tangent_se3_dot(xi, 2 * a - b),
        2 * tangent_se3_dot(xi, a) - tangent_se3_dot(xi, b),
        atol=1e-14,
    )
    np.testing.assert_array_equal(tangent_se3_dot(xi, np.zeros(6)), np.zeros((6, 6)))


# ---------------------------------------------------------------------------------------------
# Small-angle accuracy against float64 power series (exact at these angles)
# ---------------------------------------------------------------------------------------------
SMALL = np.geomspace(1e-7, 1e-3, 9)


@pytest.mark.parametrize("theta", SMALL)
def test_small_angle_exp_so3(theta):
    w = axis_angle((0.3, -0.8, 0.5), theta)
    ref = power_series(skew(w), lambda k: 1 / math.factorial(k))
    np.testing.assert_allclose(exp_so3(w), ref, rtol=0, atol=2e-16)
    # the skew part (size theta) is relatively accurate
    np.testing.assert_allclose(vee3(exp_so3(w)), vee3(ref), rtol=1e-15, atol=0)
    np.testing.assert_allclose(log_so3(ref), w, rtol=1e-14)
    ref_t = power_series(skew(w), lambda k: (-1) ** k / math.factorial(k + 1))
    np.testing.assert_allclose(tangent_so3(w), ref_t, rtol=0, atol=2e-16)
    np.testing.assert_allclose(tangent_so3_inv(w) @ ref_t, np.eye(3), rtol=0, atol=1e-15)


@pytest.mark.parametrize("theta", SMALL)
def test_small_angle_tangent_se3(theta):
    rng = np.random.default_rng(11)
    for _ in range(3):
        xi = np.concatenate([rng.normal(size=3), axis_angle(rng.normal(size=3), theta)])
        xd = rng.normal(size=6)
        ref = tangent_series(xi)
        np.testing.assert_allclose(tangent_se3(xi), ref, rtol=0, atol=1e-15)
        np.testing.assert_allclose(tangent_se3_inv(xi) @ ref, np.eye(6), rtol=0, atol=1e-15)
        np.testing.assert_allclose(
            tangent_se3_dot(xi, xd), tangent_dot_series(xi, xd), rtol=0, atol=1e-15
        )
        g_ref = power_series(se3_mat(xi), lambda k: 1 / math.factorial(k))
        np.testing.assert_allclose(exp_se3(xi), g_ref, rtol=0, atol=1e-15)
        np.testing.assert_allclose(log_se3(g_ref), xi, rtol=0, atol=1e-15)


# ---------------------------------------------------------------------------------------------
# Coefficient functions against a 70-digit decimal reference (checks the series/closed-form switch)
# ---------------------------------------------------------------------------------------------
def _dec_sin_cos(x):
    s, c, term, k = Decimal(0), Decimal(0), Decimal(1), 0
    eps = Decimal(10) ** -75
    while abs(term) > eps:  # term = x^k / k!
        if k % 4 == 0:
            c += term
        elif k % 4 == 1:
            s += term
        elif k % 4 == 2:
            c -= term
        else:
            s -= term
        k += 1
        term = term * x / k
    return s, c


def _coef_reference(theta):
    with localcontext() as ctx:
        ctx.prec = 70
        t = Decimal(theta)
        s, c = _dec_sin_cos(t)
        sh, ch = _dec_sin_cos(t / 2)
        cot = ch / sh
        t2 = t * t
        n13 = 8 - 8 * c - 5 * t * s + t2 * c
        n24 = -8 * t + 15 * s - 7 * t * c - t2 * s
        ref = {
            "abc": (s / t, (1 - c) / t2, (t - s) / (t2 * t)),
            "d": ((1 - t / 2 * cot) / t2,),
            "tangent": (
                -(4 - 4 * c - t * s) / (2 * t2),
                (4 * t - 5 * s + t * c) / (2 * t2 * t),
                -(2 - 2 * c - t * s) / (2 * t2 * t2),
                (2 * t - 3 * s + t * c) / (2 * t2 * t2 * t),
            ),
            "tangent_dy": (
                n13 / (4 * t2 * t2),
                n24 / (4 * t2 * t2 * t),
                n13 / (4 * t2 * t2 * t2),
                n24 / (4 * t2 * t2 * t2 * t),
            ),
            "tangent_inv": (
                (2 - 3 * t / 4 * cot - t2 / (8 * sh * sh)) / t2,
                (1 - t / 4 * cot - t2 / (8 * sh * sh)) / (t2 * t2),
            ),
        }
        return {k: [float(x) for x in v] for k, v in ref.items()}


COEF_THETAS = [
    1e-7,
    1e-5,
    1e-3,
    0.03,
    0.3,
    0.9,
    1.4,
    2.0,
    2.45,
    2.5,
    2.55,
    2.9,
    3.1,
    3.6,
    4.2,
    5.5,
    6.0,
]


@pytest.mark.parametrize("theta", COEF_THETAS)
def test_coefficients_high_precision(theta):
    funcs = {
        "abc": lie._coef_abc,
        "d": lie._coef_d,
        "tangent": lie._coef_tangent,
        "tangent_dy": lie._coef_tangent_dy,
        "tangent_inv": lie._coef_tangent_inv,
    }
    tol = 6e-16 if theta < lie._THETA_SERIES else 4e-15
    for name, ref in _coef_reference(theta).items():
        got = funcs[name](theta * theta)
        got = got if isinstance(got, tuple) else (got,)
        for k, (a, b) in enumerate(zip(got, ref, strict=True)):
            assert abs(a - b) <= tol * abs(b), (name, k, a, b)


@pytest.mark.parametrize("theta", COEF_THETAS)
def test_exponential_joint_coefficients_high_precision(theta):
    """The exponential joint's one evaluation of every coefficient (its series branch derives
    a1, a2, b1, b2 from A, B, C, a3, a4, b3, b4 by identities) against the same reference."""
    tol = 6e-16 if theta < lie._THETA_SERIES else 4e-15
    ref = _coef_reference(theta)
    got = lie.exponential_coefficients(theta * theta)
    for name, values in zip(("abc", "tangent", "tangent_dy"), got, strict=True):
        for k, (a, b) in enumerate(zip(values, ref[name], strict=True)):
            assert abs(a - b) <= tol * abs(b), (name, k, a, b)


def test_coefficients_at_zero():
    """Exact limits at theta = 0 (no 0/0): T -> I - ad/2 + ad^2/6 - ad^3/24 + ad^4/120 etc."""
    assert lie._coef_abc(0.0) == (1.0, 0.5, 1.0 / 6.0)
    assert lie._coef_d(0.0) == 1.0 / 12.0
    assert lie._coef_tangent(0.0) == (-0.5, 1.0 / 6.0, -1.0 / 24.0, 1.0 / 120.0)
    assert lie._coef_tangent_dy(0.0) == (0.0, 0.0, 1.0 / 360.0, -1.0 / 2520.0)
    assert lie._coef_tangent_inv(0.0) == (1.0 / 12.0, -1.0 / 720.0)


# ---------------------------------------------------------------------------------------------
# Quaternions
# ---------------------------------------------------------------------------------------------
@FAST
@given(quat)
def test_quaternion_round_trip(q):
    R = quat_to_rot(q)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
    assert abs(np.linalg.det(R) - 1.0) < 1e-14
    np.testing.assert_allclose(quat_to_rot(3.7 * q), R, atol=1e-15)
    q2 = rot_to_quat(R)
    assert q2[0] >= 0.0
    assert abs(np.linalg.norm(q2) - 1.0) < 1e-15
    qn = q / np.linalg.norm(q)
    err = min(np.abs(q2 - qn).max(), np.abs(q2 + qn).max())
    assert err < 1e-14
    np.testing.assert_allclose(quat_to_rot(q2), R, atol=1e-15)


@FAST
@given(w_any)
def test_quaternion_matches_exp(w):
    theta = np.linalg.norm(w)
    n = w / theta if theta > 0 else np.array([1.0, 0.0, 0.0])
    q = np.concatenate([[math.cos(theta / 2)], math.sin(theta / 2) * n])
    np.testing.assert_allclose(quat_to_rot(q), exp_so3(w), atol=1e-15)
    q2 = rot_to_quat(exp_so3(w))
    assert q2[0] >= 0.0
    # q and -q are the same rotation; they differ in sign only when cos(theta/2) ~ 0 (theta ~ pi)
    assert min(np.abs(q2 - q).max(), np.abs(q2 + q).max()) < 1e-15


def test_quaternion_active_convention():
    s = math.sqrt(0.5)
    Rz = quat_to_rot(np.array([s, 0.0, 0.0, s]))  # +90 deg about z
    np.testing.assert_allclose(Rz @ np.array([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(rot_to_quat(Rz), [s, 0.0, 0.0, s], atol=1e-16)
    # every Shepperd branch: rotations by pi about x, y, z, plus identity
    for i in range(3):
        e = np.zeros(3)
        e[i] = 1.0
        R = 2.0 * np.outer(e, e) - np.eye(3)
        np.testing.assert_allclose(rot_to_quat(R), np.concatenate([[0.0], e]), atol=1e-16)
    np.testing.assert_array_equal(rot_to_quat(np.eye(3)), [1.0, 0.0, 0.0, 0.0])


# ---------------------------------------------------------------------------------------------
# Pinocchio cross-checks
# ---------------------------------------------------------------------------------------------
def _pin():
    return pytest.importorskip("pinocchio")


@SLOW
@given(quat)
def test_quat_to_rot_vs_pinocchio(q):
    pin = _pin()
    qn = q / np.linalg.norm(q)
    ref = pin.Quaternion(*qn).toRotationMatrix()
    np.testing.assert_allclose(quat_to_rot(q), ref, atol=1e-15)


@SLOW
@given(xi_any)
def test_exp_se3_vs_pinocchio(xi):
    pin = _pin()
    ref = pin.exp6(pin.Motion(xi[:3], xi[3:])).homogeneous
    # Pinocchio's own small-angle Taylor switch costs it up to ~6e-13 near theta ~ 2e-4 (our
    # accuracy is checked against expm and power series above), hence the tolerance.
    np.testing.assert_allclose(exp_se3(xi), ref, atol=5e-12)


@SLOW
@given(twist(rotvec(st.one_of(st.floats(0.0, PI - 1e-3), tiny_angle))))
def test_log_se3_vs_pinocchio(xi):
    pin = _pin()
    g = exp_se3(xi)
    ref = pin.log6(pin.SE3(g[:3, :3], g[:3, 3])).vector
    # pin.log6 is itself off by up to ~1e-12 around theta ~ 2e-3.
    np.testing.assert_allclose(log_se3(g), ref, atol=1e-11)


@SLOW
@given(pose)
def test_Ad_vs_pinocchio(g):
    pin = _pin()
    M = pin.SE3(g[:3, :3].copy(), g[:3, 3].copy())
    np.testing.assert_allclose(Ad(g), M.action, atol=1e-15)
    np.testing.assert_allclose(Ad_inv(g), M.inverse().action, atol=1e-14)


@SLOW
@given(twist(rotvec(st.floats(0.1, PI - 1e-6))))
def test_tangents_vs_pinocchio(xi):
    """Pinocchio's Jexp3/Jexp6 are the right (local) Jacobians: exp(x + d) = exp(x) exp(J d).

    Angles below 0.1 are left out: pin.Jexp6 loses accuracy there (errors ~1.5e-8 at
    theta = 1e-3, ~1e-9 at 4e-3, against power series that tangent_se3 matches to 1e-16).
    """
    pin = _pin()
    np.testing.assert_allclose(tangent_so3(xi[3:]), pin.Jexp3(xi[3:]), atol=1e-12)
    np.testing.assert_allclose(tangent_se3(xi), pin.Jexp6(pin.Motion(xi[:3], xi[3:])), atol=1e-11)
