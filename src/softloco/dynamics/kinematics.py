"""Kinematics and invariants of a free-floating tree: poses, twists, centre of mass, momentum,
kinetic, potential and elastic energy."""

from dataclasses import dataclass

import numba
import numpy as np

from softloco.dynamics.kernels import tree_kinematics
from softloco.dynamics.modal import modal_terms
from softloco.spatial.action import (
    Ad_inv_transpose_wrench_into,
    Ad_inv_twist_into,
    matvec6_into,
    rigid_inertia_in_frame_into,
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
    return Kinematics(*body_motion(model.kinematics_arrays, state.base_pose, state.base_twist,
                                   state.q, state.dq))


@numba.njit(cache=True, inline="always")
def body_motion(kinematics_arrays, base_pose, base_twist, q, dq):
    """Poses (nb, 4, 4), body-frame twists (nb, 6) and spatial twists (nb, 6, world frame) of
    every body, from ``model.kinematics_arrays`` and a state's arrays (not checked: the caller
    holds a valid state)."""
    poses, V = tree_kinematics(*kinematics_arrays, base_pose, base_twist, q, dq)[:2]
    twists = np.empty((poses.shape[0], 6))
    for j in range(poses.shape[0]):
        Ad_inv_twist_into(poses[j], V[j], twists[j])
    return poses, twists, V


@numba.njit(cache=True)
def system_invariants(parent, joint_kind, joint_placement, joint_basis, joint_offset, joint_dof,
                      v_start, modal, joint_stiffness, joint_damping, body_mass, body_com,
                      body_rotational_inertia, gravity, base_pose, base_twist, q, dq):
    """Whole-system invariants at one state, every kind of body included: the one
    implementation behind :func:`invariants`, the series that runs record and their divergence
    checks.

    Takes ``model.kernel_arrays`` and the state. Returns the spatial momentum (6,) (world axes,
    about the world origin, ``[kg m/s; kg m^2/s]``), the first moment of mass (3,) (kg m), the
    kinetic energy, the gravitational potential energy ``-g . first moment`` and the elastic
    energy (J): ``1/2 q^T K q`` of the joints' passive springs (beam strain joints included)
    plus ``1/2 r^T K r`` of the modal bodies' modes.
    """
    poses, V = tree_kinematics(parent, joint_kind, joint_placement, joint_basis, joint_offset,
                               joint_dof, v_start, modal, base_pose, base_twist, q, dq)[:2]
    momentum = np.zeros(6)
    first_moment = np.zeros(3)
    kinetic = 0.0
    inertia = np.empty((6, 6))
    h = np.empty(6)
    for j in range(poses.shape[0]):
        if modal is not None:
            if modal[0][j, 0] > 0:
                continue                  # modal bodies: _modal_invariants below
        rigid_inertia_in_frame_into(poses[j], body_mass[j], body_com[j],
                                    body_rotational_inertia[j], inertia)
        matvec6_into(inertia, V[j], h)
        for r in range(6):
            momentum[r] += h[r]
            kinetic += 0.5 * V[j, r] * h[r]
        for r in range(3):
            first_moment[r] += body_mass[j] * (poses[j, r, 0] * body_com[j, 0]
                                               + poses[j, r, 1] * body_com[j, 1]
                                               + poses[j, r, 2] * body_com[j, 2] + poses[j, r, 3])
    elastic = 0.0
    for j in range(poses.shape[0]):
        s = v_start[j]
        for a in range(joint_dof[j]):
            for b in range(joint_dof[j]):
                elastic += 0.5 * q[s + a] * joint_stiffness[s + a, b] * q[s + b]
    if modal is not None:
        modal_momentum, modal_moment, modal_kinetic, modal_elastic = _modal_invariants(
            modal[0], modal[3], modal[4], modal[5], modal[6], poses, V, q, dq)
        momentum += modal_momentum
        first_moment += modal_moment
        kinetic += modal_kinetic
        elastic += modal_elastic
    potential = -(gravity[0] * first_moment[0] + gravity[1] * first_moment[1]
                  + gravity[2] * first_moment[2])
    return momentum, first_moment, kinetic, potential, elastic


@numba.njit(cache=True)
def _modal_invariants(modal_index, modal_point_scalars, modal_point_inertia, modal_point_shapes,
                      modal_stiffness, poses, V, q, dq):
    """Momentum (6,), first moment of mass (3,), kinetic and elastic energy of the modal bodies,
    from their generalized inertia (eq. 17), the sections' positions and the modal stiffness."""
    momentum = np.zeros(6)
    first_moment = np.zeros(3)
    kinetic = 0.0
    elastic = 0.0
    eta = np.empty(6)
    zero = np.zeros(3)
    for j in range(modal_index.shape[0]):
        ne, start, first, count = modal_index[j]
        if ne == 0:
            continue
        r, dr = q[start:start + ne], dq[start:start + ne]
        elastic += 0.5 * r @ (np.ascontiguousarray(modal_stiffness[j, :ne, :ne]) @ r)
        Ad_inv_twist_into(poses[j], V[j], eta)
        scalars = modal_point_scalars[first:first + count]
        shapes = modal_point_shapes[first:first + count]
        M, Mc, m, _, _ = modal_terms(scalars, modal_point_inertia[first:first + count], shapes,
                                     ne, np.zeros((ne, ne)), np.zeros((ne, ne)), r, dr, eta, zero)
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
    momentum, first_moment, kinetic, potential, elastic = system_invariants(
        *model.kernel_arrays, state.base_pose, state.base_twist, state.q, state.dq)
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
