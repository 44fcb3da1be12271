"""Material points: where the loads of the environment act on the bodies of a model.

Every body that meets a fluid, the air or the ground carries *material points*: the sections of
a line along the body (an elongated body, a lifting surface, a beam), or explicit points with
weights. A point has a frame (its cross-section frame ``(s, n, a)`` for a line of sections, with
``s`` along the line) and a quadrature weight: the length (m) it stands for on a line, or any
weight the user gives explicit points. A load computes, at every point, a wrench *density* in
the point frame about the point (per unit length on a line) and, optionally, an added inertia
density; :mod:`softloco.dynamics.points` integrates them onto the bodies and the modes.

Where the points come from:

* a rigid body declares them, ``ModelBuilder.add_body(..., points=ElongatedBody(...))`` or
  ``LiftingSurface(...)`` or ``PointCloud(...)``;
* a geometrically exact beam: the Gauss points of its segments (``gauss_points`` per segment);
* a floating-frame beam: its ``load_points`` Gauss points, whose sections move with the modes.

A line of sections also has an *end point*, the section at its far end (X = length), where
end loads act (the wake wrench of elongated-body theory). End points carry the weight 1: a
load there is a wrench, not a density.

The compiled form is :class:`PointTable` (``Model.point_table``); ``Model.point_sets`` maps
each set's name (the body's or the beam's) to its :class:`PointSet`.
"""

import functools
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from softloco.errors import ModelError, field_error
from softloco.validation import as_float_array, as_rigid_transform


@functools.lru_cache(maxsize=64)
def _unit_gauss_legendre(n):
    """The n-point Gauss-Legendre rule on [-1, 1], read-only (NumPy's ``leggauss`` costs about
    90 us, and a model asks for the same rule once per segment)."""
    x, w = np.polynomial.legendre.leggauss(n)
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w


def gauss_legendre(a, b, n):
    """Abscissae and weights (n,) of the n-point Gauss-Legendre rule on [a, b]."""
    x, w = _unit_gauss_legendre(n)
    return 0.5 * (b - a) * x + 0.5 * (a + b), 0.5 * (b - a) * w


def composite_gauss(length, intervals, points):
    """Abscissae and weights (intervals * points,) of ``points``-point Gauss rules on
    ``intervals`` equal sub-intervals of [0, length] (m)."""
    h = length / intervals
    parts = [gauss_legendre(k * h, (k + 1) * h, points) for k in range(intervals)]
    return (np.concatenate([X for X, _ in parts]), np.concatenate([w for _, w in parts]))


def _count(value, field):
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise field_error(ModelError, field, value, "must be an integer >= 1")
    return int(value)


def _frame(frame, field):
    return np.eye(4) if frame is None else as_rigid_transform(frame, field, ModelError)


def _translations(frame, X):
    """(n, 4, 4): ``frame`` translated by X[i] along its own x axis."""
    out = np.tile(frame, (X.size, 1, 1))
    out[:, :3, 3] += X[:, None] * frame[:3, 0]
    return out


@dataclass(frozen=True)
class ElongatedBody:
    """A rigid elongated body: a line of cross-sections along the x axis of ``frame``.

    Parameters
    ----------
    length : float              from X = 0 (the origin of ``frame``) to X = length (m).
    section : object, optional  its cross-sections, e.g. an ``EllipticSection`` (what
                                elongated-body hydrodynamics and drag need).
    frame : (4, 4), optional    the section frame at X = 0 in the body frame (identity: the
                                body's x axis is the line).
    points, intervals : int     ``points`` Gauss points on each of ``intervals`` equal parts.
    """

    length: float
    section: object = None
    frame: object = None
    points: int = 6
    intervals: int = 1

    def point_set(self, name, body):
        if not np.isfinite(self.length) or self.length <= 0.0:
            raise field_error(ModelError, f"length of the points of body {name!r}", self.length,
                              "must be finite and > 0 (m)")
        frame = _frame(self.frame, f"frame of the points of body {name!r}")
        X, w = composite_gauss(float(self.length), _count(self.intervals, "intervals"),
                               _count(self.points, "points"))
        return PointSet.line(name, "rigid", body, _translations(frame, X), X, w,
                             _translations(frame, np.array([float(self.length)]))[0],
                             float(self.length), section=self.section)


@dataclass(frozen=True)
class LiftingSurface:
    """A rigid lifting surface (a flat plate): a line of blade sections along the x axis of
    ``frame`` from its leading edge, X in [0, span].

    ``chord`` (m) is a number or a callable ``chord(X) -> (n,)``; ``frame``, ``points`` and
    ``intervals`` as in :class:`ElongatedBody`. Quasi-steady aerodynamics reads the chord from
    here when it is given none.
    """

    span: float
    chord: object
    frame: object = None
    points: int = 6
    intervals: int = 1

    def point_set(self, name, body):
        line = ElongatedBody(self.span, None, self.frame, self.points, self.intervals)
        return replace(line.point_set(name, body), chord=self.chord)


@dataclass(frozen=True)
class PointCloud:
    """Explicit material points of a rigid body: ``positions`` (n, 3) in the body frame (m),
    ``weights`` (n,) > 0 (the factor each point's density is multiplied by), and optional
    ``frames`` (n, 3, 3) rotations of the point frames in the body axes (default: the body's)."""

    positions: object
    weights: object
    frames: object = None

    def point_set(self, name, body):
        positions = np.asarray(self.positions, dtype=float)
        if positions.ndim != 2 or positions.shape[1] != 3 or positions.shape[0] == 0:
            raise field_error(ModelError, f"positions of the points of body {name!r}",
                              self.positions, "must be an (n, 3) array with n >= 1 (m)")
        n = positions.shape[0]
        positions = as_float_array(positions, (n, 3), f"positions of the points of body {name!r}",
                                   ModelError)
        weights = as_float_array(self.weights, (n,), f"weights of the points of body {name!r}",
                                 ModelError)
        placement = np.tile(np.eye(4), (n, 1, 1))
        placement[:, :3, 3] = positions
        if self.frames is not None:
            rotations = as_float_array(self.frames, (n, 3, 3),
                                       f"frames of the points of body {name!r}", ModelError)
            for k in range(n):
                pose = np.eye(4)
                pose[:3, :3] = rotations[k]
                as_rigid_transform(pose, f"frames[{k}] of the points of body {name!r}",
                                   ModelError)
            placement[:, :3, :3] = rotations
        return PointSet(name, "rigid", (body,) * n, placement, np.zeros(n), weights)


@dataclass(frozen=True)
class PointSet:
    """The material points of one body or beam, before compilation.

    name : str              the body's or beam's name (the loads name their points by it).
    kind : str              "rigid" (points fixed on a rigid body), "beam" (on the segments of a
                            geometrically exact beam) or "modal" (sections of a modal body).
    bodies : tuple of str   the body carrying each point (n,).
    placement : (n, 4, 4)   point frame in its body frame (modal: the section at rest).
    abscissa : (n,)         X along the line (m); zeros for a point cloud.
    weight : (n,)           quadrature weights (m on a line).
    shapes : (n, 2, 3, ne) or None   modal shapes Phi_d, Phi_r at the points (modal only).
    end : tuple or None     ``(body, placement (4, 4), X, shapes (2, 3, ne) or None)`` of the
                            end section X = length of a line.
    length : float or None  of a line (m).
    section, chord :        the line's cross-sections and chord (None when not given).
    """

    name: str
    kind: str
    bodies: tuple
    placement: np.ndarray
    abscissa: np.ndarray
    weight: np.ndarray
    shapes: object = None
    end: object = None
    length: object = None
    section: object = None
    chord: object = None

    @classmethod
    def line(cls, name, kind, bodies, placement, X, weight, end_placement, length, *,
             end_body=None, shapes=None, end_shapes=None, section=None, chord=None):
        """A line of sections: ``bodies`` one name or one per point."""
        n = X.size
        bodies = (bodies,) * n if isinstance(bodies, str) else tuple(bodies)
        end_body = bodies[-1] if end_body is None else end_body
        return cls(name, kind, bodies, placement, X, weight, shapes,
                   (end_body, end_placement, float(length), end_shapes), float(length),
                   section, chord)

    def check(self):
        """Refuse non-positive or non-finite weights (ModelError naming the set and the point)."""
        bad = ~np.isfinite(self.weight) | (self.weight <= 0.0)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise field_error(ModelError, f"weights of the points of {self.name!r}",
                              self.weight.tolist(), f"must be finite and > 0 (point {k})")
        return self

    @property
    def count(self):
        """Number of quadrature points (the end point not included)."""
        return self.weight.size


class PointTable(NamedTuple):
    """All material points of a model in flat arrays (what the compiled point stage reads).

    Point sets are stored one after the other, each as its quadrature points followed by its end
    point (if it has one). np points in all, NE the largest mode count of the model (0 without
    modal bodies).

    body : (np,) int64          body carrying the point.
    placement : (np, 4, 4)      point frame in the body frame (rigid and beam points).
    abscissa : (np,)            X (m): where modal points sit along their body.
    weight : (np,)              quadrature weight (1 at end points).
    shapes : (np, 2, 3, NE)     Phi_d, Phi_r at modal points (zeros elsewhere).
    """

    body: np.ndarray
    placement: np.ndarray
    abscissa: np.ndarray
    weight: np.ndarray
    shapes: np.ndarray


@dataclass(frozen=True)
class CompiledPointSet:
    """Where one :class:`PointSet` sits in the :class:`PointTable`: quadrature points
    ``first .. first + count - 1``, end point ``end`` (-1 without), and the set itself."""

    points: PointSet
    first: int
    count: int
    end: int

    @property
    def name(self):
        return self.points.name


def compile_point_table(point_sets, body_index, max_modes):
    """The :class:`PointTable` of ``point_sets`` (sequence of PointSet) and ``{name:
    CompiledPointSet}``; ``body_index(name) -> int``, ``max_modes`` the model's NE."""
    bodies, placement, abscissa, weight, shapes, compiled = [], [], [], [], [], {}
    first = 0

    def add(body, pose, X, w, modes):
        bodies.append(body_index(body))
        placement.append(pose)
        abscissa.append(X)
        weight.append(w)
        block = np.zeros((2, 3, max_modes))
        if modes is not None:
            block[:, :, :modes.shape[-1]] = modes
        shapes.append(block)

    for points in point_sets:
        points.check()
        for k in range(points.count):
            add(points.bodies[k], points.placement[k], points.abscissa[k], points.weight[k],
                None if points.shapes is None else points.shapes[k])
        end = -1
        if points.end is not None:
            end_body, end_pose, end_X, end_shapes = points.end
            add(end_body, end_pose, end_X, 1.0, end_shapes)
            end = first + points.count
        compiled[points.name] = CompiledPointSet(points, first, points.count, end)
        first += points.count + (points.end is not None)
    n = len(bodies)
    table = PointTable(
        np.array(bodies, dtype=np.int64),
        np.array(placement, dtype=float).reshape(n, 4, 4),
        np.array(abscissa, dtype=float),
        np.array(weight, dtype=float),
        np.array(shapes, dtype=float).reshape(n, 2, 3, max_modes),
    )
    for array in table:
        array.setflags(write=False)
    return table, compiled
