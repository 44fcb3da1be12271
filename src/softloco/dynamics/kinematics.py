"""Kinematics and invariants of a free-floating tree: poses, twists, centre of mass, momentum,
kinetic, potential and elastic energy."""

from dataclasses import dataclass

import numba
import numpy as np

from softloco.dynamics.kernels import kinematics_pass
from softloco.dynamics.modal import modal_terms
from softloco.dynamics.workspace import shared_workspace
from softloco.spatial.action import (
    Ad_inv_transpose_wrench_into,
    matvec6_into,
    rigid_inertia_in_frame_into,
    shift_twist_into,
)
from softloco.state import check_state_for


@dataclass(frozen=True)
class Kinematics:
    """Poses and twists of every body.

    Attributes
    ----------
    body_pose : (nb, 4, 4) array   g_j, body frame to world.
    body_twist : (nb, 6) array     eta_j, body frame, ``[m/s; rad/s]``.
    spatial_twist : (nb, 6) array  ``Ad(g_j) eta_j``: world axes, about the world origin.
    """

    body_pose: np.ndarray
    body_twist: np.ndarray
    spatial_twist: np.ndarray


def forward_kinematics(model, state):
    """Poses and twists of every body of ``model`` in ``state``; returns :class:`Kinematics`."""
    check_state_for(model, state)
    workspace = shared_workspace(model)
    with workspace.lock:
        return Kinematics(*body_motion(model.data, workspace.data, state.base_pose,
                                       state.base_twist, state.q, state.dq))


@numba.njit(cache=True, inline="always")
def _spatial_twist_into(ws, j, out):
    """out (6,) = the twist of body j, world axes about the world origin (``Ad(g_j) eta_j``)."""
    for r in range(3):
        ws.arm[r] = -ws.body_pose[j, r, 3]
    shift_twist_into(ws.V[j], ws.arm, out)


@numba.njit(cache=True)
def body_motion(model, ws, base_pose, base_twist, q, dq):
    """Poses (nb, 4, 4), body-frame twists (nb, 6) and spatial twists (nb, 6, world frame about
    the world origin) of every body: the :func:`~softloco.dynamics.kernels.kinematics_pass`
    into the workspace ``ws``, copied out (the state's arrays are not checked: the caller
    holds a valid state)."""
    kinematics_pass(model, ws, base_pose, base_twist, q, dq)
    nb = ws.poses.shape[0]
    spatial = np.empty((nb, 6))
    for j in range(nb):
        _spatial_twist_into(ws, j, spatial[j])
    return ws.body_pose.copy(), ws.body_twist.copy(), spatial


@numba.njit(cache=True)
def system_invariants(model, ws, base_pose, base_twist, q, dq):
    """Whole-system invariants at one state, every kind of body included: the one
    implementation behind :func:`invariants`, the series that runs record and their divergence
    checks.

    Takes the model's :class:`~softloco.model.data.ModelData`, a workspace and the state.
    Returns the spatial momentum (6,) (world axes, about the world origin,
    ``[kg m/s; kg m^2/s]``), the first moment of mass (3,) (kg m), the kinetic energy, the
    gravitational potential energy ``-g . first moment`` and the elastic energy (J):
    ``1/2 q^T K q`` of the joints' passive springs (beam strain joints included) plus
    ``1/2 r^T K r`` of the modal bodies' modes.
    """
    kinematics_pass(model, ws, base_pose, base_twist, q, dq)
    poses, twist, inertia, h = ws.body_pose, ws.twist, ws.Ia, ws.momentum
    momentum = np.zeros(6)
    first_moment = np.zeros(3)
    kinetic = 0.0
    for j in range(poses.shape[0]):
        if model.modal_index[j, 0] > 0:
            continue                  # modal bodies: _modal_invariants below
        rigid_inertia_in_frame_into(poses[j], model.body_mass[j], model.body_com[j],
                                    model.body_rotational_inertia[j], inertia)
        _spatial_twist_into(ws, j, twist)
        matvec6_into(inertia, twist, h)
        for r in range(6):
            momentum[r] += h[r]
            kinetic += 0.5 * twist[r] * h[r]
        com = model.body_com[j]
        for r in range(3):
            first_moment[r] += model.body_mass[j] * (poses[j, r, 0] * com[0]
                                                     + poses[j, r, 1] * com[1]
                                                     + poses[j, r, 2] * com[2] + poses[j, r, 3])
    elastic = 0.0
    for j in range(poses.shape[0]):
        s = model.v_start[j]
        for a in range(model.joint_dof[j]):
            for b in range(model.joint_dof[j]):
                elastic += 0.5 * q[s + a] * model.joint_stiffness[s + a, b] * q[s + b]
    if model.has_modal:
        modal_momentum, modal_moment, modal_kinetic, modal_elastic = _modal_invariants(
            model.modal_index, model.modal_point_scalars, model.modal_point_inertia,
            model.modal_point_shapes, model.modal_stiffness, poses, ws.body_twist, q, dq)
        momentum += modal_momentum
        first_moment += modal_moment
        kinetic += modal_kinetic
        elastic += modal_elastic
    gravity = model.gravity
    potential = -(gravity[0] * first_moment[0] + gravity[1] * first_moment[1]
                  + gravity[2] * first_moment[2])
    return momentum, first_moment, kinetic, potential, elastic


@numba.njit(cache=True)
def _modal_invariants(modal_index, modal_point_scalars, modal_point_inertia, modal_point_shapes,
                      modal_stiffness, poses, body_twists, q, dq):
    """Momentum (6,), first moment of mass (3,), kinetic and elastic energy of the modal bodies,
    from their generalized inertia (eq. 17), the sections' positions and the modal stiffness."""
    momentum = np.zeros(6)
    first_moment = np.zeros(3)
    kinetic = 0.0
    elastic = 0.0
    zero = np.zeros(3)
    for j in range(modal_index.shape[0]):
        ne, start, first, count = modal_index[j]
        if ne == 0:
            continue
        r, dr = q[start:start + ne], dq[start:start + ne]
        elastic += 0.5 * r @ (np.ascontiguousarray(modal_stiffness[j, :ne, :ne]) @ r)
        eta = body_twists[j]
        scalars = modal_point_scalars[first:first + count]
        shapes = modal_point_shapes[first:first + count]
        # the forces F, Q are not used: the model's (read-only) stiffness stands for both modal
        # matrices, so that modal_terms compiles once for the kernels and for this function
        M, Mc, m, _, _ = modal_terms(scalars, modal_point_inertia[first:first + count], shapes,
                                     ne, modal_stiffness[j], modal_stiffness[j], r, dr, eta, zero)
        h = M @ eta + Mc.T @ dr
        kinetic += 0.5 * (eta @ h + dr @ (Mc @ eta + m @ dr))
        world = np.empty(6)
        Ad_inv_transpose_wrench_into(poses[j], h, world)
        momentum += world
        section = np.empty(3)
        for p in range(count):
            # the section's centre in the floating frame: X e1 + Phi_d(X) r (eq. 15)
            for k in range(3):
                section[k] = scalars[p, 0] if k == 0 else 0.0
                for a in range(ne):
                    section[k] += shapes[p, 0, k, a] * r[a]
            mass = scalars[p, 1] * modal_point_inertia[first + p, 0, 0]
            for k in range(3):
                first_moment[k] += mass * (poses[j, k, 0] * section[0] + poses[j, k, 1] * section[1]
                                           + poses[j, k, 2] * section[2] + poses[j, k, 3])
    return momentum, first_moment, kinetic, elastic


@dataclass(frozen=True)
class Invariants:
    """Whole-system quantities in the world frame.

    Attributes
    ----------
    spatial_momentum : (6,) array
        ``[linear (kg m/s); angular about the world origin (kg m^2/s)]``, world axes.
    center_of_mass : (3,) array
        World position of the centre of mass, m.
    kinetic_energy : float
        J, floating-frame bodies' deformation included.
    potential_energy : float
        Gravitational potential energy ``-m g . c`` relative to the world origin, J.
    elastic_energy : float
        Energy stored in the joints' passive springs (beam strain joints: the beam's strain
        energy) and in the modes of floating-frame bodies, J.
    """

    spatial_momentum: np.ndarray
    center_of_mass: np.ndarray
    kinetic_energy: float
    potential_energy: float
    elastic_energy: float


def invariants(model, state):
    """Spatial momentum, centre of mass, kinetic, potential and elastic energy; see
    :class:`Invariants`."""
    check_state_for(model, state)
    workspace = shared_workspace(model)
    with workspace.lock:
        momentum, first_moment, kinetic, potential, elastic = system_invariants(
            model.data, workspace.data, state.base_pose, state.base_twist, state.q, state.dq)
    return Invariants(momentum, first_moment / model.total_mass, float(kinetic),
                      float(potential), float(elastic))


def center_of_mass(model, state):
    """World position (3,) of the centre of mass, m."""
    return invariants(model, state).center_of_mass


def spatial_momentum(model, state):
    """Spatial momentum (6,) of the whole system, world frame about the world origin."""
    return invariants(model, state).spatial_momentum


def kinetic_energy(model, state):
    """Kinetic energy, J."""
    return invariants(model, state).kinetic_energy


def potential_energy(model, state):
    """Gravitational potential energy relative to the world origin, J."""
    return invariants(model, state).potential_energy
