"""Forward dynamics of a 64-segment 3-D Cosserat beam against a dense solve of M ddq = tau - b.

The reference builds the equations of motion from the inverse dynamics only (the recursive
Newton-Euler algorithm: no joint-space inertia D, no inverse of it, no articulated-inertia
reduction, which once failed on long chains, docs/design.md) and solves them with LAPACK:

* the mass matrix column by column, from unit accelerations at zero velocity,
  ``M e_k = tau(ddq = e_k, dq = 0) - tau(0, 0)``, on a twin of the model with the same bodies
  and joints but no gravity, springs or dampers (so ``tau(0, 0)`` is exactly zero: on the
  model itself the elastic torques ``K q``, 1e6 times the inertial entries of the tip
  segments, would leave their round-off in every column);
* the bias ``b = tau(ddq = 0)`` at the state itself, on the model itself (gravity, velocity
  products, the beam's elastic and viscous forces);
* ``np.linalg.solve``.

Free-floating, the base's six accelerations join the unknowns: the columns of unit base
accelerations (``base_acceleration = e_k``, joints unaccelerated) and the base's driving
wrench ``body_wrench[0]`` as their rows give the full (6 + nv) mass matrix, and a free base is
one whose driving wrench is zero. Clamped, the base follows an imposed (nonzero) acceleration.

Kirchhoff (4 free strains per joint) and Reissner (6) beams at 0.4 m and 4 m, in a large smooth
3-D deformation (``multidof_models``), zero and random torques. The accelerations are compared
in the norm weighted by the square roots of the diagonal of M (unit-free across strain kinds),
the free base's also on their own. The mass matrix's condition number is 5e7 to 4e12 here, so
this is close to what any float64 reference can tell: three equally valid solves of the same
system (LU, Cholesky of the symmetrised M, LU of the Jacobi-scaled M) differ from one another
by 3e-10 to 9e-10 in that norm. Torques that nearly cancel the bias (the torques of small
prescribed accelerations) would lose a further log10(|b| / |M ddq|) digits in any method, the
dense solve included, and are not used.
"""

import numpy as np
import pytest

import softloco

from .multidof_models import (
    beam_model,
    beam_state,
    smooth_field,
    torque_groups,
)

TOL = 1e-9
SEGMENTS = 64


def inertial_twin(model):
    """The same bodies, joints and placements, without gravity, springs and dampers."""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    for j, body in enumerate(model.descriptions):
        if j == 0:
            b.add_base(body.name, body.inertia)
        else:
            joint = softloco.Joint(body.joint.kind, body.joint.basis, body.joint.offset)
            b.add_body(body.name, body.parent, joint, body.inertia, body.placement)
    return b.build()


def dense_mass_matrix(model, state, free):
    """(6 + nv or nv) mass matrix by unit accelerations at zero velocity (module docstring);
    free: base rows and columns first."""
    twin = inertial_twin(model)
    still = softloco.State(state.base_pose, np.zeros(6), state.q, np.zeros(model.nv))
    base = 6 if free else 0

    def generalized_force(acceleration):
        result = softloco.inverse_dynamics(twin, still, joint_acceleration=acceleration[base:],
                                           base_acceleration=acceleration[:6] if free
                                           else np.zeros(6))
        if free:
            return np.concatenate([result.body_wrench[0], result.joint_torque])
        return result.joint_torque

    n = base + model.nv
    at_rest = generalized_force(np.zeros(n))
    M = np.empty((n, n))
    for k in range(n):
        M[:, k] = generalized_force(np.eye(n)[k]) - at_rest
    return M


def weighted_relative_error(value, reference, M):
    """``|W (value - reference)| / |W reference|`` with ``W = diag(M)^(1/2)``: each coordinate
    weighted by the square root of its own inertia, so that the norm does not depend on the
    units of the strains (stretch, bending) or of the base (m/s^2, rad/s^2)."""
    weight = np.sqrt(np.diag(M))
    return np.linalg.norm(weight * (value - reference)) / np.linalg.norm(weight * reference)


@pytest.mark.parametrize("base", ["clamped", "free"])
@pytest.mark.parametrize("length", [0.4, 4.0])
@pytest.mark.parametrize("strains", ["kirchhoff", "reissner"])
def test_forward_dynamics_matches_dense_solve(strains, length, base):
    model = beam_model(strains, SEGMENTS, length, True)
    rng = np.random.default_rng(7 + int(length))
    state = beam_state(model, strains, length, rng)
    free = base == "free"
    M = dense_mass_matrix(model, state, free)
    # the reference is a mass matrix: symmetric, positive definite
    assert np.abs(M - M.T).max() < 1e-12 * np.abs(M).max()
    np.linalg.cholesky(M)

    imposed = None if free else np.concatenate([0.3 * length * rng.normal(size=3),
                                                rng.normal(size=3)])
    kwargs = {} if free else {"base_acceleration": imposed}
    # bias: the generalised forces at zero joint (and, free, base) acceleration
    bias = softloco.inverse_dynamics(model, state, joint_acceleration=np.zeros(model.nv),
                                     base_acceleration=np.zeros(6) if free else imposed)
    # zero torques, and smooth random ones of the size of the bias torques of each strain kind
    groups = torque_groups(model)
    actuation = smooth_field(rng, model.beams["rod"].joint_abscissae, length,
                             model.joint_dof[1], 1.0).ravel()
    for g in np.unique(groups):
        actuation[groups == g] *= np.abs(bias.joint_torque[groups == g]).max()
    for tau in (np.zeros(model.nv), actuation):
        rhs = tau - bias.joint_torque
        if free:
            rhs = np.concatenate([-bias.body_wrench[0], rhs])
        solution = np.linalg.solve(M, rhs)
        result = softloco.forward_dynamics(model, state, joint_torque=tau, **kwargs)
        computed = result.joint_acceleration
        if free:
            computed = np.concatenate([result.base_acceleration, computed])
            base_error = (np.linalg.norm(result.base_acceleration - solution[:6])
                          / np.linalg.norm(solution[:6]))
            assert base_error < TOL, base_error
        error = weighted_relative_error(computed, solution, M)
        assert error < TOL, error
