"""Geometrically exact discretization of a Cosserat beam (the paper's Sections 5.3-5.4).

The beam becomes a chain of N rigid segments of length h = l / N. Segment k occupies
``[X_k, X_k + h]``, ``X_k = k h``; its frame is the cross-section frame at its start. Segment k
is joined to its predecessor by a *strain joint* at the node ``X_k`` whose coordinates are the
free strain components and whose relative transformation is the exact SE(3) exponential
``exp(L_k (xi - xi0))`` of the strain over the length ``L_k`` the node stands for, after the
rigid translation by h (the straight rest part): the discrete beam is a polygon whose joints
bend, twist, stretch and shear it, with no small-angle approximation.

Second-order placement (docs/physics.md#geometrically-exact-discretization): node k stands for the strain of
``[X_k - h/2, X_k + h/2]`` (``L_k = h``) except the root node at a clamp, which stands for
``[0, h/2]`` (``L_0 = h/2``, i.e. twice the stiffness). A free end (no joint) carries no elastic strain
over its last half segment, which is exact where the internal wrench vanishes there; its rest
deformation (pre-curved beams) is applied by :func:`beam_shape` to the tip frame. A rigid
body welded to the tip gets a tip strain joint at ``X = l`` standing for ``[l - h/2, l]``.

Joint coordinates are strain deviations ``q = (xi - xi_rest)`` averaged over the node's
interval (1/m for curvatures, dimensionless for stretch and shear); the rheology gives the
joint its passive stiffness ``E^T (int K dX) E`` and damping ``E^T (int C dX) E``, with E the
columns of the free components.
"""

from dataclasses import dataclass, replace

import numpy as np

from softloco.bodies.beam import STRAIGHT
from softloco.errors import ModelError, field_error
from softloco.model.builder import translation
from softloco.model.inertia import RigidInertia
from softloco.model.joints import JOINT_FIXED, ExponentialJoint
from softloco.model.points import PointSet, gauss_legendre
from softloco.validation import as_rigid_transform


@dataclass(frozen=True)
class GeometricallyExact:
    """Discretization choice: ``segments`` rigid segments, ``gauss_points`` material points per
    segment for distributed loads (the paper uses 6), ``inertia_points`` Gauss points per
    segment to integrate the segment inertias."""

    segments: int = 20
    gauss_points: int = 6
    inertia_points: int = 8

    def __post_init__(self):
        for name in ("segments", "gauss_points", "inertia_points"):
            value = getattr(self, name)
            if not isinstance(value, int | np.integer) or value < 1:
                raise field_error(ModelError, name, value, "must be an integer >= 1")

    def add_to(self, builder, name, beam, parent, placement):
        """Add ``beam`` to ``builder`` as segments ``name[k]`` on strain joints
        ``name.strain[k]`` clamped to ``parent`` at ``placement`` (``parent=None``: the first
        segment is the free reference body); returns its :class:`BeamLayout`."""
        n, points = self.segments, self.inertia_points
        h = beam.length / n
        segments, joints, abscissae, lengths = [], [], [], []
        step = translation((h, 0.0, 0.0))
        for k in range(n):
            segment = f"{name}[{k}]"
            inertia = segment_inertia(beam, k * h, h, points)
            if k == 0 and parent is None:
                builder.add_base(segment, inertia)
            else:
                low = max(k * h - 0.5 * h, 0.0)
                joint_name = f"{name}.strain[{k}]"
                builder.add_body(segment, segments[-1] if k else parent,
                                 strain_joint(beam, low, k * h + 0.5 * h, points), inertia,
                                 placement=step if k else placement, joint_name=joint_name)
                joints.append(joint_name)
                abscissae.append(k * h)
                lengths.append(k * h + 0.5 * h - low)
            segments.append(segment)
        layout = BeamLayout(name, beam, self, tuple(segments), tuple(joints), tuple(abscissae),
                            tuple(lengths), h)
        segment, X, weight = layout.material_points()
        offsets = X - segment * h
        placement = np.tile(np.eye(4), (X.size, 1, 1))
        placement[:, 0, 3] = offsets
        builder.add_point_set(PointSet.line(
            name, "beam", [segments[k] for k in segment], placement, X, weight, step,
            beam.length, end_body=segments[-1], section=beam.section))
        return layout


def segment_inertia(beam, start, h, points):
    """Inertia of the rigid segment ``[start, start + h]`` in its frame at ``start``.

    Mass ``int rho A``, centre of mass on the axis, rotational inertia about the centre of mass
    ``int rho (diag(I_n + I_a, I_n, I_a) + A (X - c)^2 diag(0, 1, 1)) dX``.
    """
    X, w = gauss_legendre(start, start + h, points)
    p = beam.section.properties(X)
    rho = beam.density
    mass = np.sum(w * rho * p.area)
    c = np.sum(w * rho * p.area * (X - start)) / mass
    arm = (X - start - c) ** 2
    J = np.diag([
        np.sum(w * rho * p.polar),
        np.sum(w * rho * (p.I_n + p.area * arm)),
        np.sum(w * rho * (p.I_a + p.area * arm)),
    ])
    return RigidInertia(mass, (c, 0.0, 0.0), J)


def strain_joint(beam, low, high, points):
    """The exponential joint standing for the strain of ``[low, high]``.

    Basis ``L E`` (L = high - low), offset ``int (xi_rest - xi0) dX``, stiffness
    ``E^T diag(int K dX) E`` and damping ``E^T diag(int C dX) E``.
    """
    X, w = gauss_legendre(low, high, points)
    free = beam.free_strains
    E = np.eye(6)[:, free]
    stiffness = w @ beam.section_stiffness(X)
    damping = w @ beam.section_damping(X)
    offset = w @ (beam.rest_strain_at(X) - STRAIGHT)
    return ExponentialJoint(
        (high - low) * E, offset,
        stiffness=np.diag(stiffness[free]), damping=np.diag(damping[free]),
    )


@dataclass(frozen=True)
class BeamLayout:
    """Where a discretized beam sits in the model.

    Attributes
    ----------
    name : str
    beam : Beam
    discretization : GeometricallyExact
    segment_bodies : tuple of str
        Body names of the segments, root first.
    joint_names : tuple of str
        Names of the strain joints (root first; the tip joint, if any, is added last).
    joint_abscissae : tuple of float
        Node X of each strain joint, m.
    joint_lengths : tuple of float
        L_k of each strain joint, m.
    h : float
        Segment length, m.
    """

    name: str
    beam: object
    discretization: GeometricallyExact
    segment_bodies: tuple
    joint_names: tuple
    joint_abscissae: tuple
    joint_lengths: tuple
    h: float

    def tip_attachment(self, joint, placement, joint_name):
        """Where a body (or beam, ``joint`` None) attached at this beam's tip hangs:
        ``(parent body, joint, placement, layout)``. A ``FixedJoint`` with no placement becomes
        the beam's tip strain joint, standing for [l - h/2, l], called ``joint_name``; the
        layout returned then lists it (this one is unchanged)."""
        tip, layout = translation((self.h, 0.0, 0.0)), self
        if joint is not None and joint.kind == JOINT_FIXED and placement is None:
            length = self.beam.length
            joint = strain_joint(self.beam, length - 0.5 * self.h, length,
                                 self.discretization.inertia_points)
            layout = replace(self, joint_names=(*self.joint_names, joint_name),
                             joint_abscissae=(*self.joint_abscissae, length),
                             joint_lengths=(*self.joint_lengths, 0.5 * self.h))
        elif placement is not None:
            tip = tip @ as_rigid_transform(placement, f"placement of {joint_name!r}", ModelError)
        return self.segment_bodies[-1], joint, tip, layout

    def segment_of(self, X):
        """Index of the segment holding abscissa X and the offset X - X_k along its axis."""
        X = np.asarray(X, dtype=float)
        # a node X_k = k h belongs to segment k even when X / h rounds to just below k
        k = np.floor(X / self.h + 1e-9).astype(int)
        k = np.clip(k, 0, len(self.segment_bodies) - 1)
        return k, X - k * self.h

    def material_points(self, gauss_points=None):
        """Gauss points per segment (``gauss_points``, default the discretization's): segment
        index (n,), abscissa X (n,) m and weight (n,) m."""
        n = self.discretization.gauss_points if gauss_points is None else gauss_points
        segments, abscissae, weights = [], [], []
        for k in range(len(self.segment_bodies)):
            X, w = gauss_legendre(k * self.h, (k + 1) * self.h, n)
            segments.append(np.full(n, k))
            abscissae.append(X)
            weights.append(w)
        return np.concatenate(segments), np.concatenate(abscissae), np.concatenate(weights)
