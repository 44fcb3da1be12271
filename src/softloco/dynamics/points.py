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
    """

    pose: np.ndarray
    local: np.ndarray
    twist: np.ndarray
    bias: np.ndarray
    jacobian: np.ndarray


def new_point_motion(table):
    """A :class:`PointMotion` sized for the :class:`~softloco.model.points.PointTable`, its
    ``local`` poses those of the points at rest (constant for points fixed on a body)."""
    n, NE = table.body.shape[0], table.shapes.shape[3]
    return PointMotion(np.zeros((n, 4, 4)), table.placement.copy(), np.zeros((n, 6)),
                       np.zeros((n, 6)), np.zeros((n, 6, NE)))


@numba.njit(cache=True, inline="always")
def _fixed_point_into(i, b, local, body_poses, body_twists, pose, twist):
    """Pose ``pose[i] = g_b h_i`` and twist ``twist[i] = Ad(h_i)^-1 eta_b`` = (R^T (v - p x w),
    R^T w) of point i fixed on body b, ``h_i = local[i]`` = (R, p): whole arrays and indices,
    numbers inside (a per-point view costs a reference count in the loop)."""
    v0, v1, v2 = body_twists[b, 0], body_twists[b, 1], body_twists[b, 2]
    w0, w1, w2 = body_twists[b, 3], body_twists[b, 4], body_twists[b, 5]
    p0, p1, p2 = local[i, 0, 3], local[i, 1, 3], local[i, 2, 3]
    v0, v1, v2 = v0 - (p1 * w2 - p2 * w1), v1 - (p2 * w0 - p0 * w2), v2 - (p0 * w1 - p1 * w0)
    for r in range(3):
        twist[i, r] = local[i, 0, r] * v0 + local[i, 1, r] * v1 + local[i, 2, r] * v2
        twist[i, 3 + r] = local[i, 0, r] * w0 + local[i, 1, r] * w1 + local[i, 2, r] * w2
        for col in range(4):
            pose[i, r, col] = (body_poses[b, r, 0] * local[i, 0, col]
                               + body_poses[b, r, 1] * local[i, 1, col]
                               + body_poses[b, r, 2] * local[i, 2, col])
        pose[i, r, 3] += body_poses[b, r, 3]
        pose[i, 3, r] = 0.0
    pose[i, 3, 3] = 1.0


@numba.njit(cache=True)
def point_kinematics(table, modal_index, body_poses, body_twists, q, dq, motion):
    """Fill ``motion`` (:class:`PointMotion`) from the bodies' poses (nb, 4, 4) (body to
    world), their twists (nb, 6) (body frames) and the coordinates q, dq (nv,); ``modal_index``
    (nb, 4) is the model's (modes of body j: ``modal_index[j, 0]`` from ``modal_index[j, 1]``).
    ``motion`` comes from :func:`new_point_motion`: the local poses of points fixed on a body
    are set there once."""
    # the fields are read once: a NamedTuple field read in a loop costs a reference count
    body, abscissa, shapes = table.body, table.abscissa, table.shapes
    pose, local, twist, bias, jacobian = (motion.pose, motion.local, motion.twist, motion.bias,
                                          motion.jacobian)
    frame_twist = np.empty(6)
    elastic_twist = np.empty(6)
    J_dot_dr = np.empty(6)
    work = np.empty((7, 3))
    for i in range(body.shape[0]):
        b = body[i]
        ne = modal_index[b, 0]
        if ne == 0:
            _fixed_point_into(i, b, local, body_poses, body_twists, pose, twist)
            continue
        start = modal_index[b, 1]
        r, dr = q[start:start + ne], dq[start:start + ne]
        section_motion_into(abscissa[i], shapes[i, 0], shapes[i, 1], ne, r, dr, local[i],
                            jacobian[i], J_dot_dr, work)
        section_twist_into(local[i], jacobian[i], J_dot_dr, ne, body_twists[b], dr,
                           frame_twist, elastic_twist, twist[i], bias[i])
        compose_into(body_poses[b], local[i], pose[i])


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
        if ne == 0 and moving_only:
            continue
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
