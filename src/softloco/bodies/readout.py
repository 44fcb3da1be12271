"""What a discretized beam looks like and feels at a given state: shape, strains, internal
wrench and elastic energy."""

from dataclasses import dataclass

import numpy as np

from softloco.bodies.beam import STRAIGHT
from softloco.dynamics.kinematics import forward_kinematics
from softloco.errors import ModelError, field_error
from softloco.spatial.lie import exp_se3


@dataclass(frozen=True)
class BeamShape:
    """Centre line and cross-section frames at abscissae ``X`` (n,): ``positions`` (n, 3) and
    ``frames`` (n, 4, 4), world frame, m."""

    X: np.ndarray
    positions: np.ndarray
    frames: np.ndarray


def beam_shape(model, state, beam, X=None):
    """Shape of ``beam`` in ``state`` at abscissae ``X`` (default: every node and the tip).

    Each segment is rigid and straight, so the frame at X in segment k is
    ``g_k @ translation((X - X_k) e1)``.
    """
    layout = model.beam_layout(beam)
    n = len(layout.segment_bodies)
    X = np.append(np.arange(n) * layout.h, layout.beam.length) if X is None else np.atleast_1d(
        np.asarray(X, dtype=float))
    if np.any(X < 0.0) or np.any(X > layout.beam.length * (1 + 1e-12)):
        raise field_error(ModelError, "X", X.tolist(), f"must lie in [0, {layout.beam.length}]")
    poses = forward_kinematics(model, state).body_pose
    bodies = np.array([model.body_index(name) for name in layout.segment_bodies])
    k, offset = layout.segment_of(X)
    frames = poses[bodies[k]].copy()
    frames[:, :3, 3] += frames[:, :3, 0] * offset[:, None]
    if not layout.joint_abscissae or layout.joint_abscissae[-1] < layout.beam.length:
        # a free tip has no joint: its last half segment keeps the rest strain of [l - h/2, l]
        tip = np.isclose(X, layout.beam.length, rtol=0.0, atol=1e-12 * layout.beam.length)
        frames[tip] = frames[tip] @ exp_se3(_free_tip_rest_twist(layout))
    return BeamShape(X, frames[:, :3, 3].copy(), frames)


def _free_tip_rest_twist(layout):
    """``int_{l - h/2}^{l} (xi_rest - xi0) dX`` (6,): the rest deformation of a free tip's last
    half segment, which no joint carries."""
    from softloco.bodies.gea import gauss_legendre

    beam = layout.beam
    X, w = gauss_legendre(beam.length - 0.5 * layout.h, beam.length,
                          layout.discretization.inertia_points)
    return w @ (beam.rest_strain_at(X) - STRAIGHT)


def _strain_joints(model, layout):
    """(joint velocity slices, lengths L_k, abscissae) of a beam's strain joints."""
    slices = [model.joint_slice(name) for name in layout.joint_names]
    return slices, np.array(layout.joint_lengths), np.array(layout.joint_abscissae)


def beam_strains(model, state, beam):
    """Strain twists ``xi`` (n, 6) at the strain joints' nodes, and the nodes' X (n,).

    ``xi = xi0 + (offset + L E q) / L``: the mean strain over the interval each node stands for.
    """
    layout = model.beam_layout(beam)
    slices, lengths, abscissae = _strain_joints(model, layout)
    strains = np.empty((len(slices), 6))
    for k, (sl, length) in enumerate(zip(slices, lengths, strict=True)):
        j = model.body_of_joint(layout.joint_names[k])
        d = model.joint_dof[j]
        twist = model.joint_offset[j] + model.joint_basis[j, :, :d] @ state.q[sl]
        strains[k] = STRAIGHT + twist / length
    return abscissae, strains


def internal_wrench(model, result, beam):
    """Internal wrench ``Lambda`` (n, 6) at the strain joints' nodes, section frames.

    ``Lambda(X)`` is the wrench the distal part ``[X, l]`` exerts on the proximal part (so
    ``Lambda = K (xi - xi_rest)`` for an elastic beam at rest): minus the wrench the proximal
    segment transmits through the joint (``result.body_wrench``, a :class:`DynamicsResult`).
    """
    layout = model.beam_layout(beam)
    bodies = [model.body_of_joint(name) for name in layout.joint_names]
    return -result.body_wrench[bodies]


def elastic_energy(model, state):
    """Elastic energy of every passive joint spring, ``sum_j q_j^T K_j q_j / 2``, J."""
    energy = 0.0
    for j in range(1, model.nb):
        s, d = model.v_start[j], model.joint_dof[j]
        if d:
            q = state.q[s:s + d]
            energy += 0.5 * q @ model.joint_stiffness[s:s + d, :d] @ q
    return float(energy)
