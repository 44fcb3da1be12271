"""Compiled kernels of the mixed Newton-Euler algorithm (the paper's Appendix 3) on rigid trees.

The three recursions are written in world axes: every twist, wrench and inertia of body j is
expressed with world axes about the body's own origin p_j (the base at the world origin). This
is the algorithm of the paper's body-frame form (eqs. 51-73, with Ad_{g_j,i} moving quantities
between neighbours); world axes only change where the change of frame happens. The paper's
``M_i^+ += Ad^T Upsilon Ad`` (eq. 62) becomes a translation of the child's quantities over the
arm p_j - p_i, and each body inertia is rotated to world axes once, in the first recursion.
Every inertia is kept exactly symmetric, and quantities about each body's origin rather than a
common one keep slender bodies' digits (docs/design.md has the measurements).

Symbols (world axes, about the body origin p_j, unless said otherwise)
----------------------------------------------------------------------
R_j            rotation of g_j; ``frames[j]`` is g_j with its translation set to zero
V_j (6,)       twist, = Ad(R_j) eta_j with eta_j the body twist [v; w]
S_j (6, d)     joint motion subspace, = Ad(R_j) S_local (stored as d rows of S (nv, 6))
c_j (6,)       velocity-product acceleration nu_j of eq. 55
IA_j (6, 6)    articulated inertia M_j^+ (eqs. 56-65)
pA_j (6,)      articulated bias wrench, = -F_j^+ of the paper
f_j (6,)       wrench the parent exerts on body j through joint j (the paper's F_j)

Small products are scalar loops with preallocated outputs: a BLAS call or an allocation costs
more than the arithmetic on 6-vectors.
"""

import math

import numba
import numpy as np

from softloco.dynamics.modal import modal_terms, modal_tip_motions
from softloco.errors import SingularInertiaError
from softloco.model.joints import JOINT_EXPONENTIAL, JOINT_PRISMATIC, JOINT_REVOLUTE
from softloco.spatial.action import (
    Ad_inv_transpose_wrench_into,
    Ad_inv_twist_into,
    Ad_transpose_wrench_into,
    Ad_twist_into,
    ad_twist_into,
    coad_wrench_into,
    compose_into,
    matvec6_into,
    rigid_inertia_in_frame_into,
    rotate_inertia_into,
    shift_inertia_add_into,
    shift_twist_into,
    shift_wrench_add_into,
    symmetrize,
)
from softloco.spatial.lie import Ad_inv, exp_se3_into, tangent_se3_into, tangent_se3_rate_into


@numba.njit(cache=True, inline="always")
def _copy_pose(source, out):
    for r in range(4):
        for col in range(4):
            out[r, col] = source[r, col]


@numba.njit(cache=True)
def exponential_joint_motions(joint_kind, joint_placement, joint_basis, joint_offset, joint_dof,
                              v_start, q, dq):
    """Relative poses, motion subspaces and ``dS/dt dq`` of every exponential joint.

    ``g = placement @ exp((offset + B q)^)``, ``S_local = T(offset + B q) B`` and
    ``nu_local = dT/dt B dq`` (T the right tangent operator of SE(3)); rows of other joints are
    left unset. T is applied to vectors (four actions of ad for each column of B, nine for
    ``nu_local``) instead of being formed as a 6x6 matrix with its derivative: no allocation
    per joint, about ten times fewer operations. Computed in a pass of its own so that the
    revolute and prismatic paths of the hot loop stay free of temporaries. Returns (nb, 4, 4),
    (nb, 6, 6), (nb, 6) arrays, empty when the tree has no exponential joint.
    """
    nb = joint_kind.shape[0]
    rows = 0                     # no allocation for trees without exponential joints
    for j in range(1, nb):
        if joint_kind[j] == JOINT_EXPONENTIAL:
            rows = nb
            break
    g_rel = np.empty((rows, 4, 4))
    S_local = np.empty((rows, 6, 6))
    nu_local = np.empty((rows, 6))
    psi, psi_dot, exp_psi, work = np.empty(6), np.empty(6), np.empty((4, 4)), np.empty((7, 6))
    for j in range(1, rows):
        if joint_kind[j] != JOINT_EXPONENTIAL:
            continue
        d, s = joint_dof[j], v_start[j]
        B = joint_basis[j]
        for r in range(6):
            psi[r], psi_dot[r] = joint_offset[j, r], 0.0
            for k in range(d):
                psi[r] += B[r, k] * q[s + k]
                psi_dot[r] += B[r, k] * dq[s + k]
        exp_se3_into(psi, exp_psi)
        compose_into(joint_placement[j], exp_psi, g_rel[j])
        for k in range(d):                  # columns T(psi) B_k, by actions on vectors
            tangent_se3_into(psi, B[:, k], S_local[j, :, k], work)
        tangent_se3_rate_into(psi, psi_dot, nu_local[j], work)
    return g_rel, S_local, nu_local


@numba.njit(cache=True, inline="always")
def joint_motion_into(kind, placement, basis, q, g_rel, S_local, nu_local):
    """Relative pose, motion subspace and velocity-product acceleration of a fixed, revolute or
    prismatic joint (exponential joints: :func:`exponential_joint_motions`).

    Parameters
    ----------
    kind : int            ``JOINT_*`` code.
    placement : (4, 4)    joint frame in the parent frame.
    basis : (6, 6)        motion basis B (first column used), child frame.
    q : (dof,)            joint coordinates.

    Outputs (written)
    -----------------
    g_rel : (4, 4)        child frame in the parent frame, ``placement @ exp((B q)^)``.
    S_local : (6, 6)      first column: body-frame motion subspace (relative twist
                          ``S_local @ dq``).
    nu_local : (6,)       ``dS_local/dt @ dq``: zero, S is constant for these joints.
    """
    for r in range(6):
        nu_local[r] = 0.0
    if kind == JOINT_REVOLUTE:
        # placement @ exp(q b^), b = (0, w): rotation by theta = |w| q about a = w / |w|,
        # exp(theta a^) = cos I + sin a^ + (1 - cos) a a^T
        norm = math.sqrt(basis[3, 0] ** 2 + basis[4, 0] ** 2 + basis[5, 0] ** 2)
        a0, a1, a2 = basis[3, 0] / norm, basis[4, 0] / norm, basis[5, 0] / norm
        cos, sin = math.cos(norm * q[0]), math.sin(norm * q[0])
        vers = 1.0 - cos
        r00, r01, r02 = cos + vers * a0 * a0, vers * a0 * a1 - sin * a2, vers * a0 * a2 + sin * a1
        r10, r11, r12 = vers * a1 * a0 + sin * a2, cos + vers * a1 * a1, vers * a1 * a2 - sin * a0
        r20, r21, r22 = vers * a2 * a0 - sin * a1, vers * a2 * a1 + sin * a0, cos + vers * a2 * a2
        for r in range(3):
            p0, p1, p2 = placement[r, 0], placement[r, 1], placement[r, 2]
            g_rel[r, 0] = p0 * r00 + p1 * r10 + p2 * r20
            g_rel[r, 1] = p0 * r01 + p1 * r11 + p2 * r21
            g_rel[r, 2] = p0 * r02 + p1 * r12 + p2 * r22
            g_rel[r, 3] = placement[r, 3]
            g_rel[3, r] = 0.0
        g_rel[3, 3] = 1.0
    elif kind == JOINT_PRISMATIC:
        _copy_pose(placement, g_rel)
        for r in range(3):
            g_rel[r, 3] += (placement[r, 0] * basis[0, 0] + placement[r, 1] * basis[1, 0]
                            + placement[r, 2] * basis[2, 0]) * q[0]
    else:
        _copy_pose(placement, g_rel)
    for r in range(6):
        S_local[r, 0] = basis[r, 0]


@numba.njit(cache=True)
def tree_kinematics(parent, joint_kind, joint_placement, joint_basis, joint_offset, joint_dof,
                    v_start, modal, base_pose, base_twist, q, dq):
    """First forward recursion (eqs. 51, 52, 55): poses, twists and joint terms of every body.

    A child of a modal body is attached to its parent's tip section (eqs. 18-20): the parent's
    *distal* frame, which moves with the parent's modal coordinates. ``modal`` is None for a
    model without modal bodies (Numba then compiles the modal branches away) or the tuple of
    modal arrays of :attr:`softloco.model.Model.modal_arrays`.

    Returns
    -------
    poses : (nb, 4, 4)  g_j, body (floating) frame to world.
    V : (nb, 6)         spatial twists, world frame at the world origin (``Ad(g_j) eta_j``).
    S : (nv, 6)         world-frame motion subspaces, one row per joint velocity: row
                        ``v_start[j] + k`` is the k-th column of S_j.
    c : (nb, 6)         velocity-product accelerations nu_j, world frame.
    distal : (nb, 4, 4) pose of the tip section of modal bodies, where their children attach
                        (rows of rigid bodies unset: their children attach to ``poses``).
    V_distal : (nb, 6)  spatial twist of that frame (modal bodies only).
    S_tip : (nb, 6, NE) world-frame tip motion per unit modal velocity (``Ad R Phi(l)``).
    c_tip : (nb, 6)     velocity-product acceleration of the tip section, world frame.
    """
    nb = parent.shape[0]
    NE = 0
    if modal is not None:
        NE = modal[1].shape[3]
    poses = np.empty((nb, 4, 4))
    V = np.empty((nb, 6))
    S = np.empty((q.shape[0], 6))
    c = np.zeros((nb, 6))
    nm = nb if modal is not None else 0      # rows of the tip arrays (none without modes)
    distal = np.empty((nm, 4, 4))
    V_distal = np.empty((nm, 6))
    S_tip = np.zeros((nm, 6, NE))
    c_tip = np.zeros((nm, 6))
    g_rel = np.empty((4, 4))
    S_local = np.empty((6, 6))
    nu_local = np.empty(6)
    relative_twist = np.empty(6)
    scratch = np.empty(6)
    exp_g, exp_S, exp_nu = exponential_joint_motions(
        joint_kind, joint_placement, joint_basis, joint_offset, joint_dof, v_start, q, dq
    )
    if modal is not None:
        tip_h, tip_J, tip_J_dot_dr = modal_tip_motions(modal[0], modal[1], modal[2], q, dq)
    for j in range(nb):
        if j == 0:
            poses[0] = base_pose
            Ad_twist_into(base_pose, base_twist, V[0])
        else:
            i = parent[j]
            d, s = joint_dof[j], v_start[j]
            if joint_kind[j] == JOINT_EXPONENTIAL:
                _copy_pose(exp_g[j], g_rel)
                for r in range(6):
                    nu_local[r] = exp_nu[j, r]
                    for k in range(d):
                        S_local[r, k] = exp_S[j, r, k]
            else:
                joint_motion_into(joint_kind[j], joint_placement[j], joint_basis[j],
                                  q[s:s + d], g_rel, S_local, nu_local)
            parent_pose, parent_twist = poses[i], V[i]
            if modal is not None:
                if modal[0][i, 0] > 0:   # a modal parent: attach at its tip section
                    parent_pose, parent_twist = distal[i], V_distal[i]
            compose_into(parent_pose, g_rel, poses[j])                        # eq. 51
            for r in range(6):
                relative_twist[r] = 0.0
            for k in range(d):
                Ad_twist_into(poses[j], S_local[:, k], S[s + k])
                for r in range(6):
                    relative_twist[r] += S[s + k, r] * dq[s + k]
            for r in range(6):
                V[j, r] = parent_twist[r] + relative_twist[r]                # eq. 52
            ad_twist_into(V[j], relative_twist, c[j])                        # eq. 55
            if d > 0 and joint_kind[j] == JOINT_EXPONENTIAL:
                Ad_twist_into(poses[j], nu_local, scratch)
                for r in range(6):
                    c[j, r] += scratch[r]
        if modal is None:
            continue
        ne, start = modal[0][j, 0], modal[0][j, 1]
        if ne == 0:
            continue
        # tip section of a modal body (eqs. 18-20 with Phi_i(l_i))
        compose_into(poses[j], tip_h[j], distal[j])
        for r in range(6):
            relative_twist[r] = 0.0
        for k in range(ne):
            Ad_twist_into(distal[j], tip_J[j, :, k], S_tip[j, :, k])
            for r in range(6):
                relative_twist[r] += S_tip[j, r, k] * dq[start + k]
        for r in range(6):
            V_distal[j, r] = V[j, r] + relative_twist[r]
        ad_twist_into(V_distal[j], relative_twist, c_tip[j])
        Ad_twist_into(distal[j], tip_J_dot_dr[j], scratch)
        for r in range(6):
            c_tip[j, r] += scratch[r]
    return poses, V, S, c, distal, V_distal, S_tip, c_tip


@numba.njit(cache=True)
def _move_to_body_origins(joint_dof, v_start, modal, poses, V, S, c, S_tip, c_tip):
    """Express every body's twist, motion subspace and velocity-product terms about its own
    origin p_j (world axes) instead of the world origin, in place; return the orientations
    (nb, 4, 4): the poses with zero translation, which map body-frame quantities to these.

    The recursions then move articulated quantities between neighbours over the short arms
    p_j - p_i; about a distant common origin, the inertias of slender bodies (m |p|^2 against
    a small torsional inertia) would lose digits (docs/design.md).
    """
    nb = poses.shape[0]
    frames = poses.copy()
    for j in range(nb):
        p = poses[j, :3, 3]
        frames[j, :3, 3] = 0.0
        shift_twist_into(V[j], p, V[j])
        shift_twist_into(c[j], p, c[j])
        for k in range(joint_dof[j]):
            shift_twist_into(S[v_start[j] + k], p, S[v_start[j] + k])
        if modal is not None:
            for k in range(modal[0][j, 0]):
                shift_twist_into(S_tip[j, :, k], p, S_tip[j, :, k])
            if modal[0][j, 0] > 0:
                shift_twist_into(c_tip[j], p, c_tip[j])
    return frames


@numba.njit(cache=True)
def _add_world_inertias(poses, added_inertia, IA):
    """IA[j] += Ad(g_j)^-T added_inertia[j] Ad(g_j)^-1 for every body (added mass, world axes;
    the frames g_j are rotations: quantities about each body's own origin)."""
    added = np.empty((6, 6))
    for j in range(poses.shape[0]):
        rotate_inertia_into(poses[j], added_inertia[j], added)
        for r in range(6):
            for col in range(6):
                IA[j, r, col] += added[r, col]


#: a joint-space inertia whose Cholesky pivot (or diagonal entry) falls below this fraction of
#: its reference is singular: what remains is round-off (docs/design.md)
PIVOT_TOLERANCE = 1e-12


@numba.njit(cache=True, inline="always")
def _spd_inverse(D, n, out, L, L_inv):
    """out[:n, :n] = D[:n, :n]^-1 for a symmetric positive definite D, by Cholesky
    (D = L L^T, D^-1 = L^-T L^-1: exactly symmetric). ``L`` and ``L_inv`` are (n, n) scratch.

    Returns the smallest pivot relative to its diagonal entry, ``min_k L_kk^2 / D_kk`` (1 for a
    diagonal D, about 1 / cond for a badly coupled one). At or below :data:`PIVOT_TOLERANCE`, D
    is singular or indefinite and ``out`` is not written; NaN entries give NaN.
    """
    smallest = 1.0
    for k in range(n):
        pivot = D[k, k]
        for m in range(k):
            pivot -= L[k, m] * L[k, m]
        ratio = pivot / D[k, k] if D[k, k] > 0.0 else min(pivot, 0.0)
        if ratio <= PIVOT_TOLERANCE:
            return ratio
        smallest = min(smallest, ratio)
        L[k, k] = math.sqrt(pivot)
        for r in range(k + 1, n):
            value = D[r, k]
            for m in range(k):
                value -= L[r, m] * L[k, m]
            L[r, k] = value / L[k, k]
    for col in range(n):                      # L^-1, lower triangular
        L_inv[col, col] = 1.0 / L[col, col]
        for r in range(col + 1, n):
            value = 0.0
            for m in range(col, r):
                value -= L[r, m] * L_inv[m, col]
            L_inv[r, col] = value / L[r, r]
    for r in range(n):                        # (L^-T L^-1)_rc, one triangle mirrored
        for col in range(r, n):
            value = 0.0
            for m in range(col, n):
                value += L_inv[m, r] * L_inv[m, col]
            out[r, col] = out[col, r] = value
    return smallest


@numba.njit(cache=True, inline="always")
def _joint_space_inertia(S, U, s, d, D):
    """D[:d, :d] = S_j^T M^A S_j (eq. 59's k) from the rows ``S[s + a]`` and ``U[s + a] = M^A
    S[s + a]``, one triangle mirrored (exactly symmetric). Returns the smallest diagonal entry
    relative to the sum of the magnitudes of its terms: near zero, the entry is round-off (no
    inertia along that degree of freedom)."""
    smallest = 1.0
    for a in range(d):
        magnitude = 0.0
        for r in range(6):
            magnitude += abs(S[s + a, r] * U[s + a, r])
        for b in range(a, d):
            value = 0.0
            for r in range(6):
                value += S[s + a, r] * U[s + b, r]
            D[a, b] = D[b, a] = value
        if magnitude > 0.0:
            smallest = min(smallest, D[a, a] / magnitude)
        elif magnitude == 0.0:       # nothing moves along this degree of freedom (NaN: skip)
            smallest = 0.0
    return smallest


@numba.njit(cache=True)
def _modal_body_terms(modal, gravity, poses, V, q, dq, modal_force, added_modal, IA, pA):
    """World-frame generalized terms of every modal body (eq. 17): overwrites IA[j] and pA[j]
    with ``Ad^-T M Ad^-1`` and ``-Ad^-T F``; returns Mc (nb, NE, 6) = Mc Ad^-1, m (nb, NE, NE)
    and e (nb, NE) = -(Q + modal force), the modal rows of the body's articulated quantities.
    ``modal_force`` (nv,) holds, at the modal coordinates, generalized forces applied to the
    modes (the ``tau_imposed`` entries there); ``added_modal`` (nb, NE, 6 + NE) or (0, 0, 0),
    added inertia on the modes ``[Mc_a, m_a]`` (floating frame), adds to Mc and m."""
    (modal_index, _, _, modal_point_scalars, modal_point_inertia, modal_point_shapes,
     modal_stiffness, modal_damping) = modal
    nb = modal_index.shape[0]
    NE = modal_point_shapes.shape[3]
    Mc_w = np.zeros((nb, NE, 6))
    m_A = np.zeros((nb, NE, NE))
    e_A = np.zeros((nb, NE))
    eta = np.empty(6)
    for j in range(nb):
        ne, start, first, count = modal_index[j]
        if ne == 0:
            continue
        Ad_inv_twist_into(poses[j], V[j], eta)
        R = poses[j, :3, :3]
        M, Mc, m, F, Q = modal_terms(
            modal_point_scalars[first:first + count], modal_point_inertia[first:first + count],
            modal_point_shapes[first:first + count], ne, modal_stiffness[j], modal_damping[j],
            q[start:start + ne], dq[start:start + ne], eta, R.T @ gravity,
        )
        if added_modal.shape[0] > 0:
            Mc += added_modal[j, :ne, :6]
            m += added_modal[j, :ne, 6:6 + ne]
        rotate_inertia_into(poses[j], M, IA[j])          # frames are rotations (about p_j)
        Ad_inv_transpose_wrench_into(poses[j], -F, pA[j])
        Mc_w[j, :ne] = Mc @ Ad_inv(poses[j])
        m_A[j, :ne, :ne] = m
        e_A[j, :ne] = -(Q + modal_force[start:start + ne])
    return Mc_w, m_A, e_A


@numba.njit(cache=True)
def mixed_dynamics_kernel(
    parent, joint_kind, joint_placement, joint_basis, joint_offset, joint_dof, v_start,
    modal, joint_stiffness, joint_damping, body_mass, body_com, body_rotational_inertia, gravity,
    base_pose, base_twist, q, dq, imposed, ddq_imposed, tau_imposed,
    base_imposed, base_acceleration_imposed, external_wrench, added_inertia,
    added_modal_inertia,
):
    """Mixed forward/inverse dynamics of a free-floating tree of rigid and modal bodies
    (Appendix 3).

    Model arrays are those of :class:`softloco.model.Model` (``model.kernel_arrays``). Joints
    may carry a passive spring-damper: ``joint_stiffness`` and ``joint_damping`` (nv, 6) hold,
    row ``v_start[j] + a``, row a of the joint's (d, d) matrices K_j and C_j; the passive
    generalised force ``-K_j q_j - C_j dq_j`` (strain joints: the beam's rheology, eq. 39) acts
    in addition to the actuation torques, which are what ``tau_imposed`` and ``tau`` hold.
    Modal bodies (``modal`` is None without any, else the tuple ``Model.modal_arrays``; body j
    has ``modal_index[j, 0]`` modes with coordinates from ``modal_index[j, 1]`` in q) are
    condensed in the backward recursion (eqs. 63-68) and give their modal accelerations in the
    second forward one (eq. 73); their children hang at their tip section.

    Parameters
    ----------
    base_pose : (4, 4)         g_0, reference body to world.
    base_twist : (6,)          eta_0, body frame [m/s; rad/s].
    q, dq : (nv,)              joint (and modal) coordinates and velocities.
    imposed : (nv,) bool       bo(j): True where the acceleration is imposed (never modal).
    ddq_imposed : (nv,)        imposed accelerations (read where ``imposed``).
    tau_imposed : (nv,)        imposed actuation torques (read where not ``imposed``); at modal
                               coordinates, generalized forces on the modes.
    base_imposed : bool        True: the reference body's acceleration is imposed (a moving
                               clamp); False: it is computed (free-floating, eq. 22).
    base_acceleration_imposed : (6,) d eta_0/dt, body frame (read if ``base_imposed``).
    external_wrench : (nb, 6)  external wrench on each body, body frame, about the body origin;
                               an empty (0, 6) array for none.
    added_inertia : (nb, 6, 6) acceleration-dependent load ``-A_j eta_dot_j``, body frame; an
                               empty (0, 6, 6) array for none.
    added_modal_inertia : (nb, NE, 6 + NE)  on modal bodies, the rest of the added inertia:
                               the load on the modes is ``-[Mc_a, m_a] [eta_dot_j; r_ddot]``
                               (and ``-Mc_a^T r_ddot`` joins the body's); (0, 0, 0) for none.

    Returns
    -------
    base_acceleration : (6,)   d eta_0/dt, body frame.
    ddq : (nv,)                joint and modal accelerations.
    tau : (nv,)                actuation torques (imposed ones, and those computed, eq. 70).
    body_wrench : (nb, 6)      wrench from the parent onto body j through joint j, body frame;
                               row 0: the wrench that drives an imposed base (zero if free).
    body_acceleration : (nb, 6) d eta_j/dt, body frame.
    poses : (nb, 4, 4)         g_j.
    """
    nb = parent.shape[0]
    # The dynamics is invariant under a translation of the world frame (uniform gravity, loads
    # in body frames), and world-origin quantities such as m p p^T lose digits far from the
    # origin: compute with the origin at the base and put the translation back in the poses.
    origin = base_pose[:3, 3].copy()
    centred_base = base_pose.copy()
    centred_base[:3, 3] = 0.0
    poses, V, S, c, _, _, S_tip, c_tip = tree_kinematics(
        parent, joint_kind, joint_placement, joint_basis, joint_offset, joint_dof, v_start,
        modal, centred_base, base_twist, q, dq,
    )
    frames = _move_to_body_origins(joint_dof, v_start, modal, poses, V, S, c, S_tip, c_tip)
    IA = np.empty((nb, 6, 6))
    pA = np.empty((nb, 6))
    momentum = np.empty(6)
    wrench = np.empty(6)
    for j in range(nb):
        rigid_inertia_in_frame_into(frames[j], body_mass[j], body_com[j],
                                    body_rotational_inertia[j], IA[j])
        matvec6_into(IA[j], V[j], momentum)
        coad_wrench_into(V[j], momentum, pA[j])
        # eq. 53, bias = -(coad(V) M V + gravity); gravity wrench = M [g; 0]
        for r in range(6):
            pA[j, r] = -pA[j, r] - (IA[j, r, 0] * gravity[0] + IA[j, r, 1] * gravity[1]
                                    + IA[j, r, 2] * gravity[2])
    if modal is not None:
        Mc, m_A, e_A = _modal_body_terms(modal, gravity, frames, V, q, dq, tau_imposed,
                                         added_modal_inertia, IA, pA)
    for j in range(nb):
        if external_wrench.shape[0] > 0:
            Ad_inv_transpose_wrench_into(frames[j], external_wrench[j], wrench)
            for r in range(6):
                pA[j, r] -= wrench[r]
    if added_inertia.shape[0] > 0:
        _add_world_inertias(frames, added_inertia, IA)

    # Backward recursion (eqs. 56-68).
    # per joint velocity v = v_start[j] + a: U[v] = column a of M^+ S_j, u[v], D_inv[v, :d] = row
    # a of k^-1
    nv = q.shape[0]
    U = np.empty((nv, 6))
    D_inv = np.empty((nv, 6))
    u = np.empty(nv)
    D = np.empty((6, 6))
    W = np.empty((6, 6))
    L = np.empty((6, 6))
    L_inv = np.empty((6, 6))
    Ia = np.empty((6, 6))
    pa = np.empty(6)
    Ia_parent = np.empty((6, 6))
    pa_parent = np.empty(6)
    arm = np.empty(3)
    gamma = np.empty(6)
    scratch = np.empty(6)
    if modal is not None:
        m_inv = np.zeros_like(m_A)
        L_modal = np.empty(m_A.shape[1:])
        L_inv_modal = np.empty(m_A.shape[1:])
    for j in range(nb - 1, -1, -1):
        if modal is not None:
            if modal[0][j, 0] > 0:
                _condense_modal(j, modal[0][j, 0], IA[j], pA[j], Mc[j], m_A[j], e_A[j], m_inv[j],
                                L_modal, L_inv_modal)
        if j == 0:
            break
        i = parent[j]
        d, s = joint_dof[j], v_start[j]
        if d == 0 or imposed[s]:
            # bo(j) = 1: Upsilon = M_j^+, gamma = zeta_j (eqs. 56-57)
            for r in range(6):
                gamma[r] = c[j, r]
                for k in range(d):
                    gamma[r] += S[s + k, r] * ddq_imposed[s + k]
            matvec6_into(IA[j], gamma, scratch)
            for r in range(6):
                pa[r] = pA[j, r] + scratch[r]
                for col in range(6):
                    Ia[r, col] = IA[j, r, col]
        else:
            # bo(j) = 0 (eqs. 58-61): U = M^+ A, k = A^T M^+ A, u = tau + A^T F^+
            for k in range(d):
                matvec6_into(IA[j], S[s + k], U[s + k])
            for a in range(d):
                u[s + a] = tau_imposed[s + a]
                for b in range(d):   # passive spring-damper
                    u[s + a] -= (joint_stiffness[s + a, b] * q[s + b]
                                 + joint_damping[s + a, b] * dq[s + b])
                for r in range(6):
                    u[s + a] -= S[s + a, r] * pA[j, r]
            ratio = _joint_space_inertia(S, U, s, d, D)
            if ratio > PIVOT_TOLERANCE:
                if d == 1:
                    D_inv[s, 0] = 1.0 / D[0, 0]
                else:
                    ratio = _spd_inverse(D, d, D_inv[s:s + d], L, L_inv)
            if ratio <= PIVOT_TOLERANCE:
                raise SingularInertiaError(j, ratio)
            # W = U k^-1; Upsilon = M^+ - W U^T (eqs. 59-60);
            # gamma-term: pa = p^A + Upsilon c + W u = p^A + M^+ c + W (u - U^T c) (eq. 61)
            for r in range(6):
                for b in range(d):
                    W[r, b] = 0.0
                    for a in range(d):
                        W[r, b] += U[s + a, r] * D_inv[s + a, b]
            for a in range(d):
                gamma[a] = u[s + a]
                for r in range(6):
                    gamma[a] -= U[s + a, r] * c[j, r]
            matvec6_into(IA[j], c[j], scratch)
            for r in range(6):
                pa[r] = pA[j, r] + scratch[r]
                for a in range(d):
                    pa[r] += W[r, a] * gamma[a]
                # one triangle mirrored: Ia stays exactly symmetric (docs/design.md)
                for col in range(r, 6):
                    update = 0.0
                    for a in range(d):
                        update += W[r, a] * U[s + a, col]
                    Ia[r, col] = Ia[col, r] = IA[j, r, col] - update
        # accumulate on the parent, moved from p_j to p_i (eqs. 62-66)
        for r in range(3):
            arm[r] = poses[j, r, 3] - poses[i, r, 3]
        if modal is not None:
            if modal[0][i, 0] > 0:      # the child hangs at the tip of a modal parent
                Ia_parent[:] = 0.0
                pa_parent[:] = 0.0
                shift_inertia_add_into(Ia, arm, Ia_parent)
                shift_wrench_add_into(pa, arm, pa_parent)
                _accumulate_on_tip(modal[0][i, 0], Ia_parent, pa_parent, S_tip[i], c_tip[i],
                                   IA[i], pA[i], Mc[i], m_A[i], e_A[i])
        shift_inertia_add_into(Ia, arm, IA[i])
        shift_wrench_add_into(pa, arm, pA[i])

    # Locomotion model (eq. 22): M_0^+ A_0 = F_0^+ = -pA_0, unless the base motion is imposed.
    A = np.empty((nb, 6))
    body_wrench = np.zeros((nb, 6))
    if base_imposed:
        Ad_twist_into(frames[0], base_acceleration_imposed, A[0])
        matvec6_into(IA[0], A[0], scratch)
        for r in range(6):
            scratch[r] += pA[0, r]
        Ad_transpose_wrench_into(frames[0], scratch, body_wrench[0])
    else:
        base_inverse = np.empty((6, 6))
        ratio = _spd_inverse(IA[0], 6, base_inverse, L, L_inv)
        if ratio <= PIVOT_TOLERANCE:
            raise SingularInertiaError(0, ratio)
        matvec6_into(base_inverse, pA[0], A[0])
        for r in range(6):
            A[0, r] = -A[0, r]

    # Second forward recursion (eqs. 69-73).
    ddq = ddq_imposed.copy()
    tau = tau_imposed.copy()
    body_acceleration = np.empty((nb, 6))
    A_distal = np.empty((nb, 6))
    a = np.empty(6)
    f = np.empty(6)
    for j in range(nb):
        d, s = joint_dof[j], v_start[j]
        if j > 0:
            for r in range(3):
                arm[r] = poses[j, r, 3] - poses[parent[j], r, 3]
            shift_twist_into(A_distal[parent[j]], arm, a)
            for r in range(6):
                a[r] += c[j, r]                                             # eq. 69
            if d > 0 and not imposed[s]:
                for b in range(d):                                          # eq. 71
                    scratch[b] = u[s + b]
                    for r in range(6):
                        scratch[b] -= U[s + b, r] * a[r]
                for b in range(d):
                    ddq[s + b] = 0.0
                    for k in range(d):
                        ddq[s + b] += D_inv[s + b, k] * scratch[k]
            for r in range(6):
                for k in range(d):
                    a[r] += S[s + k, r] * ddq[s + k]                        # eq. 72
                A[j, r] = a[r]
            matvec6_into(IA[j], a, f)
            for r in range(6):
                f[r] += pA[j, r]
            if d > 0 and imposed[s]:
                for k in range(d):                                          # eq. 70
                    tau[s + k] = 0.0
                    for r in range(6):
                        tau[s + k] += S[s + k, r] * f[r]
                    for b in range(d):   # the actuator supplies what the spring-damper does not
                        tau[s + k] += (joint_stiffness[s + k, b] * q[s + b]
                                       + joint_damping[s + k, b] * dq[s + b])
            Ad_transpose_wrench_into(frames[j], f, body_wrench[j])
        Ad_inv_twist_into(frames[j], A[j], body_acceleration[j])
        for r in range(6):
            A_distal[j, r] = A[j, r]
        if modal is not None:
            if modal[0][j, 0] > 0:
                _modal_accelerations(modal[0][j, 0], modal[0][j, 1], A[j], Mc[j], e_A[j],
                                     m_inv[j], S_tip[j], c_tip[j], ddq, A_distal[j])
    for j in range(nb):
        for r in range(3):
            poses[j, r, 3] += origin[r]
    return body_acceleration[0].copy(), ddq, tau, body_wrench, body_acceleration, poses


@numba.njit(cache=True, inline="always")
def _condense_modal(j, ne, IA, pA, Mc, m, e, m_inv, L, L_inv):
    """Modal condensation (eqs. 67-68) of body j: IA -= Mc^T m^-1 Mc, pA -= Mc^T m^-1 e;
    m_inv = m^-1. Every matrix is kept exactly symmetric (docs/design.md); ``L``, ``L_inv``
    are (NE, NE) scratch."""
    symmetrize(m, ne)
    ratio = _spd_inverse(m, ne, m_inv, L, L_inv)
    if ratio <= PIVOT_TOLERANCE:
        raise SingularInertiaError(j, ratio)
    W = Mc[:ne].T @ m_inv[:ne, :ne]
    reduction = W @ Mc[:ne]
    symmetrize(reduction, 6)
    IA -= reduction
    pA -= W @ e[:ne]


@numba.njit(cache=True, inline="always")
def _accumulate_on_tip(ne, Ia, pa, S_tip, c_tip, IA, pA, Mc, m, e):
    """A child hanging at the tip of a modal parent (eqs. 63-66): its articulated wrench
    ``Ia (A_parent + S_tip r_ddot + c_tip) + pa`` couples to the parent's modal rows."""
    bias = pa + Ia @ c_tip
    pA += Ia @ c_tip
    S = S_tip[:, :ne]
    Mc[:ne] += S.T @ Ia
    coupling = S.T @ Ia @ S
    symmetrize(coupling, ne)
    m[:ne, :ne] += coupling
    e[:ne] += S.T @ bias


@numba.njit(cache=True, inline="always")
def _modal_accelerations(ne, start, A, Mc, e, m_inv, S_tip, c_tip, ddq, A_distal):
    """Modal accelerations (eq. 73) and the tip acceleration children see."""
    r_ddot = -(m_inv[:ne, :ne] @ (Mc[:ne] @ A + e[:ne]))
    ddq[start:start + ne] = r_ddot
    A_distal += S_tip[:, :ne] @ r_ddot + c_tip


@numba.njit(cache=True)
def acceleration_kernel(
    parent, joint_kind, joint_placement, joint_basis, joint_offset, joint_dof, v_start,
    modal, joint_stiffness, joint_damping, body_mass, body_com, body_rotational_inertia, gravity,
    base_pose, base_twist, q, dq, imposed, ddq_imposed, tau_imposed,
    base_imposed, base_acceleration_imposed, external_wrench, added_inertia,
    added_modal_inertia,
):
    """The accelerations of :func:`mixed_dynamics_kernel` only, as one (6 + nv,) array
    ``[d eta_0/dt; ddq]``: the right-hand side an integrator needs, without boxing the other
    outputs into Python objects (about 2 us saved per call)."""
    base_acceleration, ddq, _, _, _, _ = mixed_dynamics_kernel(
        parent, joint_kind, joint_placement, joint_basis, joint_offset, joint_dof, v_start,
        modal, joint_stiffness, joint_damping, body_mass, body_com, body_rotational_inertia,
        gravity, base_pose, base_twist, q, dq, imposed, ddq_imposed, tau_imposed,
        base_imposed, base_acceleration_imposed, external_wrench, added_inertia,
        added_modal_inertia,
    )
    out = np.empty(6 + ddq.shape[0])
    out[:6] = base_acceleration
    out[6:] = ddq
    return out
