"""Kinematics and invariants of a free-floating tree: poses, twists, centre of mass, momentum,
kinetic and potential energy."""

from dataclasses import dataclass

import numba
import numpy as np

from softloco.dynamics.kernels import tree_kinematics
from softloco.dynamics.modal import modal_terms, section_motion
from softloco.spatial.action import (
    Ad_inv_transpose_wrench_into,
    Ad_inv_twist_into,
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


def _kinematics_arrays(model, state):
    check_state_for(model, state)
    return tree_kinematics(*model.kinematics_arrays, state.base_pose, state.base_twist, state.q,
                           state.dq)[:4]


def forward_kinematics(model, state):
    """Poses and twists of every body of ``model`` in ``state``; returns :class:`Kinematics`."""
    poses, V, _, _ = _kinematics_arrays(model, state)
    twists = np.empty((model.nb, 6))
    for j in range(model.nb):
        Ad_inv_twist_into(poses[j], V[j], twists[j])
    return Kinematics(poses, twists, V)


@numba.njit(cache=True)
def _invariants(poses, V, body_mass, body_com, body_rotational_inertia, gravity):
    momentum = np.zeros(6)
    first_moment = np.zeros(3)
    kinetic = 0.0
    inertia = np.empty((6, 6))
    for j in range(poses.shape[0]):
        rigid_inertia_in_frame_into(poses[j], body_mass[j], body_com[j],
                                    body_rotational_inertia[j], inertia)
        h = inertia @ V[j]
        momentum += h
        kinetic += 0.5 * V[j] @ h
        first_moment += body_mass[j] * (poses[j, :3, :3] @ body_com[j] + poses[j, :3, 3])
    potential = -gravity @ first_moment
    return momentum, first_moment, kinetic, potential


@numba.njit(cache=True)
def _modal_invariants(modal_index, modal_point_scalars, modal_point_inertia, modal_point_shapes,
                      poses, V, q, dq):
    """Momentum (6,), first moment of mass (3,) and kinetic energy of the modal bodies, from
    their generalized inertia (eq. 17) and the sections' positions."""
    momentum = np.zeros(6)
    first_moment = np.zeros(3)
    kinetic = 0.0
    eta = np.empty(6)
    zero = np.zeros(3)
    for j in range(modal_index.shape[0]):
        ne, start, first, count = modal_index[j]
        if ne == 0:
            continue
        r, dr = q[start:start + ne], dq[start:start + ne]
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
        for p in range(count):
            h_p, _, _ = section_motion(scalars[p, 0], shapes[p, 0], shapes[p, 1], ne, r, dr)
            mass = scalars[p, 1] * modal_point_inertia[first + p, 0, 0]
            first_moment += mass * (poses[j, :3, :3] @ h_p[:3, 3] + poses[j, :3, 3])
    return momentum, first_moment, kinetic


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
        J.
    potential_energy : float
        Gravitational potential energy ``-m g . c`` relative to the world origin, J.
    """

    spatial_momentum: np.ndarray
    center_of_mass: np.ndarray
    kinetic_energy: float
    potential_energy: float


def invariants(model, state):
    """Spatial momentum, centre of mass, kinetic and potential energy; see :class:`Invariants`."""
    poses, V, _, _ = _kinematics_arrays(model, state)
    rigid = np.array([j not in model.modal_bodies for j in range(model.nb)])
    momentum, first_moment, kinetic, potential = _invariants(
        poses[rigid], V[rigid], model.body_mass[rigid], model.body_com[rigid],
        model.body_rotational_inertia[rigid], model.gravity,
    )
    if model.modal_bodies:
        modal_momentum, modal_moment, modal_kinetic = _modal_invariants(
            model.modal_index, model.modal_point_scalars, model.modal_point_inertia,
            model.modal_point_shapes, poses, V, state.q, state.dq,
        )
        momentum, first_moment = momentum + modal_momentum, first_moment + modal_moment
        kinetic += modal_kinetic
        potential = -model.gravity @ first_moment
    return Invariants(momentum, first_moment / model.total_mass, float(kinetic), float(potential))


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
