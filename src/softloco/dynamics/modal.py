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

from softloco.spatial.lie import Ad_inv, ad, coad, exp_so3, tangent_se3_dot, tangent_so3


@numba.njit(cache=True)
def section_motion(X, Phi_d, Phi_r, ne, r, dr):
    """Pose h (4, 4) of the section at X in the floating frame, its Jacobian J (6, ne) and
    ``dJ/dt dr`` (6,), for translational and rotational shapes Phi_d, Phi_r (3, >= ne)."""
    theta = Phi_r[:, :ne] @ r
    theta_dot = Phi_r[:, :ne] @ dr
    R = exp_so3(theta)
    h = np.eye(4)
    h[:3, :3] = R
    h[:3, 3] = Phi_d[:, :ne] @ r
    h[0, 3] += X
    T = tangent_so3(theta)
    J = np.empty((6, ne))
    J[:3] = R.T @ Phi_d[:, :ne]
    J[3:] = T @ Phi_r[:, :ne]
    omega = T @ theta_dot
    velocity = R.T @ (Phi_d[:, :ne] @ dr)
    rotation_twist = np.zeros(6)
    rotation_twist[3:] = theta
    rotation_rate = np.zeros(6)
    rotation_rate[3:] = theta_dot
    J_dot_dr = np.empty(6)
    J_dot_dr[:3] = -np.cross(omega, velocity)                # d(R^T)/dt Phi_d dr
    J_dot_dr[3:] = (tangent_se3_dot(rotation_twist, rotation_rate)[3:, 3:]) @ theta_dot
    return h, J, J_dot_dr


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
    Q = -(stiffness[:ne, :ne] @ r + damping[:ne, :ne] @ dr)
    for p in range(scalars.shape[0]):
        h, J, J_dot_dr = section_motion(scalars[p, 0], shapes[p, 0], shapes[p, 1], ne, r, dr)
        A = Ad_inv(h)
        frame_twist = A @ eta
        relative = J @ dr
        twist = frame_twist + relative
        c = -(ad(relative) @ frame_twist) + J_dot_dr
        Ms = scalars[p, 1] * inertia[p]
        MsA = Ms @ A
        MsJ = Ms @ J
        M += A.T @ MsA
        Mc += J.T @ MsA
        m += J.T @ MsJ
        load = np.zeros(6)
        load[:3] = h[:3, :3].T @ gravity_body
        rhs = coad(twist) @ (Ms @ twist) - Ms @ c + Ms @ load
        F += A.T @ rhs
        Q += J.T @ rhs
    return M, Mc, m, F, Q


@numba.njit(cache=True)
def modal_tip_motions(modal_index, modal_tip_shapes, modal_length, q, dq):
    """Tip-section pose (nb, 4, 4), Jacobian (nb, 6, NE) and ``dJ/dt dr`` (nb, 6) of every
    modal body in its floating frame (rows of rigid bodies are left unset)."""
    nb = modal_index.shape[0]
    NE = modal_tip_shapes.shape[3]
    tip_h = np.empty((nb, 4, 4))
    tip_J = np.zeros((nb, 6, NE))
    tip_J_dot_dr = np.empty((nb, 6))
    for j in range(nb):
        ne, start = modal_index[j, 0], modal_index[j, 1]
        if ne == 0:
            continue
        h, J, J_dot_dr = section_motion(modal_length[j], modal_tip_shapes[j, 0],
                                        modal_tip_shapes[j, 1], ne, q[start:start + ne],
                                        dq[start:start + ne])
        tip_h[j] = h
        tip_J[j, :, :ne] = J
        tip_J_dot_dr[j] = J_dot_dr
    return tip_h, tip_J, tip_J_dot_dr
