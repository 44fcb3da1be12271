"""Numerical modes: the clamped modes of a beam computed from its geometrically exact
discretization, as a tabulated basis for a floating-frame body (removes the paper's
restriction to beams with analytic modes)."""

import numpy as np
from scipy.interpolate import CubicSpline

from softloco.bodies.gea import GeometricallyExact
from softloco.bodies.modes import TabulatedModes
from softloco.bodies.readout import beam_shape
from softloco.dynamics.statics import natural_frequencies
from softloco.errors import ModelError, field_error
from softloco.model import ModelBuilder, RigidInertia
from softloco.spatial.lie import log_so3
from softloco.state import State


def NumericalModes(beam, count, segments=100):
    """The first ``count`` clamped modes of ``beam`` computed from its geometrically exact
    discretization (``segments`` segments), linearized about rest (generalized eigenproblem of
    the joint-space stiffness and mass), as a :class:`TabulatedModes` basis.

    Each eigenvector's section displacements and rotations at the nodes are the mode's
    ``Phi_d`` and ``Phi_r``; each mode is normalised to a unit largest nodal value.
    """
    if not isinstance(count, int | np.integer) or count < 1:
        raise field_error(ModelError, "count", count, "must be an integer >= 1")
    builder = ModelBuilder(gravity=(0.0, 0.0, 0.0))
    builder.add_base("clamp", RigidInertia(1.0, rotational_inertia=np.eye(3)))
    builder.add_beam("beam", beam, parent="clamp", discretization=GeometricallyExact(segments))
    model = builder.build()
    if count > model.nv:
        raise field_error(ModelError, "count", count, f"at most {model.nv} for this beam")
    _, modes = natural_frequencies(model, count=count)
    X, displacement, rotation = _nodal_motion(model, modes)
    scale = np.maximum(np.abs(displacement).max(axis=(0, 1)),
                       np.abs(rotation).max(axis=(0, 1)) * beam.length)
    return TabulatedModes(X, displacement / scale, rotation / scale)


def _nodal_motion(model, modes, step=1e-7):
    """Section displacements and rotations (m, 3, ne) at the nodes and the tip for unit modal
    amplitudes (central differences of the beam shape along each mode).

    Displacements are those of the polygon's vertices. Segment k's orientation is the section
    rotation at its midpoint ``X_k + h/2`` (the root joint stands for [0, h/2], joint k for
    [X_k - h/2, X_k + h/2]); the rotations at the nodes are interpolated from those midpoint
    values, with zero at the clamp and the last segment's value at the free tip.
    """
    def shape(q):
        return beam_shape(model, State(np.eye(4), np.zeros(6), q, np.zeros(model.nv)), "beam")

    rest = shape(np.zeros(model.nv))
    h = model.beams["beam"].h
    segments = rest.X.size - 1
    X_rotation = np.concatenate(([0.0], (np.arange(segments) + 0.5) * h, [rest.X[-1]]))
    displacement = np.empty((rest.X.size, 3, modes.shape[1]))
    rotation = np.empty_like(displacement)
    for k in range(modes.shape[1]):
        plus, minus = shape(step * modes[:, k]), shape(-step * modes[:, k])
        displacement[:, :, k] = (plus.positions - minus.positions) / (2 * step)
        segment_rotation = np.array([
            minus.frames[n, :3, :3] @ log_so3(minus.frames[n, :3, :3].T @ plus.frames[n, :3, :3])
            for n in range(segments)
        ]) / (2 * step)
        samples = np.vstack((np.zeros(3), segment_rotation, segment_rotation[-1]))
        rotation[:, :, k] = CubicSpline(X_rotation, samples, axis=0)(rest.X)
    return rest.X, displacement, rotation
