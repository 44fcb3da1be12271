"""Compiled terms of floating-frame (modal) bodies: the generalized Newton-Euler model of eq. 17
by Gauss quadrature along the span, with the exact kinematics of the material sections.

A section at abscissa X of a modal body sits, in the floating frame, at
``h(X) = [[exp((Phi_r(X) r)^), X e1 + Phi_d(X) r], [0, 1]]`` (eq. 15 with the rotation kept
exact, as Appendix 2 asks). Its twist in its own frame is ``eta(X) = A eta_j + J dr`` with
``A = Ad(h)^-1`` and ``J = [R^T Phi_d; T(Phi_r r) Phi_r]`` (T the right tangent of SO(3)).
Projecting the sections' Newton-Euler equations on (eta_j, dr) gives

    [M   Mc^T] [d eta_j/dt]   [F]
    [Mc  m   ] [d2r/dt2   ] = [Q]

with ``M = sum w A^T M_s A``, ``Mc = sum w J^T M_s A``, ``m = sum w J^T M_s J`` and
``[F; Q] = sum w [A; J]^T (coad(eta) M_s eta - M_s c + gravity)`` plus ``Q -= K r + D dr``,
where ``c = -ad(J dr) A eta_j + dJ/dt dr`` is the velocity part of the section acceleration.
"""

import numba
import numpy as np

from softloco.spatial.action import (
    Ad_inv_transpose_wrench_into,
    Ad_inv_twist_into,
    ad_twist_into,
    coad_wrench_into,
    inertia_in_frame_into,
)
from softloco.spatial.lie import so3_exp_tangent_into, tangent_so3_rate_into


@numba.njit(cache=True)
def section_motion(X, Phi_d, Phi_r, ne, r, dr):
    """Pose h (4, 4) of the section at X in the floating frame, its Jacobian J (6, ne) and
    ``dJ/dt dr`` (6,), for translational and rotational shapes Phi_d, Phi_r (3, >= ne)."""
    h = np.empty((4, 4))
    J = np.empty((6, ne))
    J_dot_dr = np.empty(6)
    section_motion_into(X, Phi_d, Phi_r, ne, r, dr, h, J, J_dot_dr, np.empty((7, 3)))
    return h, J, J_dot_dr


@numba.njit(cache=True, inline="always")
def section_motion_into(X, Phi_d, Phi_r, ne, r, dr, h, J, J_dot_dr, work):
    """:func:`section_motion` written into h (4, 4), J (6, >= ne) (first ne columns) and
    ``J_dot_dr`` (6,), allocation-free (``work`` is (7, 3) scratch):
    ``theta = Phi_r r``, ``R = exp(theta^)``, ``h = [[R, X e1 + Phi_d r], [0, 1]]``,
    ``J = [R^T Phi_d; T(theta) Phi_r]`` and ``dJ/dt dr = [-omega x R^T Phi_d dr;
    dT/dt Phi_r dr]`` with ``omega = T(theta) Phi_r dr``."""
    theta, theta_dot, velocity, omega = work[0], work[1], work[2], work[3]
    T = work[4:7]
    for a in range(3):
        theta[a] = theta_dot[a] = h[a, 3] = velocity[a] = 0.0
        for k in range(ne):
            theta[a] += Phi_r[a, k] * r[k]
            theta_dot[a] += Phi_r[a, k] * dr[k]
            h[a, 3] += Phi_d[a, k] * r[k]
            velocity[a] += Phi_d[a, k] * dr[k]          # Phi_d dr, world of the frame
    h[0, 3] += X
    h[3, 0] = h[3, 1] = h[3, 2] = 0.0
    h[3, 3] = 1.0
    so3_exp_tangent_into(theta, h[:3, :3], T)          # R = exp(theta^), its right tangent
    for a in range(3):
        for k in range(ne):
            Jd, Jr = 0.0, 0.0
            for b in range(3):
                Jd += h[b, a] * Phi_d[b, k]
                Jr += T[a, b] * Phi_r[b, k]
            J[a, k] = Jd
            J[3 + a, k] = Jr
        omega[a] = T[a, 0] * theta_dot[0] + T[a, 1] * theta_dot[1] + T[a, 2] * theta_dot[2]
    v0 = h[0, 0] * velocity[0] + h[1, 0] * velocity[1] + h[2, 0] * velocity[2]     # R^T Phi_d dr
    v1 = h[0, 1] * velocity[0] + h[1, 1] * velocity[1] + h[2, 1] * velocity[2]
    v2 = h[0, 2] * velocity[0] + h[1, 2] * velocity[1] + h[2, 2] * velocity[2]
    J_dot_dr[0] = -(omega[1] * v2 - omega[2] * v1)                # d(R^T)/dt Phi_d dr
    J_dot_dr[1] = -(omega[2] * v0 - omega[0] * v2)
    J_dot_dr[2] = -(omega[0] * v1 - omega[1] * v0)
    tangent_so3_rate_into(theta, theta_dot, J_dot_dr[3:])       # dT/dt Phi_r dr


@numba.njit(cache=True, inline="always")
def section_twist_into(h, J, J_dot_dr, ne, eta, dr, frame_twist, elastic_twist, twist, bias):
    """Twist (6,) of a section of a modal body, its own frame, and the velocity part ``bias``
    (6,) of its acceleration: ``twist = Ad(h)^-1 eta + J dr`` and
    ``bias = dJ/dt dr - ad(J dr) Ad(h)^-1 eta``, so that the section's acceleration is
    ``Ad(h)^-1 d(eta)/dt + J d2r/dt2 + bias``; ``h``, ``J``, ``J_dot_dr`` from
    :func:`section_motion`, ``eta`` (6,) the floating frame's twist, ``dr`` (ne,). Also writes
    the two parts ``frame_twist = Ad(h)^-1 eta`` and ``elastic_twist = J dr`` (6,)."""
    Ad_inv_twist_into(h, eta, frame_twist)
    for i in range(6):
        elastic_twist[i] = 0.0
        for k in range(ne):
            elastic_twist[i] += J[i, k] * dr[k]
        twist[i] = frame_twist[i] + elastic_twist[i]
    ad_twist_into(elastic_twist, frame_twist, bias)
    for i in range(6):
        bias[i] = J_dot_dr[i] - bias[i]


@numba.njit(cache=True, inline="always")
def _add_scaled_transpose_product(A, B, scale, out):
    """out += scale A^T B for small matrices (no allocation, no BLAS call)."""
    for i in range(out.shape[0]):
        for j in range(out.shape[1]):
            total = 0.0
            for k in range(A.shape[0]):
                total += A[k, i] * B[k, j]
            out[i, j] += scale * total


@numba.njit(cache=True)
def modal_terms(scalars, inertia, shapes, ne, stiffness, damping, r, dr, eta, gravity_body):
    """Generalized Newton-Euler terms of one modal body, in its floating frame.

    Parameters
    ----------
    scalars : (n, 2)            abscissa X (m) and quadrature weight (m) of each point.
    inertia : (n, 6, 6)         section inertia per unit length, section frame (kg/m ...).
    shapes : (n, 2, 3, NE)      Phi_d and Phi_r at each point (first ne columns used).
    stiffness, damping : (NE, NE) modal K and D (first ne rows and columns).
    r, dr : (ne,)               modal coordinates and velocities.
    eta : (6,)                  twist of the floating frame, its own frame.
    gravity_body : (3,)         gravitational acceleration in the floating frame axes.

    Returns
    -------
    M (6, 6), Mc (ne, 6), m (ne, ne), F (6,), Q (ne,)
    """
    M = np.zeros((6, 6))
    Mc = np.zeros((ne, 6))
    m = np.zeros((ne, ne))
    F = np.zeros(6)
    Q = np.zeros(ne)
    for a in range(ne):
        for b in range(ne):
            Q[a] -= stiffness[a, b] * r[b] + damping[a, b] * dr[b]
    h = np.empty((4, 4))
    J = np.empty((6, ne))
    J_dot_dr = np.empty(6)
    work = np.empty((7, 3))
    Ms_A = np.empty((6, 6))
    Ms_J = np.empty((6, ne))
    section = np.empty((6, 6))
    rotated = np.empty((6, 6))
    frame_twist = np.empty(6)
    elastic_twist = np.empty(6)
    twist = np.empty(6)
    c = np.empty(6)
    momentum = np.empty(6)
    rhs = np.empty(6)
    body_load = np.empty(6)
    gravity = np.empty(3)
    for p in range(scalars.shape[0]):
        section_motion_into(scalars[p, 0], shapes[p, 0], shapes[p, 1], ne, r, dr, h, J,
                            J_dot_dr, work)
        Ms, w = inertia[p], scalars[p, 1]
        section_twist_into(h, J, J_dot_dr, ne, eta, dr, frame_twist, elastic_twist, twist, c)
        # per unit length: Ms A (row i = A^T Ms[i], Ms symmetric), Ms J, and the load
        # coad(eta) Ms eta - Ms c + Ms [g; 0]
        for a in range(3):
            gravity[a] = h[0, a] * gravity_body[0] + h[1, a] * gravity_body[1] \
                + h[2, a] * gravity_body[2]
        for i in range(6):
            Ad_inv_transpose_wrench_into(h, Ms[i], Ms_A[i])
            for j in range(ne):
                total = 0.0
                for k in range(6):
                    total += Ms[i, k] * J[k, j]
                Ms_J[i, j] = total
            total = 0.0
            for k in range(6):
                total += Ms[i, k] * twist[k]
            momentum[i] = total
        coad_wrench_into(twist, momentum, rhs)
        for i in range(6):
            total = rhs[i]
            for k in range(6):
                total -= Ms[i, k] * c[k]
            for k in range(3):
                total += Ms[i, k] * gravity[k]
            rhs[i] = w * total
        inertia_in_frame_into(h, Ms, section, rotated)     # A^T Ms A
        for i in range(6):
            for j in range(6):
                M[i, j] += w * section[i, j]
        _add_scaled_transpose_product(J, Ms_A, w, Mc)
        _add_scaled_transpose_product(J, Ms_J, w, m)
        Ad_inv_transpose_wrench_into(h, rhs, body_load)     # A^T rhs
        for i in range(6):
            F[i] += body_load[i]
        for i in range(ne):
            total = 0.0
            for k in range(6):
                total += J[k, i] * rhs[k]
            Q[i] += total
    return M, Mc, m, F, Q


@numba.njit(cache=True, inline="always")
def modal_tip_motions_into(modal_index, modal_tip_shapes, modal_length, q, dq, tip_h, tip_J,
                           tip_J_dot_dr, work):
    """Write the tip-section pose (nb, 4, 4), Jacobian (nb, 6, NE) and ``dJ/dt dr`` (nb, 6) of
    every modal body in its floating frame (rows of rigid bodies are left as they are);
    ``work`` is (7, 3) scratch."""
    for j in range(modal_index.shape[0]):
        ne, start = modal_index[j, 0], modal_index[j, 1]
        if ne == 0:
            continue
        section_motion_into(modal_length[j], modal_tip_shapes[j, 0], modal_tip_shapes[j, 1], ne,
                            q[start:start + ne], dq[start:start + ne], tip_h[j], tip_J[j],
                            tip_J_dot_dr[j], work)
