"""What a discretized beam looks like and feels at a given state: shape, strains, internal
wrench and elastic energy."""

from dataclasses import dataclass

import numpy as np

from softloco.bodies.beam import STRAIGHT
from softloco.dynamics.kinematics import body_motion, forward_kinematics, invariants
from softloco.dynamics.modal import section_motion
from softloco.dynamics.workspace import Workspace
from softloco.errors import ModelError, field_error
from softloco.spatial.lie import exp_se3, inverse_se3


@dataclass(frozen=True)
class BeamShape:
    """Centre line and cross-section frames at abscissae ``X`` (n,): ``positions`` (n, 3) and
    ``frames`` (n, 4, 4), world frame, m."""

    X: np.ndarray
    positions: np.ndarray
    frames: np.ndarray


def beam_shape(model, state, beam, X=None):
    """Shape of ``beam`` in ``state`` at abscissae ``X`` (n,) m, for either discretization: the
    one readout of section poses that scenarios, plots and loads share.

    Geometrically exact beams: each segment is rigid and straight, so the frame at X in segment
    k is ``g_k @ translation((X - X_k) e1)``; X defaults to every node and the tip.
    Floating-frame beams (a modal body named ``beam``): the frame at X is
    ``g @ h(X)``, ``h = [[exp((Phi_r(X) r)^), X e1 + Phi_d(X) r], [0, 1]]`` (the section
    kinematics of the dynamics); X defaults to 21 evenly spaced sections.
    """
    sections = _Sections(model, beam, X)
    frames = sections.frames(forward_kinematics(model, state).body_pose, state.q)
    return BeamShape(sections.X, frames[:, :3, 3].copy(), frames)


def beam_shape_series(model, trajectory, beam, X=None, relative=False):
    """Section frames of ``beam`` at abscissae ``X`` at every sample of ``trajectory``: ``(X
    (n,), frames (ns, n, 4, 4))``, world frames, or in the beam's root clamp frame
    (:func:`beam_root_frame`) if ``relative``. The frames of :func:`beam_shape`, with the
    modal shapes evaluated once for the whole series."""
    sections = _Sections(model, beam, X)
    out = np.empty((len(trajectory), sections.X.size, 4, 4))
    workspace = Workspace(model)
    for i in range(len(trajectory)):
        poses = body_motion(model.data, workspace.data, trajectory.base_pose[i],
                            trajectory.base_twist[i], trajectory.q[i], trajectory.dq[i])[0]
        out[i] = sections.frames(poses, trajectory.q[i])
        if relative:
            out[i] = inverse_se3(sections.root(poses)) @ out[i]
    return sections.X, out


def beam_root_frame(model, state, beam):
    """World frame (4, 4) of ``beam``'s root clamp: its parent's frame at the beam's placement
    (the section at X = 0 before any strain: a geometrically exact beam's root node carries
    the deformation of [0, h/2], a modal body's clamped modes none)."""
    return _Sections(model, beam, None).root(forward_kinematics(model, state).body_pose)


def beam_length(model, beam):
    """Rest length (m) of ``beam``, of either discretization."""
    return _Sections(model, beam, None).length


class _Sections:
    """Sections of a beam of either discretization at checked abscissae X (n,) m."""

    def __init__(self, model, beam, X):
        self.model, self.modal = model, _modal_body_index(model, beam)
        if self.modal is not None:
            length = model.modal_bodies[self.modal].length
            default = np.linspace(0.0, length, 21)
            self.first = self.modal
        else:
            self.layout = model.beam_layout(beam)
            length = self.layout.beam.length
            default = np.append(np.arange(len(self.layout.segment_bodies)) * self.layout.h,
                                length)
            self.first = model.body_index(self.layout.segment_bodies[0])
        self.X = default if X is None else np.atleast_1d(np.asarray(X, dtype=float))
        self.length = length
        if self.X.ndim != 1 or not np.all(np.isfinite(self.X)) or np.any(self.X < 0.0) \
                or np.any(self.X > length * (1 + 1e-12)):
            raise field_error(ModelError, "X", self.X.tolist(), f"must lie in [0, {length}]")
        if self.modal is not None:
            self.shapes = model.modal_bodies[self.modal].basis.evaluate(self.X)[:2]
            self.modes = model.joint_slice(f"{model.body_names[self.modal]}.modes")
        self.beam = beam
        self.clamp = None if model.parent[self.first] < 0 else model.joint_placement[self.first]

    def frames(self, poses, q):
        """World frames (n, 4, 4) of the sections, from the body poses (nb, 4, 4) and q."""
        if self.modal is not None:
            return _modal_section_frames(self.shapes, q[self.modes], poses[self.modal], self.X)
        return _segment_section_frames(self.layout, self.model, poses, self.X)

    def root(self, poses):
        """World frame (4, 4) of the root clamp."""
        if self.clamp is None:
            raise field_error(ModelError, "beam", self.beam,
                              "is the free reference body: it has no clamp")
        return poses[self.model.parent[self.first]] @ self.clamp


def _modal_body_index(model, beam):
    """Index of the modal body called ``beam``, None for a geometrically exact beam."""
    if beam in model.beams:
        return None
    j = model.body_index(beam)
    if j not in model.modal_bodies:
        names = list(model.beams) + [model.body_names[k] for k in model.modal_bodies]
        raise field_error(ModelError, "beam", beam, f"not a beam of the model {names}")
    return j


def _modal_section_frames(shapes, r, pose, X):
    """g h(X) (n, 4, 4) for the modal shapes (Phi_d, Phi_r) (n, 3, ne) at X and coordinates r,
    h the section pose of the dynamics (:func:`~softloco.dynamics.modal.section_motion`)."""
    Phi_d, Phi_r = shapes
    rest = np.zeros(r.size)
    return np.stack([pose @ section_motion(x, d, w, r.size, r, rest)[0]
                     for x, d, w in zip(X, Phi_d, Phi_r, strict=True)])


def _segment_section_frames(layout, model, poses, X):
    bodies = np.array([model.body_index(name) for name in layout.segment_bodies])
    k, offset = layout.segment_of(X)
    frames = poses[bodies[k]].copy()
    frames[:, :3, 3] += frames[:, :3, 0] * offset[:, None]
    if not layout.joint_abscissae or layout.joint_abscissae[-1] < layout.beam.length:
        # a free tip has no joint: its last half segment keeps the rest strain of [l - h/2, l]
        tip = np.isclose(X, layout.beam.length, rtol=0.0, atol=1e-12 * layout.beam.length)
        frames[tip] = frames[tip] @ exp_se3(_free_tip_rest_twist(layout))
    return frames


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
    """The nodes' abscissae X (n,) m and the strain twists ``xi`` (n, 6) at the strain joints'
    nodes, returned as ``(X, xi)``.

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
    """Elastic energy, J: the joints' passive springs ``sum_j q_j^T K_j q_j / 2`` (a beam's
    strain energy) and the modes of floating-frame bodies ``r^T K r / 2``
    (:attr:`~softloco.dynamics.kinematics.Invariants.elastic_energy`)."""
    return invariants(model, state).elastic_energy
