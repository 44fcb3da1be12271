"""Compiled kernels of the mixed Newton-Euler algorithm (the paper's Appendix 3) on trees of
rigid and modal bodies, as named passes over a model's :class:`~softloco.model.data.ModelData`
and a :class:`~softloco.dynamics.workspace.WorkspaceData`:

1. :func:`kinematics_pass`         eqs. 51, 52, 55 (and 18-20 at modal bodies' tips): poses,
                                   twists, motion subspaces, velocity-product accelerations;
2. :func:`body_terms_pass`         eq. 53 (eq. 17 for modal bodies): each body's inertia and
                                   bias wrench, gravity and the external loads included;
3. :func:`articulated_pass`        eqs. 56-68: articulated inertias, leaf to root, imposed
                                   joints kept, free joints condensed, modes condensed;
4. :func:`base_acceleration_pass`  eq. 22: the locomotion acceleration of the reference body;
5. :func:`acceleration_pass`       eqs. 69-73: accelerations root to leaf, computed joint
                                   accelerations and torques, interbody wrenches.

:func:`mixed_dynamics_kernel` runs them in order. When nothing is free (the base acceleration
and every joint's imposed), :func:`inverse_pass`, the recursive Newton-Euler algorithm with
each body's inertia applied in its own axes as mass, centre and 3x3 rotational inertia,
replaces passes 2-5 (:func:`dynamics_passes` chooses). The passes read and write the workspace's named
arrays only: nothing is allocated, and a pass needs only what the earlier ones wrote.

Every twist, wrench and inertia of body j is expressed with world axes about the body's own
origin p_j, with the base's translation removed (the dynamics is invariant under a
translation of the world, and quantities such as m p p^T about a distant origin lose digits).
This is the algorithm of the paper's body-frame form with ``Ad_{g_j,i}`` split into a rotation,
applied once per body, and a translation over the short arm p_j - p_i between neighbours:
``M_i^+ += Ad^T Upsilon Ad`` (eq. 62) becomes a shift of the child's quantities. Every inertia
is kept exactly symmetric (docs/design.md has the measurements).

Symbols (world axes, about the body origin p_j, unless said otherwise)
----------------------------------------------------------------------
R_j            rotation of g_j
V_j (6,)       twist, = Ad(R_j) eta_j with eta_j the body twist [v; w]
S_j (6, d)     joint motion subspace, = Ad(R_j) S_local (stored as d rows of S (nv, 6))
c_j (6,)       velocity-product acceleration nu_j of eq. 55
IA_j (6, 6)    articulated inertia M_j^+ (eqs. 56-65)
pA_j (6,)      articulated bias wrench, = -F_j^+ of the paper
f_j (6,)       wrench the parent exerts on body j through joint j (the paper's F_j)

Small products are scalar loops over preallocated arrays: a BLAS call or an allocation costs
more than the arithmetic on 6-vectors.
"""

import math

import numba

from softloco.dynamics.modal import modal_terms, modal_tip_motions_into
from softloco.errors import SingularInertiaError
from softloco.model.joints import JOINT_EXPONENTIAL, JOINT_PRISMATIC, JOINT_REVOLUTE
from softloco.spatial.action import (
    Ad_twist_into,
    ad_twist_into,
    coad_wrench_into,
    compose_into,
    matvec6_into,
    rigid_inertia_in_frame_into,
    rigid_inertia_times_into,
    rotate_inertia_into,
    shift_inertia_add_into,
    shift_twist_into,
    shift_wrench_add_into,
    symmetrize,
)
from softloco.spatial.lie import (
    exp_se3_with_into,
    exponential_coefficients,
    tangent_se3_columns_into,
    tangent_se3_rate_blocks_into,
)


@numba.njit(cache=True, inline="always")
def _copy_pose(source, out):
    for r in range(4):
        for col in range(4):
            out[r, col] = source[r, col]


@numba.njit(cache=True, inline="always")
def _rotate_twist_into(g, x, out):
    """out = Ad(R) x, R the rotation of the pose g (its translation not used): a twist or
    wrench (6,) from the axes of g into the reference axes, about the same point. Its inputs
    are read into locals first (:func:`~softloco.spatial.action.compose_into` says why)."""
    x0, x1, x2, x3, x4, x5 = x[0], x[1], x[2], x[3], x[4], x[5]
    for r in range(3):
        g0, g1, g2 = g[r, 0], g[r, 1], g[r, 2]
        out[r] = g0 * x0 + g1 * x1 + g2 * x2
        out[3 + r] = g0 * x3 + g1 * x4 + g2 * x5


@numba.njit(cache=True, inline="always")
def _unrotate_twist_into(g, x, out):
    """out = Ad(R)^-1 x = Ad(R)^T x (R as in :func:`_rotate_twist_into`)."""
    x0, x1, x2, x3, x4, x5 = x[0], x[1], x[2], x[3], x[4], x[5]
    for r in range(3):
        g0, g1, g2 = g[0, r], g[1, r], g[2, r]
        out[r] = g0 * x0 + g1 * x1 + g2 * x2
        out[3 + r] = g0 * x3 + g1 * x4 + g2 * x5


@numba.njit(cache=True, inline="always")
def _arm_into(poses, j, i, arm):
    """arm (3,) = p_j - p_i, from body i's origin to body j's."""
    for r in range(3):
        arm[r] = poses[j, r, 3] - poses[i, r, 3]


@numba.njit(cache=True, inline="always")
def _any_exponential(joint_kind):
    """True if a joint is an exponential joint (:func:`exponential_joint_motions` has work)."""
    for kind in joint_kind:
        if kind == JOINT_EXPONENTIAL:
            return True
    return False


@numba.njit(cache=True)
def exponential_joint_motions(model, ws, q, dq):
    """Relative poses ``joint_g``, body-frame motion subspaces ``joint_S`` and
    ``joint_nu = dS/dt dq`` of every exponential joint (rows of other joints untouched).

    ``g = placement @ exp((offset + B q)^)``, ``S_local = T(offset + B q) B`` and
    ``nu_local = dT/dt B dq`` (T the right tangent operator of SE(3)), T and dT/dt in 3x3
    blocks applied to B's columns (:func:`~softloco.spatial.lie.tangent_se3_columns_into`),
    every coefficient from one evaluation of the sines and cosine per joint.
    """
    joint_kind, joint_dof, v_start = model.joint_kind, model.joint_dof, model.v_start
    psi, psi_dot, exp_psi = ws.psi, ws.psi_dot, ws.exp_psi
    joint_g, joint_S, joint_nu = ws.joint_g, ws.joint_S, ws.joint_nu
    basis, offset, placement = model.joint_basis, model.joint_offset, model.joint_placement
    for j in range(1, joint_kind.shape[0]):
        if joint_kind[j] != JOINT_EXPONENTIAL:
            continue
        d, s = joint_dof[j], v_start[j]
        B = basis[j]
        for r in range(6):
            psi[r], psi_dot[r] = offset[j, r], 0.0
            for k in range(d):
                psi[r] += B[r, k] * q[s + k]
                psi_dot[r] += B[r, k] * dq[s + k]
        # one evaluation of the trigonometric coefficients serves the pose, T and dT/dt
        abc, a, b = exponential_coefficients(psi[3] * psi[3] + psi[4] * psi[4] + psi[5] * psi[5])
        exp_se3_with_into(psi, abc, exp_psi)
        compose_into(placement[j], exp_psi, joint_g[j])
        tangent_se3_columns_into(psi, a, B, d, joint_S[j])          # T(psi) B, 3x3 blocks
        tangent_se3_rate_blocks_into(psi, psi_dot, a, b, joint_nu[j])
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
        inverse = 1.0 / norm
        a0, a1, a2 = basis[3, 0] * inverse, basis[4, 0] * inverse, basis[5, 0] * inverse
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


@numba.njit(cache=True, inline="always")
def _tip_section(model, ws, j, dq):
    """Tip section of the modal body j (eqs. 18-20 with Phi_j(l_j)): its pose ``distal[j]``,
    twist ``V_distal[j]``, motion per unit modal velocity ``S_tip[j]`` and velocity-product
    acceleration ``c_tip[j]``, about p_j; where the children of j attach."""
    ne, start = model.modal_index[j, 0], model.modal_index[j, 1]
    poses, relative, scratch = ws.poses, ws.relative, ws.scratch
    distal, S_tip = ws.distal, ws.S_tip
    compose_into(poses[j], ws.tip_h[j], distal[j])
    for r in range(3):                         # the tip's pose relative to p_j, for Ad about p_j
        distal[j, r, 3] -= poses[j, r, 3]
    for r in range(6):
        relative[r] = 0.0
    for k in range(ne):
        Ad_twist_into(distal[j], ws.tip_J[j, :, k], S_tip[j, :, k])
        for r in range(6):
            relative[r] += S_tip[j, r, k] * dq[start + k]
    for r in range(6):
        ws.V_distal[j, r] = ws.V[j, r] + relative[r]
    ad_twist_into(ws.V_distal[j], relative, ws.c_tip[j])
    Ad_twist_into(distal[j], ws.tip_J_dot_dr[j], scratch)
    for r in range(3):
        distal[j, r, 3] += poses[j, r, 3]
    for r in range(6):
        ws.c_tip[j, r] += scratch[r]


@numba.njit(cache=True)
def kinematics_pass(model, ws, base_pose, base_twist, q, dq):
    """First forward recursion (eqs. 51, 52, 55): poses, twists and joint terms of every body.

    Writes ``poses`` (base-centred), ``body_pose`` (world), ``V``, ``body_twist``, ``S``, ``c``
    and, for modal bodies, their tip sections (``distal``, ``V_distal``, ``S_tip``, ``c_tip``):
    a child of a modal body is attached to its parent's tip section, which moves with the
    parent's modal coordinates.

    Parameters
    ----------
    base_pose : (4, 4)   g_0, reference body to world.
    base_twist : (6,)    eta_0, body frame [m/s; rad/s].
    q, dq : (nv,)        joint (and modal) coordinates and velocities.
    """
    parent, joint_dof, v_start, joint_kind = model.parent, model.joint_dof, model.v_start, \
        model.joint_kind
    has_modal, modal_index = model.has_modal, model.modal_index
    poses, V, S, c, distal, V_distal = ws.poses, ws.V, ws.S, ws.c, ws.distal, ws.V_distal
    relative, scratch, arm = ws.relative, ws.scratch, ws.arm
    body_twist, body_pose = ws.body_twist, ws.body_pose
    joint_g, joint_S, joint_nu = ws.joint_g, ws.joint_S, ws.joint_nu
    joint_placement, joint_basis = model.joint_placement, model.joint_basis
    if _any_exponential(joint_kind):
        exponential_joint_motions(model, ws, q, dq)
    if model.has_modal:
        modal_tip_motions_into(model.modal_index, model.modal_tip_shapes, model.modal_length,
                               q, dq, ws.tip_h, ws.tip_J, ws.tip_J_dot_dr, ws.work3)
    _copy_pose(base_pose, poses[0])
    poses[0, 0, 3] = poses[0, 1, 3] = poses[0, 2, 3] = 0.0
    _rotate_twist_into(base_pose, base_twist, V[0])
    for r in range(6):
        c[0, r] = 0.0
    for j in range(parent.shape[0]):
        if j > 0:
            i, d, s = parent[j], joint_dof[j], v_start[j]
            # every joint's motion in its rows of joint_g, joint_S, joint_nu (exponential
            # joints': from exponential_joint_motions): one array for each, where choosing
            # between a joint's rows and a scratch array cost about 10 ns per body
            if joint_kind[j] != JOINT_EXPONENTIAL:
                joint_motion_into(joint_kind[j], joint_placement[j], joint_basis[j],
                                  q[s:s + d], joint_g[j], joint_S[j], joint_nu[j])
            relative_pose, subspace, rate = joint_g[j], joint_S[j], joint_nu[j]
            modal_parent = has_modal and modal_index[i, 0] > 0
            compose_into(distal[i] if modal_parent else poses[i], relative_pose,
                         poses[j])                                                  # eq. 51
            for r in range(6):
                relative[r] = 0.0
            for k in range(d):
                _rotate_twist_into(poses[j], subspace[:, k], S[s + k])
                for r in range(6):
                    relative[r] += S[s + k, r] * dq[s + k]
            _arm_into(poses, j, i, arm)
            shift_twist_into(V_distal[i] if modal_parent else V[i], arm, V[j])
            for r in range(6):
                V[j, r] += relative[r]                                               # eq. 52
            ad_twist_into(V[j], relative, c[j])                                      # eq. 55
            if d > 0 and joint_kind[j] == JOINT_EXPONENTIAL:
                _rotate_twist_into(poses[j], rate, scratch)
                for r in range(6):
                    c[j, r] += scratch[r]
        _unrotate_twist_into(poses[j], V[j], body_twist[j])
        _copy_pose(poses[j], body_pose[j])
        for r in range(3):
            body_pose[j, r, 3] += base_pose[r, 3]
        if has_modal and modal_index[j, 0] > 0:
            _tip_section(model, ws, j, dq)


@numba.njit(cache=True, inline="always")
def _body_inertias_and_biases(model, ws):
    """Rigid bodies' inertias IA_j and bias wrenches pA_j = coad(V) M V - M [g; 0] (eq. 53,
    the sign of -F_j)."""
    IA, pA, V, momentum, gravity, poses = ws.IA, ws.pA, ws.V, ws.momentum, model.gravity, \
        ws.poses
    mass, com, rotational_inertia = model.body_mass, model.body_com, \
        model.body_rotational_inertia
    frame = ws.exp_psi
    for j in range(model.parent.shape[0]):
        _copy_pose(poses[j], frame)          # the rotation only: about p_j
        frame[0, 3] = frame[1, 3] = frame[2, 3] = 0.0
        rigid_inertia_in_frame_into(frame, mass[j], com[j], rotational_inertia[j], IA[j])
        matvec6_into(IA[j], V[j], momentum)
        coad_wrench_into(V[j], momentum, pA[j])
        for r in range(6):
            pA[j, r] = -pA[j, r] - (IA[j, r, 0] * gravity[0] + IA[j, r, 1] * gravity[1]
                                    + IA[j, r, 2] * gravity[2])
#: a joint-space inertia whose Cholesky pivot (or diagonal entry) falls below this fraction of
#: its reference is singular: what remains is round-off (docs/design.md)
PIVOT_TOLERANCE = 1e-12


@numba.njit(cache=True, inline="always")
def _spd_inverse(D, n, out, L, L_inv):
    """out[:n, :n] = D[:n, :n]^-1 for a symmetric positive definite D, by Cholesky
    (D = L L^T, D^-1 = L^-T L^-1: exactly symmetric). ``L`` and ``L_inv`` are (n, n) scratch
    (L's strict lower triangle and L^-1 are written).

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
        # L's diagonal is not needed, only its reciprocal (the diagonal of L^-1): one division
        # per column instead of one per entry (a division costs several products)
        reciprocal = 1.0 / math.sqrt(pivot)
        L_inv[k, k] = reciprocal
        for r in range(k + 1, n):
            value = D[r, k]
            for m in range(k):
                value -= L[r, m] * L[k, m]
            L[r, k] = value * reciprocal
    for col in range(n):                      # L^-1, lower triangular
        for r in range(col + 1, n):
            value = 0.0
            for m in range(col, r):
                value -= L[r, m] * L_inv[m, col]
            L_inv[r, col] = value * L_inv[r, r]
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


@numba.njit(cache=True, inline="always")
def _modal_body_terms(model, ws, q, dq, modal_force, added_modal):
    """Generalized terms of every modal body (eq. 17), world axes about p_j: overwrites IA[j]
    and pA[j] with ``Ad(R)^-T M Ad(R)^-1`` and ``-Ad(R)^-T F``, and writes the modal rows of
    its articulated quantities: ``Mc[j] = Mc Ad(R)^-1``, ``m[j]`` and ``e[j] = -(Q + modal
    force)``. ``modal_force`` (nv,) holds, at the modal coordinates, generalized forces applied
    to the modes; ``added_modal`` (nb, NE, 6 + NE) or (0, 0, 0), the added inertia
    ``[Mc_a, m_a]`` on the modes (floating frame), adds to Mc and m."""
    modal_index, gravity, gravity_body = model.modal_index, model.gravity, ws.arm
    for j in range(modal_index.shape[0]):
        ne, start, first, count = modal_index[j, 0], modal_index[j, 1], modal_index[j, 2], \
            modal_index[j, 3]
        if ne == 0:
            continue
        R = ws.poses[j]
        for a in range(3):
            gravity_body[a] = R[0, a] * gravity[0] + R[1, a] * gravity[1] + R[2, a] * gravity[2]
        M, Mc, m, F, Q = modal_terms(
            model.modal_point_scalars[first:first + count],
            model.modal_point_inertia[first:first + count],
            model.modal_point_shapes[first:first + count], ne, model.modal_stiffness[j],
            model.modal_damping[j], q[start:start + ne], dq[start:start + ne], ws.body_twist[j],
            gravity_body,
        )
        if added_modal.shape[0] > 0:
            Mc += added_modal[j, :ne, :6]
            m += added_modal[j, :ne, 6:6 + ne]
        rotate_inertia_into(R, M, ws.IA[j])
        _rotate_twist_into(R, F, ws.pA[j])
        for k in range(ne):
            _rotate_twist_into(R, Mc[k], ws.Mc[j, k])
            ws.e[j, k] = -(Q[k] + modal_force[start + k])
            for b in range(ne):
                ws.m[j, k, b] = m[k, b]
        for r in range(6):
            ws.pA[j, r] = -ws.pA[j, r]


@numba.njit(cache=True)
def body_terms_pass(model, ws, q, dq, tau_imposed, external_wrench, added_inertia,
                    added_modal_inertia):
    """Each body's inertia ``IA[j]`` and bias wrench ``pA[j]`` (eq. 53; eq. 17 for modal
    bodies, with their modal rows), gravity, the external wrenches and the added inertias
    included. Needs :func:`kinematics_pass`. Arguments as in :func:`mixed_dynamics_kernel`."""
    _body_inertias_and_biases(model, ws)
    if model.has_modal:
        _modal_body_terms(model, ws, q, dq, tau_imposed, added_modal_inertia)
    poses, IA, pA, wrench, added = ws.poses, ws.IA, ws.pA, ws.wrench, ws.added
    if external_wrench.shape[0] > 0:
        for j in range(model.parent.shape[0]):
            _rotate_twist_into(poses[j], external_wrench[j], wrench)
            for r in range(6):
                pA[j, r] -= wrench[r]
    if added_inertia.shape[0] > 0:
        for j in range(model.parent.shape[0]):
            rotate_inertia_into(poses[j], added_inertia[j], added)
            for r in range(6):
                for col in range(6):
                    IA[j, r, col] += added[r, col]


@numba.njit(cache=True, inline="always")
def _free_single_dof(K, C, IA, pA, S, U, u, D_inv, c, Ia, pa, j, s, q, dq, tau_imposed):
    """Eqs. 58-61 for a free one-DoF joint (revolute, prismatic): with ``U = M^+ S`` (6,) and
    the scalar ``k = S . U``, ``Upsilon = M^+ - U U^T / k`` into ``Ia`` and
    ``pa = pA + M^+ c + U (u - U . c) / k``, ``u = tau - K q - C dq - S . pA``; one sweep over
    M^+ gives both ``M^+ S`` and ``M^+ c``. The general form is in :func:`articulated_pass`."""
    k = 0.0
    magnitude = 0.0
    u_s = tau_imposed[s] - K[s, 0] * q[s] - C[s, 0] * dq[s]
    U_c = 0.0
    s0, s1, s2, s3, s4, s5 = S[s, 0], S[s, 1], S[s, 2], S[s, 3], S[s, 4], S[s, 5]
    c0, c1, c2, c3, c4, c5 = c[j, 0], c[j, 1], c[j, 2], c[j, 3], c[j, 4], c[j, 5]
    for r in range(6):         # S and c in locals: not reloaded after each store to U and pa
        m0, m1, m2, m3, m4, m5 = IA[j, r, 0], IA[j, r, 1], IA[j, r, 2], IA[j, r, 3], \
            IA[j, r, 4], IA[j, r, 5]
        value = m0 * s0 + m1 * s1 + m2 * s2 + m3 * s3 + m4 * s4 + m5 * s5
        bias = m0 * c0 + m1 * c1 + m2 * c2 + m3 * c3 + m4 * c4 + m5 * c5
        U[s, r] = value
        pa[r] = pA[j, r] + bias
        k += S[s, r] * value
        magnitude += abs(S[s, r] * value)
        u_s -= S[s, r] * pA[j, r]
        U_c += value * c[j, r]
    u[s] = u_s
    ratio = 1.0                      # NaN: left to propagate (a run reports the divergence)
    if magnitude > 0.0:
        ratio = k / magnitude
    elif magnitude == 0.0:
        ratio = 0.0
    if ratio <= PIVOT_TOLERANCE:     # as :func:`_joint_space_inertia` judges it
        raise SingularInertiaError(j, ratio)
    D_inv[s, 0] = 1.0 / k
    gain = (u_s - U_c) / k
    for r in range(6):
        pa[r] += U[s, r] * gain
        scaled = U[s, r] / k
        for col in range(r, 6):     # one triangle mirrored: exactly symmetric
            Ia[r, col] = Ia[col, r] = IA[j, r, col] - scaled * U[s, col]


@numba.njit(cache=True, inline="always")
def _free_three_dof(K, C, IA, pA, S, U, u, D_inv, c, Ia, pa, j, s, q, dq, tau_imposed):
    """Eqs. 58-61 for a free three-DoF joint (spherical, 3-D beam strain joints) in scalars:
    ``U = M^+ S`` (three rows) and ``M^+ c`` from one sweep over M^+, the joint-space inertia
    ``k = S^T U`` (3x3, six entries), its inverse by an unrolled Cholesky factorisation
    (exactly symmetric, the pivots judged as :func:`_joint_space_inertia` and
    :func:`_spd_inverse` judge them), then ``Upsilon = M^+ - W U^T`` into ``Ia`` and
    ``pa = pA + M^+ c + W (u - U^T c)`` with ``W = U k^-1``. The general form is in
    :func:`articulated_pass`."""
    s1, s2 = s + 1, s + 2
    for r in range(6):
        u0, u1, u2, bias = 0.0, 0.0, 0.0, 0.0
        for col in range(6):
            inertia = IA[j, r, col]
            u0 += inertia * S[s, col]
            u1 += inertia * S[s1, col]
            u2 += inertia * S[s2, col]
            bias += inertia * c[j, col]
        U[s, r], U[s1, r], U[s2, r] = u0, u1, u2
        pa[r] = pA[j, r] + bias
    k00, k01, k02, k11, k12, k22 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    m0, m1, m2 = 0.0, 0.0, 0.0
    g0, g1, g2 = tau_imposed[s], tau_imposed[s1], tau_imposed[s2]
    for b in range(3):      # passive spring-damper
        g0 -= K[s, b] * q[s + b] + C[s, b] * dq[s + b]
        g1 -= K[s1, b] * q[s + b] + C[s1, b] * dq[s + b]
        g2 -= K[s2, b] * q[s + b] + C[s2, b] * dq[s + b]
    for r in range(6):
        a0, a1, a2 = S[s, r], S[s1, r], S[s2, r]
        b0, b1, b2 = U[s, r], U[s1, r], U[s2, r]
        k00 += a0 * b0
        k01 += a0 * b1
        k02 += a0 * b2
        k11 += a1 * b1
        k12 += a1 * b2
        k22 += a2 * b2
        m0 += abs(a0 * b0)
        m1 += abs(a1 * b1)
        m2 += abs(a2 * b2)
        g0 -= a0 * pA[j, r]
        g1 -= a1 * pA[j, r]
        g2 -= a2 * pA[j, r]
    u[s], u[s1], u[s2] = g0, g1, g2
    ratio = 1.0                 # NaN: left to propagate (a run reports the divergence)
    for diagonal, magnitude in ((k00, m0), (k11, m1), (k22, m2)):
        if magnitude > 0.0:
            ratio = min(ratio, diagonal / magnitude)
        elif magnitude == 0.0:
            ratio = 0.0
    # Cholesky k = L L^T with the reciprocals i_aa = 1 / l_aa (three divisions, no other: a
    # division costs several products), each pivot judged against its diagonal entry by a
    # product and divided only to report a singular one
    l10 = l20 = l21 = i00 = i11 = i22 = math.nan
    if ratio > PIVOT_TOLERANCE:
        i00 = 1.0 / math.sqrt(k00)
        l10, l20 = k01 * i00, k02 * i00
        pivot = k11 - l10 * l10
        if pivot <= PIVOT_TOLERANCE * k11:
            ratio = pivot / k11
        else:
            i11 = 1.0 / math.sqrt(pivot)
            l21 = (k12 - l20 * l10) * i11
            pivot = k22 - l20 * l20 - l21 * l21
            if pivot <= PIVOT_TOLERANCE * k22:
                ratio = pivot / k22
            else:
                i22 = 1.0 / math.sqrt(pivot)
    if ratio <= PIVOT_TOLERANCE:
        raise SingularInertiaError(j, ratio)
    i10 = -l10 * i00 * i11                                              # L^-1
    i21 = -l21 * i11 * i22
    i20 = -(l20 * i00 + l21 * i10) * i22
    e00, e01, e02 = i00 * i00 + i10 * i10 + i20 * i20, i10 * i11 + i20 * i21, i20 * i22
    e11, e12, e22 = i11 * i11 + i21 * i21, i21 * i22, i22 * i22         # k^-1 = L^-T L^-1
    D_inv[s, 0], D_inv[s, 1], D_inv[s, 2] = e00, e01, e02
    D_inv[s1, 0], D_inv[s1, 1], D_inv[s1, 2] = e01, e11, e12
    D_inv[s2, 0], D_inv[s2, 1], D_inv[s2, 2] = e02, e12, e22
    for r in range(6):
        g0 -= U[s, r] * c[j, r]
        g1 -= U[s1, r] * c[j, r]
        g2 -= U[s2, r] * c[j, r]
    for r in range(6):
        b0, b1, b2 = U[s, r], U[s1, r], U[s2, r]
        w0 = b0 * e00 + b1 * e01 + b2 * e02
        w1 = b0 * e01 + b1 * e11 + b2 * e12
        w2 = b0 * e02 + b1 * e12 + b2 * e22
        pa[r] += w0 * g0 + w1 * g1 + w2 * g2
        for col in range(r, 6):     # one triangle mirrored: exactly symmetric
            Ia[r, col] = Ia[col, r] = IA[j, r, col] - (w0 * U[s, col] + w1 * U[s1, col]
                                                       + w2 * U[s2, col])


@numba.njit(cache=True)
def articulated_pass(model, ws, q, dq, imposed, ddq_imposed, tau_imposed):
    """Backward recursion (eqs. 56-68), leaf to root: articulated inertias ``IA`` and bias
    wrenches ``pA``, the free joints' ``U``, ``D_inv``, ``u``, the modal bodies condensed
    (``m_inv``). Needs :func:`body_terms_pass`.

    One loop over locals bound once: reading a field of a Numba structure costs reference
    counts, and per body and per field they add up to more than the arithmetic.
    """
    parent, joint_dof, v_start = model.parent, model.joint_dof, model.v_start
    has_modal, modal_index = model.has_modal, model.modal_index
    K, C = model.joint_stiffness, model.joint_damping
    poses, arm, Ia, pa, IA, pA, S, c = ws.poses, ws.arm, ws.Ia, ws.pa, ws.IA, ws.pA, ws.S, ws.c
    U, u, D, D_inv, W, gamma, scratch = ws.U, ws.u, ws.D, ws.D_inv, ws.W, ws.gamma, ws.scratch
    L, L_inv = ws.L, ws.L_inv
    for j in range(parent.shape[0] - 1, -1, -1):
        if has_modal and modal_index[j, 0] > 0:
            _condense_modal(ws, j, modal_index[j, 0])
        if j == 0:
            break
        i, d, s = parent[j], joint_dof[j], v_start[j]
        if d == 1 and not imposed[s]:
            _free_single_dof(K, C, IA, pA, S, U, u, D_inv, c, Ia, pa, j, s, q, dq, tau_imposed)
        elif d == 3 and not imposed[s]:
            _free_three_dof(K, C, IA, pA, S, U, u, D_inv, c, Ia, pa, j, s, q, dq, tau_imposed)
        elif d == 0 or imposed[s]:
            # bo(j) = 1 (eqs. 56-57): Upsilon = M_j^+, pa = pA + M^+ zeta_j, zeta = c + S ddq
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
            # bo(j) = 0, d > 1 (eqs. 58-61): U = M^+ S, k = S^T M^+ S,
            # u = tau - K q - C dq - S^T pA
            for k in range(d):
                matvec6_into(IA[j], S[s + k], U[s + k])
            for a in range(d):
                u[s + a] = tau_imposed[s + a]
                for b in range(d):   # passive spring-damper
                    u[s + a] -= K[s + a, b] * q[s + b] + C[s + a, b] * dq[s + b]
                for r in range(6):
                    u[s + a] -= S[s + a, r] * pA[j, r]
            ratio = _joint_space_inertia(S, U, s, d, D)
            if ratio > PIVOT_TOLERANCE:
                ratio = _spd_inverse(D, d, D_inv[s:s + d], L, L_inv)
            if ratio <= PIVOT_TOLERANCE:
                raise SingularInertiaError(j, ratio)
            # W = U k^-1; Upsilon = M^+ - W U^T (eqs. 59-60);
            # pa = p^A + Upsilon c + W u = p^A + M^+ c + W (u - U^T c) (eq. 61)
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
        _arm_into(poses, j, i, arm)
        if has_modal and modal_index[i, 0] > 0:
            _accumulate_on_tip(ws, i, modal_index[i, 0])   # a child of a modal parent
        shift_inertia_add_into(Ia, arm, IA[i])
        shift_wrench_add_into(pa, arm, pA[i])


@numba.njit(cache=True)
def base_acceleration_pass(ws, base_imposed, base_acceleration_imposed):
    """Locomotion model (eq. 22): ``M_0^+ A_0 = F_0^+ = -pA_0`` gives the base acceleration
    ``A[0]``, unless it is imposed (``base_imposed``: a moving clamp; then ``body_wrench[0]``
    is the wrench that drives it). Needs :func:`articulated_pass`."""
    A, scratch, R = ws.A, ws.scratch, ws.poses[0]
    if base_imposed:
        _rotate_twist_into(R, base_acceleration_imposed, A[0])
        matvec6_into(ws.IA[0], A[0], scratch)
        for r in range(6):
            scratch[r] += ws.pA[0, r]
        _unrotate_twist_into(R, scratch, ws.body_wrench[0])
    else:
        ratio = _spd_inverse(ws.IA[0], 6, ws.base_inverse, ws.L, ws.L_inv)
        if ratio <= PIVOT_TOLERANCE:
            raise SingularInertiaError(0, ratio)
        matvec6_into(ws.base_inverse, ws.pA[0], A[0])
        for r in range(6):
            A[0, r] = -A[0, r]
            ws.body_wrench[0, r] = 0.0


@numba.njit(cache=True, inline="always")
def _imposed_torques(S, K, C, q, dq, f, s, d, tau):
    """Eq. 70: the torques ``tau[s:s+d] = S^T f + K q + C dq`` of a joint whose motion is
    imposed, ``f`` (6,) the wrench its body transmits (world axes, about its origin); the
    actuator supplies what the spring-damper does not."""
    for k in range(d):
        tau[s + k] = 0.0
        for r in range(6):
            tau[s + k] += S[s + k, r] * f[r]
        for b in range(d):
            tau[s + k] += K[s + k, b] * q[s + b] + C[s + k, b] * dq[s + b]


@numba.njit(cache=True)
def acceleration_pass(model, ws, q, dq, imposed, ddq_imposed, tau_imposed, full_outputs):
    """Second forward recursion (eqs. 69-73), root to leaf: body accelerations ``A``, the free
    joints' accelerations into ``ddq`` (eq. 71), the imposed joints' torques into ``tau``
    (eq. 70), the modal accelerations (eq. 73); with ``full_outputs``, also ``body_wrench`` and
    ``body_acceleration`` (body frames). Needs :func:`base_acceleration_pass`."""
    parent, joint_dof, v_start = model.parent, model.joint_dof, model.v_start
    has_modal, modal_index = model.has_modal, model.modal_index
    K, C = model.joint_stiffness, model.joint_damping
    A, a, f, scratch, arm, ddq, tau = ws.A, ws.a, ws.f, ws.scratch, ws.arm, ws.ddq, ws.tau
    poses, A_distal, c, u, U, D_inv, S = ws.poses, ws.A_distal, ws.c, ws.u, ws.U, ws.D_inv, ws.S
    IA, pA, body_wrench, body_acceleration = ws.IA, ws.pA, ws.body_wrench, ws.body_acceleration
    for k in range(ddq.shape[0]):
        ddq[k] = ddq_imposed[k]
        tau[k] = tau_imposed[k]
    for j in range(parent.shape[0]):
        d, s = joint_dof[j], v_start[j]
        if j > 0:
            _arm_into(poses, j, parent[j], arm)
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
            imposed_torque = d > 0 and imposed[s]
            if imposed_torque or full_outputs:
                matvec6_into(IA[j], a, f)
                for r in range(6):
                    f[r] += pA[j, r]
            if imposed_torque:
                _imposed_torques(S, K, C, q, dq, f, s, d, tau)
            if full_outputs:
                _unrotate_twist_into(poses[j], f, body_wrench[j])
        if full_outputs or j == 0:
            _unrotate_twist_into(poses[j], A[j], body_acceleration[j])
        for r in range(6):
            A_distal[j, r] = A[j, r]
        if has_modal and modal_index[j, 0] > 0:
            _modal_accelerations(ws, j, modal_index[j, 0], modal_index[j, 1])
    for r in range(6):
        ws.base_acceleration[r] = body_acceleration[0, r]


@numba.njit(cache=True, inline="always")
def nothing_free(model, imposed, base_imposed):
    """True when the base acceleration and every coordinate's are imposed (no modal body:
    modal coordinates are always free): the inverse dynamics of :func:`inverse_pass`."""
    if not base_imposed or model.has_modal:
        return False
    for k in range(imposed.shape[0]):
        if not imposed[k]:
            return False
    return True


@numba.njit(cache=True, inline="always")
def _rigid_body_wrench(model, ws, j, external_wrench, added_inertia, out):
    """Body j's own wrench ``f_j = M_j A_j + pA_j`` (eq. 53 with the external and added loads
    of :func:`body_terms_pass`, rigid bodies), computed in the body's axes with the compact
    inertia (:func:`~softloco.spatial.action.rigid_inertia_times_into`: the (6, 6) inertia is
    neither rotated to world axes nor formed) and written in world axes about p_j into ``out``
    (6,): with ``a = R^T A_j``, ``eta`` the body twist and ``g_b = R^T g``,
    ``f = M (a - [g_b; 0]) + eta x* M eta - F_ext + M_added a``."""
    R, accel, momentum, bias, wrench = ws.poses[j], ws.a, ws.momentum, ws.scratch, ws.wrench
    mass, com, J, gravity = model.body_mass[j], model.body_com[j], \
        model.body_rotational_inertia[j], model.gravity
    eta = ws.body_twist[j]
    _unrotate_twist_into(R, ws.A[j], accel)
    rigid_inertia_times_into(mass, com, J, accel, wrench)
    rigid_inertia_times_into(mass, com, J, eta, momentum)
    coad_wrench_into(eta, momentum, bias)                  # -(eta x* M eta)
    for r in range(3):
        weight = mass * (R[0, r] * gravity[0] + R[1, r] * gravity[1] + R[2, r] * gravity[2])
        wrench[r] -= bias[r] + weight
        momentum[r] = weight                               # m g_b, for its moment c x m g_b
    wrench[3] -= bias[3] + com[1] * momentum[2] - com[2] * momentum[1]
    wrench[4] -= bias[4] + com[2] * momentum[0] - com[0] * momentum[2]
    wrench[5] -= bias[5] + com[0] * momentum[1] - com[1] * momentum[0]
    if external_wrench.shape[0] > 0:
        for r in range(6):
            wrench[r] -= external_wrench[j, r]
    if added_inertia.shape[0] > 0:
        for r in range(6):
            for col in range(6):
                wrench[r] += added_inertia[j, r, col] * accel[col]
    _rotate_twist_into(R, wrench, out)


@numba.njit(cache=True)
def inverse_pass(model, ws, q, dq, ddq_imposed, base_acceleration_imposed, external_wrench,
                 added_inertia, full_outputs):
    """Recursive Newton-Euler inverse dynamics when nothing is free (:func:`nothing_free`), in
    place of passes 2-5: no articulated inertia is needed. Root to leaf, the accelerations
    (eqs. 69, 72 with every ``ddq`` imposed, ``A_0`` the imposed base acceleration) and each
    body's own wrench ``f_j = M_j A_j + pA_j`` (eq. 53, :func:`_rigid_body_wrench`), into
    ``pA``; leaf to root, the children's wrenches moved to their parent's origin and added (the
    backward Newton-Euler recursion of the inverse model, what eqs. 56-62 reduce to when every
    ``bo(j) = 1``), the torques ``tau_j = S_j^T f_j + K q + C dq`` (eq. 70). Outputs as
    :func:`acceleration_pass` writes them, ``body_wrench[0]`` the wrench that drives the base
    as :func:`base_acceleration_pass` writes it. Needs :func:`kinematics_pass`; arguments as in
    :func:`mixed_dynamics_kernel`."""
    parent, joint_dof, v_start = model.parent, model.joint_dof, model.v_start
    K, C = model.joint_stiffness, model.joint_damping
    poses, c, S, pA, A = ws.poses, ws.c, ws.S, ws.pA, ws.A
    a, arm, ddq, tau = ws.a, ws.arm, ws.ddq, ws.tau
    body_wrench, body_acceleration = ws.body_wrench, ws.body_acceleration
    for k in range(ddq.shape[0]):
        ddq[k] = ddq_imposed[k]
    _rotate_twist_into(poses[0], base_acceleration_imposed, A[0])
    for j in range(parent.shape[0]):
        if j > 0:
            d, s = joint_dof[j], v_start[j]
            _arm_into(poses, j, parent[j], arm)
            shift_twist_into(A[parent[j]], arm, a)
            for r in range(6):
                value = a[r] + c[j, r]                                      # eq. 69
                for k in range(d):
                    value += S[s + k, r] * ddq[s + k]                        # eq. 72
                A[j, r] = value
        _rigid_body_wrench(model, ws, j, external_wrench, added_inertia, pA[j])   # eq. 53
        if full_outputs and j > 0:
            for r in range(6):      # a = R^T A_j, from _rigid_body_wrench
                body_acceleration[j, r] = a[r]
    for j in range(parent.shape[0] - 1, 0, -1):
        _imposed_torques(S, K, C, q, dq, pA[j], v_start[j], joint_dof[j], tau)
        if full_outputs:
            _unrotate_twist_into(poses[j], pA[j], body_wrench[j])
        _arm_into(poses, j, parent[j], arm)
        shift_wrench_add_into(pA[j], arm, pA[parent[j]])
    _unrotate_twist_into(poses[0], pA[0], body_wrench[0])
    for r in range(6):      # the imposed values, not their round trip to world axes
        body_acceleration[0, r] = ws.base_acceleration[r] = base_acceleration_imposed[r]


@numba.njit(cache=True)
def dynamics_passes(model, ws, q, dq, imposed, ddq_imposed, tau_imposed, base_imposed,
                    base_acceleration_imposed, external_wrench, added_inertia,
                    added_modal_inertia, full_outputs):
    """Passes 2-5 of the mixed algorithm, after :func:`kinematics_pass` (the step loop runs the
    loads in between, on the poses and twists it wrote); when nothing is free
    (:func:`nothing_free`), :func:`inverse_pass` in their place. Arguments as in
    :func:`mixed_dynamics_kernel`."""
    if nothing_free(model, imposed, base_imposed):
        inverse_pass(model, ws, q, dq, ddq_imposed, base_acceleration_imposed, external_wrench,
                     added_inertia, full_outputs)
        return
    body_terms_pass(model, ws, q, dq, tau_imposed, external_wrench, added_inertia,
                    added_modal_inertia)
    articulated_pass(model, ws, q, dq, imposed, ddq_imposed, tau_imposed)
    base_acceleration_pass(ws, base_imposed, base_acceleration_imposed)
    acceleration_pass(model, ws, q, dq, imposed, ddq_imposed, tau_imposed, full_outputs)


@numba.njit(cache=True)
def mixed_dynamics_kernel(model, ws, base_pose, base_twist, q, dq, imposed, ddq_imposed,
                          tau_imposed, base_imposed, base_acceleration_imposed, external_wrench,
                          added_inertia, added_modal_inertia, full_outputs):
    """Mixed forward/inverse dynamics of a free-floating tree of rigid and modal bodies
    (Appendix 3): the five passes in order, outputs into the workspace ``ws``
    (``base_acceleration``, ``ddq``, ``tau``, ``body_wrench``, ``body_acceleration``,
    ``body_pose``).

    Joints may carry a passive spring-damper: ``model.joint_stiffness`` and ``joint_damping``
    (nv, 6) hold, row ``v_start[j] + a``, row a of the joint's (d, d) matrices K_j and C_j; the
    passive generalised force ``-K_j q_j - C_j dq_j`` (strain joints: the beam's rheology,
    eq. 39) acts in addition to the actuation torques, which are what ``tau_imposed`` and
    ``tau`` hold. Modal bodies (body j has ``modal_index[j, 0]`` modes with coordinates from
    ``modal_index[j, 1]`` in q) are condensed in the backward recursion (eqs. 63-68) and give
    their modal accelerations in the second forward one (eq. 73); their children hang at their
    tip section.

    Parameters
    ----------
    model : ModelData          :attr:`softloco.model.Model.data`.
    ws : WorkspaceData         :attr:`softloco.dynamics.workspace.Workspace.data` (written).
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
    full_outputs : bool        False: only the accelerations and torques (what an integrator
                               needs); True: also ``body_wrench`` and ``body_acceleration``.
    """
    kinematics_pass(model, ws, base_pose, base_twist, q, dq)
    dynamics_passes(model, ws, q, dq, imposed, ddq_imposed, tau_imposed, base_imposed,
                    base_acceleration_imposed, external_wrench, added_inertia,
                    added_modal_inertia, full_outputs)


@numba.njit(cache=True, inline="always")
def _condense_modal(ws, j, ne):
    """Modal condensation (eqs. 67-68) of body j: ``m_inv = m^-1``, ``IA -= Mc^T m^-1 Mc``,
    ``pA -= Mc^T m^-1 e``. Every matrix is kept exactly symmetric (docs/design.md). Scalar
    loops over the workspace: no temporary array in the recursion's loop."""
    m, m_inv, Mc, e, IA, pA, W = ws.m, ws.m_inv, ws.Mc, ws.e, ws.IA, ws.pA, ws.modal_W
    symmetrize(m[j], ne)
    ratio = _spd_inverse(m[j], ne, m_inv[j], ws.L_modal, ws.L_inv_modal)
    if ratio <= PIVOT_TOLERANCE:
        raise SingularInertiaError(j, ratio)
    for r in range(6):                       # W = Mc^T m^-1 (6, ne)
        for b in range(ne):
            total = 0.0
            for a in range(ne):
                total += Mc[j, a, r] * m_inv[j, a, b]
            W[r, b] = total
    for r in range(6):
        total = 0.0
        for b in range(ne):
            total += W[r, b] * e[j, b]
        pA[j, r] -= total
        for col in range(r, 6):              # one triangle mirrored
            total = 0.0
            for b in range(ne):
                total += W[r, b] * Mc[j, b, col]
            IA[j, r, col] -= total
            if col != r:
                IA[j, col, r] -= total


@numba.njit(cache=True, inline="always")
def _accumulate_on_tip(ws, i, ne):
    """A child hanging at the tip of the modal parent i (eqs. 63-66): its articulated inertia
    and bias (``Ia``, ``pa``, moved to p_i) act through the tip's motion
    ``A_i + S_tip r_ddot + c_tip``: ``pA_i += Ia c_tip``, ``Mc_i += S_tip^T Ia``,
    ``m_i += S_tip^T Ia S_tip`` and ``e_i += S_tip^T (pa + Ia c_tip)``."""
    Ia, pa, S, c_tip, IaS = ws.Ia_parent, ws.pa_parent, ws.S_tip, ws.c_tip, ws.modal_W
    for r in range(6):
        pa[r] = 0.0
        for col in range(6):
            Ia[r, col] = 0.0
    shift_inertia_add_into(ws.Ia, ws.arm, Ia)
    shift_wrench_add_into(ws.pa, ws.arm, pa)
    for r in range(6):
        total = 0.0
        for col in range(6):
            total += Ia[r, col] * c_tip[i, col]
        ws.pA[i, r] += total
        pa[r] += total                       # the bias pa + Ia c_tip
        for b in range(ne):
            value = 0.0
            for col in range(6):
                value += Ia[r, col] * S[i, col, b]
            IaS[r, b] = value                # Ia S_tip (6, ne)
    for a in range(ne):
        total = 0.0
        for r in range(6):
            total += S[i, r, a] * pa[r]
        ws.e[i, a] += total
        for col in range(6):
            total = 0.0
            for r in range(6):
                total += S[i, r, a] * Ia[r, col]
            ws.Mc[i, a, col] += total
        for b in range(a, ne):               # one triangle mirrored
            total = 0.0
            for r in range(6):
                total += S[i, r, a] * IaS[r, b]
            ws.m[i, a, b] += total
            if b != a:
                ws.m[i, b, a] += total


@numba.njit(cache=True, inline="always")
def _modal_accelerations(ws, j, ne, start):
    """Modal accelerations (eq. 73), ``r_ddot = -m^-1 (Mc A_j + e)``, into ``ddq``, and the
    tip acceleration children see, ``A_distal = A_j + S_tip r_ddot + c_tip``."""
    rate, r_ddot = ws.modal_vector[0], ws.modal_vector[1]
    for a in range(ne):
        total = ws.e[j, a]
        for r in range(6):
            total += ws.Mc[j, a, r] * ws.A[j, r]
        rate[a] = total
    for a in range(ne):
        total = 0.0
        for b in range(ne):
            total -= ws.m_inv[j, a, b] * rate[b]
        r_ddot[a] = total
        ws.ddq[start + a] = total
    for r in range(6):
        total = ws.c_tip[j, r]
        for a in range(ne):
            total += ws.S_tip[j, r, a] * r_ddot[a]
        ws.A_distal[j, r] += total
