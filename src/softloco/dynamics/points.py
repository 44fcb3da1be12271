"""The two compiled stages around the loads: point kinematics and projection onto the bodies.

Every material point i (:mod:`softloco.model.points`) sits on body ``b = body[i]`` at the pose
``h_i`` in the body frame: constant (``placement[i]``) on rigid bodies and beam segments, the
moving section ``h(X, r)`` of :func:`softloco.dynamics.modal.section_motion` on a modal body.
With ``A_i = Ad(h_i)^-1``, the point's twist and acceleration in its own frame are

    eta_i = A_i eta_b + J_i dr,        eta_dot_i = A_i eta_dot_b + J_i d2r/dt2 + c_i,

``J_i`` (6, ne) and the velocity part ``c_i = dJ/dt dr - ad(J dr) A eta_b`` being zero for
points fixed on a body (the paper's eqs. 15-17 for the modal sections). :func:`point_kinematics`
computes these once per evaluation for all loads.

A load gives, at every point, a wrench density ``F_i`` (point frame, about the point) and an
added inertia density ``M_i`` (the load ``-M_i eta_dot_i``). :func:`project_point_loads`
integrates them with the weights ``w_i`` onto the bodies (the principle of virtual power, the
paper's eq. 50 for the modes):

    wrench_b   += w A^T (F - M c)          added_b += w A^T M A          (body frame)
    Q          += w J^T (F - M c)          modal_b += w [J^T M A, J^T M J]

the modal blocks entering the modal body's generalized inertia exactly as its own section
inertias do (eq. 17).
"""

from typing import NamedTuple

import numba
import numpy as np

from softloco.dynamics.modal import section_motion_into, section_twist_into
from softloco.spatial.action import (
    Ad_inv_transpose_wrench_into,
    compose_into,
    inertia_in_frame_into,
)


class PointMotion(NamedTuple):
    """Kinematics of the np material points of a model (one evaluation).

    pose : (np, 4, 4)       point frame to world.
    local : (np, 4, 4)      point frame in its body's frame (h_i).
    twist : (np, 6)         eta_i, point frame, ``[m/s; rad/s]``.
    bias : (np, 6)          c_i, velocity part of the acceleration, point frame (zero on rigid
                            bodies and beam segments).
    jacobian : (np, 6, NE)  J_i, point twist per unit modal velocity (modal points; zeros else).
    shares : (np,) int64    1 where point i sits on the body of point i - 1 with the same
                            rotation in its frame (``local[i, :3, :3] == local[i - 1, :3, :3]``,
                            as the 6 Gauss points of a beam segment or the sections of a rigid
                            elongated body): fixed on that body, point i has the rotation and
                            angular velocity of point i - 1 (constant, set with ``local``).
    """

    pose: np.ndarray
    local: np.ndarray
    twist: np.ndarray
    bias: np.ndarray
    jacobian: np.ndarray
    shares: np.ndarray


def new_point_motion(table):
    """A :class:`PointMotion` sized for the :class:`~softloco.model.points.PointTable`, its
    ``local`` poses those of the points at rest (constant for points fixed on a body)."""
    n, NE = table.body.shape[0], table.shapes.shape[3]
    local = table.placement.copy()
    shares = np.zeros(n, dtype=np.int64)
    if n > 1:
        same_rotation = np.all(local[1:, :3, :3] == local[:-1, :3, :3], axis=(1, 2))
        shares[1:] = (table.body[1:] == table.body[:-1]) & same_rotation
    return PointMotion(np.zeros((n, 4, 4)), local, np.zeros((n, 6)), np.zeros((n, 6)),
                       np.zeros((n, 6, NE)), shares)


@numba.njit(cache=True, inline="always")
def _fixed_point_into(i, b, shares, local, body_poses, body_twists, pose, twist):
    """Pose ``pose[i] = g_b h_i`` and twist ``twist[i] = Ad(h_i)^-1 eta_b`` = (R^T (v - p x w),
    R^T w) of point i fixed on body b, ``h_i = local[i]`` = (R, p): whole arrays and indices,
    numbers inside (a per-point view costs a reference count in the loop). Where ``shares[i]``
    (:class:`PointMotion`), the rotation of ``pose[i]`` and R^T w are copied from point i - 1,
    which computed them from the same numbers in the same order."""
    v0, v1, v2 = body_twists[b, 0], body_twists[b, 1], body_twists[b, 2]
    w0, w1, w2 = body_twists[b, 3], body_twists[b, 4], body_twists[b, 5]
    p0, p1, p2 = local[i, 0, 3], local[i, 1, 3], local[i, 2, 3]
    v0, v1, v2 = v0 - (p1 * w2 - p2 * w1), v1 - (p2 * w0 - p0 * w2), v2 - (p0 * w1 - p1 * w0)
    shared = shares[i] != 0
    for r in range(3):
        twist[i, r] = local[i, 0, r] * v0 + local[i, 1, r] * v1 + local[i, 2, r] * v2
        pose[i, r, 3] = (body_poses[b, r, 0] * p0 + body_poses[b, r, 1] * p1
                         + body_poses[b, r, 2] * p2) + body_poses[b, r, 3]
        pose[i, 3, r] = 0.0
        if shared:
            twist[i, 3 + r] = twist[i - 1, 3 + r]
            for col in range(3):
                pose[i, r, col] = pose[i - 1, r, col]
            continue
        twist[i, 3 + r] = local[i, 0, r] * w0 + local[i, 1, r] * w1 + local[i, 2, r] * w2
        for col in range(3):
            pose[i, r, col] = (body_poses[b, r, 0] * local[i, 0, col]
                               + body_poses[b, r, 1] * local[i, 1, col]
                               + body_poses[b, r, 2] * local[i, 2, col])
    pose[i, 3, 3] = 1.0


@numba.njit(cache=True)
def point_kinematics(table, modal_index, body_poses, body_twists, q, dq, motion):
    """Fill ``motion`` (:class:`PointMotion`) from the bodies' poses (nb, 4, 4) (body to
    world), their twists (nb, 6) (body frames) and the coordinates q, dq (nv,); ``modal_index``
    (nb, 4) is the model's (modes of body j: ``modal_index[j, 0]`` from ``modal_index[j, 1]``).
    ``motion`` comes from :func:`new_point_motion`: the local poses of points fixed on a body,
    and which of them share a rotation, are set there once."""
    # the fields are read once: a NamedTuple field read in a loop costs a reference count
    body, abscissa, shapes = table.body, table.abscissa, table.shapes
    pose, local, twist, bias, jacobian, shares = motion
    frame_twist = np.empty(6)
    elastic_twist = np.empty(6)
    J_dot_dr = np.empty(6)
    work = np.empty((7, 3))
    for i in range(body.shape[0]):
        b = body[i]
        ne = modal_index[b, 0]
        if ne == 0:
            _fixed_point_into(i, b, shares, local, body_poses, body_twists, pose, twist)
            continue
        start = modal_index[b, 1]
        r, dr = q[start:start + ne], dq[start:start + ne]
        section_motion_into(abscissa[i], shapes[i, 0], shapes[i, 1], ne, r, dr, local[i],
                            jacobian[i], J_dot_dr, work)
        section_twist_into(local[i], jacobian[i], J_dot_dr, ne, body_twists[b], dr,
                           frame_twist, elastic_twist, twist[i], bias[i])
        compose_into(body_poses[b], local[i], pose[i])


@numba.njit(cache=True, inline="always")
def _fixed_load_into(i, b, w, local, density, wrench):
    """``wrench[b] += Ad(h_i)^-T (w F_i)`` for point i fixed on body b, ``h_i = local[i]`` =
    (R, p), ``F_i = density[i]``: (R f, R m + p x R f), the operations of
    :func:`~softloco.spatial.action.Ad_inv_transpose_wrench_into` in its order, on whole arrays
    and indices (a per-point view costs a reference count in the loop)."""
    l0, l1, l2 = w * density[i, 0], w * density[i, 1], w * density[i, 2]
    l3, l4, l5 = w * density[i, 3], w * density[i, 4], w * density[i, 5]
    f0 = local[i, 0, 0] * l0 + local[i, 0, 1] * l1 + local[i, 0, 2] * l2
    f1 = local[i, 1, 0] * l0 + local[i, 1, 1] * l1 + local[i, 1, 2] * l2
    f2 = local[i, 2, 0] * l0 + local[i, 2, 1] * l1 + local[i, 2, 2] * l2
    m0 = local[i, 0, 0] * l3 + local[i, 0, 1] * l4 + local[i, 0, 2] * l5
    m1 = local[i, 1, 0] * l3 + local[i, 1, 1] * l4 + local[i, 1, 2] * l5
    m2 = local[i, 2, 0] * l3 + local[i, 2, 1] * l4 + local[i, 2, 2] * l5
    p0, p1, p2 = local[i, 0, 3], local[i, 1, 3], local[i, 2, 3]
    m0 += p1 * f2 - p2 * f1
    m1 += p2 * f0 - p0 * f2
    m2 += p0 * f1 - p1 * f0
    wrench[b, 0] += f0
    wrench[b, 1] += f1
    wrench[b, 2] += f2
    wrench[b, 3] += m0
    wrench[b, 4] += m1
    wrench[b, 5] += m2


@numba.njit(cache=True)
def project_point_loads(table, modal_index, motion, density, added, moving_only, wrench,
                        added_body, force, added_modal):
    """Integrate point wrench densities ``density`` (np, 6) and added inertia densities
    ``added`` (np, 6, 6) (point frames, about the points) onto the bodies (module docstring).
    ``moving_only``: leave out the added inertia of points fixed on rigid bodies and beam
    segments (constant in their body frames, the caller projects it once).

    Writes (overwrites): ``wrench`` (nb, 6) body frames about the body origins; ``added_body``
    (nb, 6, 6) body frames; ``force`` (nv,) on the modal coordinates (zero elsewhere);
    ``added_modal`` (nb, NE, 6 + NE): per modal body ``[J^T M A, J^T M J]`` (mode rows).
    """
    wrench[:] = 0.0
    added_body[:] = 0.0
    force[:] = 0.0
    added_modal[:] = 0.0
    body, weight = table.body, table.weight
    local_all, bias, jacobian = motion.local, motion.bias, motion.jacobian
    load = np.empty(6)
    body_load = np.empty(6)
    block = np.empty((6, 6))
    rotated = np.empty((6, 6))
    MJ = np.empty(6)
    for i in range(body.shape[0]):
        b = body[i]
        w = weight[i]
        ne = modal_index[b, 0]
        if ne == 0 and moving_only:
            _fixed_load_into(i, b, w, local_all, density, wrench)
            continue
        local = local_all[i]
        for r in range(6):
            total = density[i, r]
            if ne > 0:                     # the bias c is zero on rigid bodies and segments
                for k in range(6):
                    total -= added[i, r, k] * bias[i, k]
            load[r] = w * total
        Ad_inv_transpose_wrench_into(local, load, body_load)
        for r in range(6):
            wrench[b, r] += body_load[r]
        M = added[i]
        inertia_in_frame_into(local, M, block, rotated)
        for r in range(6):
            for k in range(6):
                added_body[b, r, k] += w * block[r, k]
        if ne == 0:
            continue
        start = modal_index[b, 1]
        J = jacobian[i]
        for m in range(ne):
            total = 0.0
            for r in range(6):
                total += J[r, m] * load[r]
            force[start + m] += total
            # M J[:, m], then the coupling row J^T M A = (A^T M J)^T and J^T M J
            for r in range(6):
                MJ[r] = 0.0
                for k in range(6):
                    MJ[r] += M[r, k] * J[k, m]
            Ad_inv_transpose_wrench_into(local, MJ, body_load)
            for r in range(6):
                added_modal[b, m, r] += w * body_load[r]
            for n in range(ne):
                total = 0.0
                for r in range(6):
                    total += J[r, n] * MJ[r]
                added_modal[b, m, 6 + n] += w * total
