"""Ambient flows: the velocity field of the fluid without the body, in world axes.

A flow is an :class:`AmbientFlow`: ``evaluate(points, t)`` gives, at world points (n, 3) (m) and
time t (s), a :class:`FlowSample` with the velocity, its spatial gradient and its partial time
derivative. The fluid particles' (material) acceleration is
``FlowSample.material_acceleration = dv/dt + (grad v) v``.

Flows provided:

- :class:`UniformFlow`: a uniform steady stream.
- :class:`KarmanVortexStreet`: the paper's von Karman street (eq. 38, Sect. 8) with the
  corrections A1-A4 of docs/physics.md#vortex-street, analytic derivatives, a Numba kernel.
- :class:`CallableFlow`: a user's velocity function; missing derivatives by central differences.
- :class:`GriddedFlow`: gridded velocity data (2D or 3D, steady or unsteady) interpolated by a
  tensor-product cubic spline whose derivatives are exact derivatives of the interpolant.

Compiled evaluation: the uniform, street and gridded flows (:func:`compilable`) are rows of a
:class:`FlowTable` (:func:`flow_table`), arrays whose Numba type is the same for every mix of
flows, and :func:`flow_into` evaluates a row inside Numba-compiled code. Their ``evaluate`` calls
:func:`flow_into` on the flow's own one-row table: one implementation for Python and compiled
callers.
"""

import math
import operator
from typing import NamedTuple

import numba
import numpy as np
import scipy.interpolate

from softloco.errors import FlowDomainError, ModelError, StateError, field_error
from softloco.validation import as_float_array


class FlowSample(NamedTuple):
    """Flow at n points, world axes.

    velocity : (n, 3)           v (m/s).
    gradient : (n, 3, 3)        ``gradient[k, a, b] = d v_a / d x_b`` (1/s).
    time_derivative : (n, 3)    partial dv/dt at fixed points (m/s^2).
    """

    velocity: np.ndarray
    gradient: np.ndarray
    time_derivative: np.ndarray

    @property
    def material_acceleration(self):
        """(n, 3) acceleration of the fluid particles, ``dv/dt + (grad v) v`` (m/s^2)."""
        return self.time_derivative + np.einsum("kab,kb->ka", self.gradient, self.velocity)


class AmbientFlow:
    """Base class of ambient flows; subclasses implement :meth:`evaluate`."""

    def evaluate(self, points, t):
        """:class:`FlowSample` at ``points`` (n, 3) world frame (m), time ``t`` (s)."""
        raise NotImplementedError

    def velocity(self, points, t):
        """(n, 3) velocity (m/s) at ``points`` (n, 3)."""
        return self.evaluate(points, t).velocity


def _points(points):
    """``points`` as a finite, C-contiguous (n, 3) float array, or a StateError naming "points"."""
    try:
        shape = np.shape(points)
    except ValueError:
        raise field_error(StateError, "points", points, "must be an (n, 3) array of numbers") from None
    if len(shape) != 2 or shape[1] != 3:
        raise field_error(StateError, "points", points, f"must have shape (n, 3), got {shape}")
    return np.ascontiguousarray(as_float_array(points, shape, "points", StateError, copy=False))


def _number(value, field, error):
    """``value`` as a finite float, or ``error`` naming ``field``."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise field_error(error, field, value, "must be a number") from None
    if not math.isfinite(number):
        raise field_error(error, field, value, "must be finite")
    return number


def _positive(value, field):
    """``value`` as a finite float > 0, or a ModelError naming ``field``."""
    number = _number(value, field, ModelError)
    if number <= 0.0:
        raise field_error(ModelError, field, value, "must be > 0")
    return number


def _parameter(name, doc):
    """Read-only property returning the attribute ``_name``."""
    return property(lambda self: getattr(self, "_" + name), doc=doc)


# --------------------------------------------------------------------------------------------
# Flow tables and their compiled evaluation
# --------------------------------------------------------------------------------------------

FLOW_UNIFORM = 0   # FlowTable.kind of a UniformFlow
FLOW_STREET = 1    # ... of a KarmanVortexStreet
FLOW_GRID = 2      # ... of a GriddedFlow

_SCALARS = 8       # columns of FlowTable.scalars
_GRID_FIELDS = 4   # columns of FlowTable.grid
_LEVELS = 4        # most spline axes of a gridded flow: t, x, y, z


class FlowTable(NamedTuple):
    """nf ambient flows as arrays (float64 / int64, C-contiguous), the input of :func:`flow_into`.

    The Numba type of a table does not depend on its flows or their number, so a compiled
    function taking one compiles once for every mix. Build it with :func:`flow_table`.

    Attributes
    ----------
    kind : (nf,) int64               ``FLOW_UNIFORM``, ``FLOW_STREET`` or ``FLOW_GRID`` of row f.
    scalars : (nf, 8) float64        uniform: the stream's velocity (3,) (m/s, world axes);
                                     street: v_inf, v_c (m/s), r_c^2 (m^2), phase x0 (m);
                                     gridded: unused. Columns beyond them are 0.
    vortex_start : (nf + 1,) int64   row f's vortices are ``vortices[vortex_start[f]:
                                     vortex_start[f + 1]]`` (none unless a street).
    vortices : (V, 3) float64        per vortex: x offset from the street's centre x0 + v_c t (m),
                                     row y (m), strength Gamma_i / 2 pi (m^2/s).
    grid : (nf, 4) int64             gridded: number of space axes (2: x, y; 3: x, y, z),
                                     velocity components (2: in-plane, 3), 1 with a time axis
                                     (0 without), row of the fill flow (-1: none, outside the
                                     grid is an error); other rows: 0, 0, 0, -1.
    axis_start : (nf + 1,) int64     row f's spline axes, in the order (t,) x, y (, z), are
                                     ``axis_start[f] .. axis_start[f + 1] - 1``.
    knot_start : (A + 1,) int64      axis a's knots are ``knots[knot_start[a]:knot_start[a + 1]]``.
    knots : (total,) float64         the cubic B-splines' knots of every axis (s or m), as
                                     ``make_interp_spline`` builds them: m nodes give m + 4 knots
                                     and m B-splines, the grid's extent along the axis is
                                     ``[knots[3], knots[m]]`` of its knots.
    coefficient_start : (nf + 1,) int64  row f's spline coefficients are
                                     ``coefficients[coefficient_start[f]:coefficient_start[f + 1]]``.
    coefficients : (total,) float64  each gridded row's coefficients (m/s), C order of the shape
                                     (B-splines of each axis ..., components).
    """

    kind: np.ndarray
    scalars: np.ndarray
    vortex_start: np.ndarray
    vortices: np.ndarray
    grid: np.ndarray
    axis_start: np.ndarray
    knot_start: np.ndarray
    knots: np.ndarray
    coefficient_start: np.ndarray
    coefficients: np.ndarray


class _Row(NamedTuple):
    """One flow's entries of a :class:`FlowTable` (fields as there)."""

    kind: int
    scalars: tuple = ()
    vortices: np.ndarray = np.zeros((0, 3))
    grid: tuple = (0, 0, 0, -1)
    knots: tuple = ()
    coefficients: np.ndarray = np.zeros(0)


def _starts(counts):
    """(len(counts) + 1,) int64 offsets of consecutive blocks of ``counts`` entries."""
    return np.concatenate(([0], np.cumsum(counts, dtype=np.int64)))


def _table(flows):
    """:class:`FlowTable` whose row f is ``flows[f]``; fill flows of gridded rows take rows after.

    A fill that is already a row (the same object) is not repeated. The flows are not checked
    (:func:`flow_table` does); a fill that is not :func:`compilable` is left out (fill row -1).
    """
    rows = list(flows)

    def row_of(fill):
        for f, flow in enumerate(rows):
            if flow is fill:
                return f
        rows.append(fill)
        return len(rows) - 1

    entries = []
    while len(entries) < len(rows):   # rows grows while the fills are added
        entries.append(rows[len(entries)]._row(row_of))
    scalars = np.zeros((len(entries), _SCALARS))
    for f, entry in enumerate(entries):
        scalars[f, :len(entry.scalars)] = entry.scalars
    axes = [knots for entry in entries for knots in entry.knots]
    return FlowTable(
        kind=np.array([entry.kind for entry in entries], dtype=np.int64),
        scalars=scalars,
        vortex_start=_starts([len(entry.vortices) for entry in entries]),
        vortices=np.concatenate([np.zeros((0, 3))] + [entry.vortices for entry in entries]),
        grid=np.array([entry.grid for entry in entries], dtype=np.int64).reshape(-1, _GRID_FIELDS),
        axis_start=_starts([len(entry.knots) for entry in entries]),
        knot_start=_starts([len(knots) for knots in axes]),
        knots=np.concatenate([np.zeros(0)] + axes),
        coefficient_start=_starts([entry.coefficients.size for entry in entries]),
        coefficients=np.concatenate([np.zeros(0)] + [entry.coefficients for entry in entries]),
    )


def compilable(flow):
    """True when ``flow`` can be a row of a :class:`FlowTable`.

    That is a :class:`UniformFlow`, a :class:`KarmanVortexStreet` or a :class:`GriddedFlow`
    whose fill is None or compilable; not a :class:`CallableFlow` nor any subclass (which may
    evaluate differently).
    """
    kind = type(flow)
    if kind is GriddedFlow:
        return flow._fill is None or compilable(flow._fill)
    return kind is UniformFlow or kind is KarmanVortexStreet


def flow_table(flows):
    """:class:`FlowTable` of ``flows`` (a sequence of :func:`compilable` flows): row f is flows[f].

    The fill flows of gridded flows take the rows after ``len(flows)`` (or the row of the same
    object among ``flows``). A flow that is not compilable is a ModelError naming "flow".
    """
    flows = list(flows)
    for flow in flows:
        if not compilable(flow):
            raise field_error(ModelError, "flow", flow,
                              "must be a UniformFlow, a KarmanVortexStreet or a GriddedFlow whose "
                              "fill is None or one of them, to be evaluated in compiled code")
    return _table(flows)


def empty_flow_table():
    """A :class:`FlowTable` of no flows (nf = 0), of the same Numba type as every other."""
    return _table(())


def _sample(table, points, t):
    """:class:`FlowSample` of row 0 of ``table`` at ``points`` (n, 3) (m), time ``t`` (s)."""
    n = points.shape[0]
    sample = FlowSample(np.empty((n, 3)), np.empty((n, 3, 3)), np.empty((n, 3)))
    flow_into(table, 0, points, t, *sample)
    return sample


@numba.njit(cache=True, inline="always")
def _planar_into(k, u, v, w, ux, uy, vx, speed, velocity, gradient, rate):
    """Writes at point k the velocity (u, v, w), the gradient of an in-plane, divergence-free
    field that does not depend on z (du/dx = ux, du/dy = uy, dv/dx = vx, dv/dy = -ux) and the
    rate -speed dv/dx of a field translating at ``speed`` along x."""
    velocity[k, 0], velocity[k, 1], velocity[k, 2] = u, v, w
    gradient[k, 0, 0], gradient[k, 0, 1], gradient[k, 0, 2] = ux, uy, 0.0
    gradient[k, 1, 0], gradient[k, 1, 1], gradient[k, 1, 2] = vx, -ux, 0.0
    gradient[k, 2, 0], gradient[k, 2, 1], gradient[k, 2, 2] = 0.0, 0.0, 0.0
    rate[k, 0], rate[k, 1], rate[k, 2] = 0.0 - speed * ux, 0.0 - speed * vx, 0.0


@numba.njit(cache=True, inline="always")
def _uniform_into(table, r, k, velocity, gradient, rate):
    """Uniform row r at point k."""
    scalars = table.scalars
    _planar_into(k, scalars[r, 0], scalars[r, 1], scalars[r, 2], 0.0, 0.0, 0.0, 0.0, velocity,
                 gradient, rate)


# error_model="numpy" drops the division-by-zero check (r_c > 0 keeps s > 0); "reassoc" lets
# LLVM vectorize the sums over the vortices (contiguous copies of their x, y and strength),
# "contract" fuse multiply-adds.
@numba.njit(cache=True, error_model="numpy", fastmath={"contract", "reassoc"})
def _street_into(table, f, points, t, velocity, gradient, rate):
    """Street row f at ``points`` (n, 3) (m), time t (s): writes velocity, gradient, rate.

    Vortex i sits at (x_i, y_i) with strength g_i = Gamma_i / 2 pi. With (dx, dy) = p - p_i,
    s = dx^2 + dy^2 + r_c^2, a = g_i / s and b = 2 a / s, it adds

        u = -a dy,  v = a dx,
        du/dx = b dx dy = -dv/dy,  du/dy = b dy^2 - a,  dv/dx = a - b dx^2,

    and the rigid translation at v_c gives dv/dt = -v_c dv/dx. Allocates (3, vortices) floats.
    """
    free_stream, speed, core2 = table.scalars[f, 0], table.scalars[f, 1], table.scalars[f, 2]
    shift = table.scalars[f, 3] + speed * t
    first, count = table.vortex_start[f], table.vortex_start[f + 1] - table.vortex_start[f]
    columns = np.empty((3, count))
    for i in range(count):
        columns[0, i] = table.vortices[first + i, 0] + shift
        columns[1, i] = table.vortices[first + i, 1]
        columns[2, i] = table.vortices[first + i, 2]
    xs, ys, strengths = columns[0], columns[1], columns[2]
    for k in range(points.shape[0]):
        x, y = points[k, 0], points[k, 1]
        u = v = ux = uy = vx = 0.0
        for i in range(count):
            dx = x - xs[i]
            dy = y - ys[i]
            q = 1.0 / (dx * dx + dy * dy + core2)
            a = strengths[i] * q
            b = 2.0 * a * q
            u -= a * dy
            v += a * dx
            ux += b * dx * dy
            uy += b * dy * dy - a
            vx += a - b * dx * dx
        _planar_into(k, free_stream + u, v, 0.0, ux, uy, vx, speed, velocity, gradient, rate)


@numba.njit(cache=True, inline="always")
def _cubic_basis(knots, start, count, x, basis, level):
    """The four cubic B-splines of one axis that are non-zero at x, and their derivatives.

    The axis has ``count`` B-splines on the knots ``knots[start:start + count + 4]`` and x lies
    in ``[knots[start + 3], knots[start + count]]``. With i the knot interval of x
    (``knots[start + i] <= x < knots[start + i + 1]``, the last one closed), writes
    ``basis[level, 0, j] = B_{i-3+j}(x)`` and ``basis[level, 1, j] = B'_{i-3+j}(x)``, j = 0..3,
    by the Cox-de Boor recursion (``B'_{j,3} = 3 (B_{j,2} / (t_{j+3} - t_j) - B_{j+1,2} /
    (t_{j+4} - t_{j+1}))``); returns i - 3, the index of the first.
    """
    lo, hi = 3, count - 1
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if knots[start + mid] <= x:
            lo = mid
        else:
            hi = mid - 1
    s = start + lo
    left1, left2, left3 = x - knots[s], x - knots[s - 1], x - knots[s - 2]
    right1, right2, right3 = knots[s + 1] - x, knots[s + 2] - x, knots[s + 3] - x
    temp = 1.0 / (right1 + left1)                   # degree 1: B_{i-1,1}, B_{i,1}
    linear0, linear1 = right1 * temp, left1 * temp
    temp = linear0 / (right1 + left2)               # degree 2: B_{i-2,2}, B_{i-1,2}, B_{i,2}
    quadratic0, saved = right1 * temp, left2 * temp
    temp = linear1 / (right2 + left1)
    quadratic1, quadratic2 = saved + right2 * temp, left1 * temp
    q0 = quadratic0 / (right1 + left3)              # degree 3
    q1 = quadratic1 / (right2 + left2)
    q2 = quadratic2 / (right3 + left1)
    basis[level, 0, 0] = right1 * q0
    basis[level, 0, 1] = left3 * q0 + right2 * q1
    basis[level, 0, 2] = left2 * q1 + right3 * q2
    basis[level, 0, 3] = left1 * q2
    basis[level, 1, 0] = -3.0 * q0
    basis[level, 1, 1] = 3.0 * (q0 - q1)
    basis[level, 1, 2] = 3.0 * (q1 - q2)
    basis[level, 1, 3] = 3.0 * q2
    return lo - 3


@numba.njit(cache=True)
def _axis_knots(table, axis):
    """(first knot's index, number of B-splines) of spline axis ``axis`` of the table."""
    start = table.knot_start[axis]
    return start, table.knot_start[axis + 1] - start - 4


@numba.njit(cache=True)
def _check_time(table, r, t, f):
    """FlowDomainError(f, -1, t) when gridded row r has a time axis that excludes t (s)."""
    if table.grid[r, 2]:
        start, count = _axis_knots(table, table.axis_start[r])
        if not table.knots[start + 3] <= t <= table.knots[start + count]:
            raise FlowDomainError(f, -1, t)


@numba.njit(cache=True)
def _inside(table, r, points, k):
    """Whether point k lies in the box of gridded row r (faces included)."""
    first = table.axis_start[r] + table.grid[r, 2]
    for b in range(table.grid[r, 0]):
        start, count = _axis_knots(table, first + b)
        if not table.knots[start + 3] <= points[k, b] <= table.knots[start + count]:
            return False
    return True


@numba.njit(cache=True)
def _spline_basis(table, r, points, k, t, basis, stride):
    """The B-splines of gridded row r non-zero at point k, time t, per level (t,) x, y (, z).

    Writes ``basis[level]`` (:func:`_cubic_basis`) and ``stride[level]``, the step in
    ``table.coefficients`` between consecutive B-splines of the level, for the row's levels
    (``basis`` (4, 2, 4), ``stride`` (4,) int64); returns the index of the first coefficient.
    """
    timed, levels = table.grid[r, 2], table.axis_start[r + 1] - table.axis_start[r]
    offset, step = table.coefficient_start[r], table.grid[r, 1]
    for level in range(levels - 1, -1, -1):
        start, count = _axis_knots(table, table.axis_start[r] + level)
        x = t if timed and level == 0 else points[k, level - timed]
        stride[level] = step
        offset += _cubic_basis(table.knots, start, count, x, basis, level) * step
        step *= count
    return offset


# The tensor-product sums, one level after the other from the last (z, or y in 2D), four
# B-splines a level: with the trip counts fixed LLVM unrolls them, about 3 times faster than one
# loop over the 4^levels products. Each returns the sum over levels l .. end of the coefficients
# from index o times the B-splines' product, then its derivatives along levels l, l + 1, ...
@numba.njit(cache=True, inline="always")
def _sum1(c, o, stride, basis, l):
    s = stride[l]
    c0, c1, c2, c3 = c[o], c[o + s], c[o + 2 * s], c[o + 3 * s]
    return (c0 * basis[l, 0, 0] + c1 * basis[l, 0, 1] + c2 * basis[l, 0, 2] + c3 * basis[l, 0, 3],
            c0 * basis[l, 1, 0] + c1 * basis[l, 1, 1] + c2 * basis[l, 1, 2] + c3 * basis[l, 1, 3])


@numba.njit(cache=True, inline="always")
def _sum2(c, o, stride, basis, l):
    value = along = inner = 0.0
    for j in range(4):
        f, f1 = _sum1(c, o + j * stride[l], stride, basis, l + 1)
        b, db = basis[l, 0, j], basis[l, 1, j]
        value, along, inner = value + f * b, along + f * db, inner + f1 * b
    return value, along, inner


@numba.njit(cache=True, inline="always")
def _sum3(c, o, stride, basis, l):
    value = along = inner1 = inner2 = 0.0
    for j in range(4):
        f, f1, f2 = _sum2(c, o + j * stride[l], stride, basis, l + 1)
        b, db = basis[l, 0, j], basis[l, 1, j]
        value, along = value + f * b, along + f * db
        inner1, inner2 = inner1 + f1 * b, inner2 + f2 * b
    return value, along, inner1, inner2


@numba.njit(cache=True, inline="always")
def _sum4(c, o, stride, basis, l):
    value = along = inner1 = inner2 = inner3 = 0.0
    for j in range(4):
        f, f1, f2, f3 = _sum3(c, o + j * stride[l], stride, basis, l + 1)
        b, db = basis[l, 0, j], basis[l, 1, j]
        value, along = value + f * b, along + f * db
        inner1, inner2, inner3 = inner1 + f1 * b, inner2 + f2 * b, inner3 + f3 * b
    return value, along, inner1, inner2, inner3


@numba.njit(cache=True)
def _contract(coefficients, offset, stride, basis, levels, components, total):
    """The tensor-product spline ``sum_j c_j prod_l B_{j_l}(x_l)`` and its derivatives.

    Sums over the 4^levels B-splines of :func:`_spline_basis` (``offset``, ``stride``,
    ``basis``) and writes ``total[0, a]``, the value of component a, and ``total[1 + l, a]``, its
    derivative along level l, for a < ``components``.
    """
    for a in range(components):
        o = offset + a
        if levels == 2:
            total[0, a], total[1, a], total[2, a] = _sum2(coefficients, o, stride, basis, 0)
        elif levels == 3:
            total[0, a], total[1, a], total[2, a], total[3, a] = _sum3(coefficients, o, stride,
                                                                       basis, 0)
        else:
            total[0, a], total[1, a], total[2, a], total[3, a], total[4, a] = _sum4(
                coefficients, o, stride, basis, 0)


@numba.njit(cache=True)
def _spline_into(table, r, k, total, velocity, gradient, rate):
    """Writes velocity[k], gradient[k] and rate[k] of gridded row r from ``total``
    (:func:`_contract`); the components and the derivatives the grid lacks are 0."""
    dims, components, timed = table.grid[r, 0], table.grid[r, 1], table.grid[r, 2]
    for a in range(3):
        inside = a < components
        velocity[k, a] = total[0, a] if inside else 0.0
        rate[k, a] = total[1, a] if inside and timed else 0.0
        for b in range(3):
            gradient[k, a, b] = total[1 + timed + b, a] if inside and b < dims else 0.0


@numba.njit(cache=True)
def _grid_into(table, f, points, t, velocity, gradient, rate):
    """:func:`flow_into` for a gridded row f: each point in the first box of the fill chain."""
    _check_time(table, f, t, f)
    basis, stride, total = np.empty((_LEVELS, 2, 4)), np.empty(_LEVELS, np.int64), np.empty((5, 3))
    for k in range(points.shape[0]):
        r = f
        while table.kind[r] == FLOW_GRID and not _inside(table, r, points, k):
            r = table.grid[r, 3]
            if r < 0:
                raise FlowDomainError(f, k, t)
            if table.kind[r] == FLOW_GRID:
                _check_time(table, r, t, f)
        if table.kind[r] == FLOW_GRID:
            offset = _spline_basis(table, r, points, k, t, basis, stride)
            _contract(table.coefficients, offset, stride, basis,
                      table.axis_start[r + 1] - table.axis_start[r], table.grid[r, 1], total)
            _spline_into(table, r, k, total, velocity, gradient, rate)
        elif table.kind[r] == FLOW_UNIFORM:
            _uniform_into(table, r, k, velocity, gradient, rate)
        else:   # a street fill, point by point
            _street_into(table, r, points[k:k + 1], t, velocity[k:k + 1], gradient[k:k + 1],
                         rate[k:k + 1])


@numba.njit(cache=True)
def flow_into(table, f, points, t, velocity, gradient, rate):
    """Flow of row f of ``table`` at ``points`` (n, 3) (world frame, m), time ``t`` (s).

    Overwrites ``velocity`` (n, 3) (m/s), ``gradient`` (n, 3, 3) (``gradient[k, a, b] =
    d v_a / d x_b``, 1/s) and ``rate`` (n, 3) (partial dv/dt at fixed points, m/s^2), world axes.
    Nothing of size n is allocated: the street copies its vortices (3 floats each), a gridded
    flow allocates 51 numbers of scratch. A gridded row raises ``FlowDomainError(f, k, t)`` for a
    point k outside its box that no fill flow covers, and ``FlowDomainError(f, -1, t)`` for a
    time outside its times (or those of a gridded fill that a point needs).
    """
    if table.kind[f] == FLOW_UNIFORM:
        for k in range(points.shape[0]):
            _uniform_into(table, f, k, velocity, gradient, rate)
    elif table.kind[f] == FLOW_STREET:
        _street_into(table, f, points, t, velocity, gradient, rate)
    else:
        _grid_into(table, f, points, t, velocity, gradient, rate)


class UniformFlow(AmbientFlow):
    """A uniform, steady stream ``velocity`` (3,) m/s, world axes (default: fluid at rest)."""

    stream = _parameter("stream", "The stream's velocity (3,) (m/s, world axes), read-only.")

    def __init__(self, velocity=(0.0, 0.0, 0.0)):
        self._stream = as_float_array(velocity, (3,), "velocity", ModelError)
        self._stream.flags.writeable = False
        self._table = _table([self])

    def _row(self, row_of):
        return _Row(FLOW_UNIFORM, scalars=tuple(self._stream))

    def evaluate(self, points, t):
        """:class:`FlowSample` at ``points`` (n, 3) world frame (m), time ``t`` (s)."""
        return _sample(self._table, _points(points), _number(t, "t", StateError))


class KarmanVortexStreet(AmbientFlow):
    """The von Karman vortex street of the dead-fish test (eq. 38, Sect. 8), world axes.

    The street lies in the world (x, y) plane and does not depend on z: the velocity has no z
    component and the gradient's z row and column are zero. The free stream ``free_stream``
    v_inf (m/s) is along +x. Corrected per docs/physics.md#vortex-street:

    - A1: ``spacing`` L (m) is the streamwise spacing between consecutive vortices of one row,
      ``gap`` D (m) the distance between the two rows.
    - A3: vortex i = 0 .. count - 1 sits at
      ``x_i = phase + (i - (count - 1) / 2) L / 2 + v_c t``, ``y_i = centre_y + (-1)^i D / 2``,
      with circulation ``Gamma_i = -(-1)^i Gamma`` (``circulation`` Gamma, m^2/s): the upper
      row turns clockwise, the lower one counter-clockwise, a drag wake with a velocity deficit
      on the centreline (mean ``v_inf - Gamma / L`` there).
    - A2: vortex i induces ``Gamma_i / (2 pi (r_i^2 + r_c^2)) (-(y - y_i), x - x_i)``.
    - A4: ``core_radius`` r_c (m) regularizes the cores, ``r^2 -> r^2 + r_c^2``. Each vortex's
      velocity is still the curl of the stream function ``-Gamma_i / (4 pi) ln(r^2 + r_c^2)``,
      so the field is exactly divergence-free everywhere; its vorticity is
      ``Gamma_i r_c^2 / (pi (r^2 + r_c^2)^2)`` (circulation Gamma_i, peak ``Gamma_i / (pi r_c^2)``
      on the axis, decaying as r^-4), and it differs from the point vortex by a relative
      ``O(r_c^2 / r^2)`` outside the core.

    The street is kinematic: all vortices translate rigidly at the infinite street's speed
    ``vortex_speed`` ``v_c = v_inf - (Gamma / 2L) tanh(pi D / L)``, so the partial time derivative
    is ``dv/dt = -v_c dv/dx``. With ``count`` vortices the street spans about
    ``count L / 4`` on either side of ``phase``; far from its ends it is the infinite street.
    ``evaluate`` is analytic (no finite differences), summed by the compiled :func:`flow_into`.
    """

    free_stream = _parameter("free_stream", "v_inf (m/s), along +x.")
    circulation = _parameter("circulation", "Gamma (m^2/s), magnitude of each vortex's circulation.")
    spacing = _parameter("spacing", "L (m), streamwise spacing of the vortices of one row.")
    gap = _parameter("gap", "D (m), distance between the two rows.")
    count = _parameter("count", "Number of vortices.")
    core_radius = _parameter("core_radius", "r_c (m), core regularization radius.")
    phase = _parameter("phase", "x0 (m): the street's centre is at x0 + v_c t.")
    centre_y = _parameter("centre_y", "y (m) of the street's centreline.")
    vortex_speed = _parameter(
        "vortex_speed", "v_c = v_inf - (Gamma / 2L) tanh(pi D / L) (m/s), speed of the vortices along +x."
    )

    def __init__(self, *, free_stream=0.57, circulation=0.05, spacing=0.208, gap=0.07, count=64,
                 core_radius=0.01, phase=0.0, centre_y=0.0):
        self._free_stream = _positive(free_stream, "free_stream")
        self._circulation = _positive(circulation, "circulation")
        self._spacing = _positive(spacing, "spacing")
        self._gap = _positive(gap, "gap")
        self._core_radius = _positive(core_radius, "core_radius")
        self._phase = _number(phase, "phase", ModelError)
        self._centre_y = _number(centre_y, "centre_y", ModelError)
        try:
            self._count = operator.index(count)
        except TypeError:
            raise field_error(ModelError, "count", count, "must be an integer >= 1") from None
        if self._count < 1:
            raise field_error(ModelError, "count", count, "must be an integer >= 1")
        self._vortex_speed = self._free_stream - self._circulation / (2.0 * self._spacing) * math.tanh(
            math.pi * self._gap / self._spacing
        )
        index = np.arange(self._count)
        sign = np.where(index % 2 == 0, 1.0, -1.0)  # (-1)^i
        self._offsets = (index - (self._count - 1) / 2.0) * (self._spacing / 2.0)
        self._rows = self._centre_y + sign * (self._gap / 2.0)
        self._circulations = -sign * self._circulation
        self._table = _table([self])

    def _row(self, row_of):
        strengths = self._circulations / (2.0 * math.pi)
        return _Row(FLOW_STREET, (self._free_stream, self._vortex_speed, self._core_radius**2, self._phase),
                    vortices=np.column_stack((self._offsets, self._rows, strengths)))

    @property
    def passage_frequency(self):
        """omega_s = 2 pi v_c / L (rad/s), the angular frequency of the vortices' passage."""
        return 2.0 * math.pi * self._vortex_speed / self._spacing

    @property
    def period(self):
        """L / v_c (s), the time between two passages of vortices of one row at a fixed point."""
        return self._spacing / self._vortex_speed

    def vortices(self, t):
        """Positions (count, 2) (world x, y, m) and circulations (count,) (m^2/s) at time t (s)."""
        t = _number(t, "t", StateError)
        x = self._offsets + (self._phase + self._vortex_speed * t)
        return np.column_stack((x, self._rows)), self._circulations.copy()

    def evaluate(self, points, t):
        """:class:`FlowSample` at ``points`` (n, 3) world frame (m), time ``t`` (s)."""
        return _sample(self._table, _points(points), _number(t, "t", StateError))


# Central difference step, relative to the length or time scale: about the cube root of the
# machine epsilon, which balances the truncation error (h / scale)^2 and the rounding error
# eps scale / h, both near 4e-11 relative for a field varying on that scale.
_RELATIVE_STEP = 6e-6


class CallableFlow(AmbientFlow):
    """A flow given by the user's functions of world points (n, 3) (m) and time t (s).

    ``velocity(points, t)`` returns (n, 3) (m/s). The optional ``gradient(points, t)`` returns
    (n, 3, 3) with ``gradient[k, a, b] = d v_a / d x_b`` (1/s) and ``time_derivative(points, t)``
    returns (n, 3), the partial dv/dt at fixed points (m/s^2). The functions must not modify
    ``points``; their outputs are checked for shape and finiteness.

    A missing derivative is the central difference of ``velocity`` with the step
    ``h = 6e-6 length_scale`` (m) in each world axis, or ``h_t = 6e-6 time_scale`` (s) in time
    (6 or 2 more calls of ``velocity``). The scales are those on which the flow varies: the
    error is then about ``4e-11`` relative. The defaults (0.01 m, 0.01 s, steps of 6e-8) keep it
    below ~1e-8 for flows varying on scales from about 1 mm (1 ms) to 1 m (1 s). The step
    actually taken, ``(x + h) - (x - h)``, is used, so far from the origin the quotient stays
    exact in the rounded coordinates.
    """

    def __init__(self, velocity, gradient=None, time_derivative=None, *, length_scale=0.01,
                 time_scale=0.01):
        functions = (("velocity", velocity), ("gradient", gradient),
                     ("time_derivative", time_derivative))
        for field, function in functions:
            if (function is not None or field == "velocity") and not callable(function):
                raise field_error(ModelError, field, function, "must be a callable f(points, t)")
        self._velocity, self._gradient, self._time_derivative = velocity, gradient, time_derivative
        self.length_step = _RELATIVE_STEP * _positive(length_scale, "length_scale")
        self.time_step = _RELATIVE_STEP * _positive(time_scale, "time_scale")

    @staticmethod
    def _call(function, field, points, t, shape):
        """``function(points, t)`` checked to be a finite array of ``shape``."""
        return as_float_array(function(points, t), shape, f"{field}(points, t)", ModelError)

    def evaluate(self, points, t):
        """:class:`FlowSample` at ``points`` (n, 3) world frame (m), time ``t`` (s)."""
        points = _points(points)
        t = _number(t, "t", StateError)
        n = points.shape[0]
        velocity = self._call(self._velocity, "velocity", points, t, (n, 3))
        if self._gradient is not None:
            gradient = self._call(self._gradient, "gradient", points, t, (n, 3, 3))
        else:
            gradient = np.empty((n, 3, 3))
            for b in range(3):
                plus, minus = points.copy(), points.copy()
                plus[:, b] += self.length_step
                minus[:, b] -= self.length_step
                difference = (self._call(self._velocity, "velocity", plus, t, (n, 3))
                              - self._call(self._velocity, "velocity", minus, t, (n, 3)))
                gradient[:, :, b] = difference / (plus[:, b] - minus[:, b])[:, None]
        if self._time_derivative is not None:
            time_derivative = self._call(self._time_derivative, "time_derivative", points, t, (n, 3))
        else:
            later, earlier = t + self.time_step, t - self.time_step
            time_derivative = (self._call(self._velocity, "velocity", points, later, (n, 3))
                               - self._call(self._velocity, "velocity", points, earlier, (n, 3))
                               ) / (later - earlier)
        return FlowSample(velocity, gradient, time_derivative)


def _axis(values, field):
    """A grid axis: finite, strictly increasing, at least 4 nodes (a cubic spline), or ModelError."""
    try:
        axis = np.array(values, dtype=float)
    except (TypeError, ValueError):
        axis = np.zeros(0)
    if axis.ndim != 1 or axis.size < 4 or not np.all(np.isfinite(axis)) or np.any(np.diff(axis) <= 0.0):
        raise field_error(ModelError, field, values,
                          "must be a finite, strictly increasing 1D array of at least 4 nodes")
    return axis


class GriddedFlow(AmbientFlow):
    """Velocity data on a rectilinear grid of world points, interpolated by a cubic spline.

    Axes (strictly increasing, at least 4 nodes each): ``x`` (nx,), ``y`` (ny,) (m), optional
    ``z`` (nz,) (m) and optional ``times`` (nt,) (s). ``velocity`` (m/s, world axes) has shape

    - ``(nx, ny, 2)`` (in-plane, ``v_z = 0``) or ``(nx, ny, 3)`` without ``z``: the flow does not
      depend on z and the gradient's z column is zero;
    - ``(nx, ny, nz, 3)`` with ``z``;
    - with ``times``, a leading time axis: ``(nt, nx, ny, ...)``; without, the flow is steady.

    Interpolation: the tensor-product cubic B-spline with not-a-knot ends that interpolates the
    nodes, over (t, x, y, z). It is C^2 in space and time, so the gradient and the time derivative
    are continuous; both are the exact derivatives of the spline (no finite differences). For a
    smooth field the error is O(h^4) on the velocity and O(h^3) on its derivatives, h the node
    spacing, and cubic polynomials are reproduced exactly. The coefficients come from successive
    1D interpolations along each axis (``scipy.interpolate.make_interp_spline``, direct banded
    solves); the compiled :func:`flow_into` evaluates the spline and its derivatives (the values
    of ``scipy.interpolate.NdBSpline`` on the same knots and coefficients, to rounding).
    (``RegularGridInterpolator`` with ``method="cubic"`` builds the same kind of spline but
    solves for its coefficients with an iterative solver, to a tolerance.)

    Points outside the grid's box raise a StateError naming the point and the bounds, unless
    ``fill`` is an :class:`AmbientFlow`, which then gives the flow there (e.g. the free stream
    ``UniformFlow``; the field is then discontinuous at the box's faces). A :func:`compilable`
    fill is evaluated in the same compiled call; another one by its ``evaluate``, on the points
    outside the box. A time ``t`` outside ``times`` always raises a StateError naming "t".
    """

    def __init__(self, x, y, velocity, z=None, times=None, *, fill=None):
        self._space = [_axis(x, "x"), _axis(y, "y")] + ([] if z is None else [_axis(z, "z")])
        self._times = None if times is None else _axis(times, "times")
        axes = ([] if self._times is None else [self._times]) + self._space
        if fill is not None and not isinstance(fill, AmbientFlow):
            raise field_error(ModelError, "fill", fill, "must be None or an AmbientFlow")
        self._fill = fill
        self._python_fill = fill is not None and not compilable(fill)
        grid = tuple(len(axis) for axis in axes)
        components = (2, 3) if z is None else (3,)
        try:
            shape = np.shape(velocity)
        except ValueError:
            shape = None
        if shape is None or shape[:-1] != grid or shape[-1:] not in [(c,) for c in components]:
            expected = " or ".join(str(grid + (c,)) for c in components)
            raise field_error(ModelError, "velocity", velocity,
                              f"must have shape {expected} (axes {'t, ' if times is not None else ''}"
                              f"x, y{', z' if z is not None else ''}, component), got {shape}")
        coefficients = as_float_array(velocity, shape, "velocity", ModelError)
        knots = []
        for d, axis in enumerate(axes):
            spline = scipy.interpolate.make_interp_spline(axis, coefficients, k=3, axis=d)
            knots.append(spline.t)
            coefficients = np.moveaxis(spline.c, 0, d)
        self._knots, self._coefficients = tuple(knots), coefficients.ravel()
        self._components = shape[-1]
        self._lower = np.array([axis[0] for axis in self._space])
        self._upper = np.array([axis[-1] for axis in self._space])
        self._table = _table([self])

    def _row(self, row_of):
        fill = -1 if self._fill is None or self._python_fill else row_of(self._fill)
        timed = int(self._times is not None)
        return _Row(FLOW_GRID, grid=(len(self._space), self._components, timed, fill),
                    knots=self._knots, coefficients=self._coefficients)

    def _bounds(self):
        """The grid's box as text."""
        return ", ".join(f"{name} in [{lo:g}, {hi:g}] m"
                         for name, lo, hi in zip("xyz", self._lower, self._upper, strict=False))

    def _domain_error(self, error, points):
        """The StateError for a :class:`FlowDomainError` of :func:`flow_into` on this flow.

        It names the gridded flow of the fill chain whose domain excludes ``points`` (n, 3) or
        ``error.time``: for a point, the last one (it has no fill); for the time, the first whose
        times exclude it.
        """
        flow = self
        if error.point < 0:
            while flow._times is None or flow._times[0] <= error.time <= flow._times[-1]:
                flow = flow._fill
            return field_error(StateError, "t", error.time, f"is outside the grid's times "
                               f"[{flow._times[0]:g}, {flow._times[-1]:g}] s")
        while flow._fill is not None:
            flow = flow._fill
        return field_error(StateError, f"points[{error.point}]", points[error.point].tolist(),
                           f"is outside the grid ({flow._bounds()}) and no fill flow is given")

    def evaluate(self, points, t):
        """:class:`FlowSample` at ``points`` (n, 3) world frame (m), time ``t`` (s)."""
        points = _points(points)
        t = _number(t, "t", StateError)
        dims = len(self._space)
        inside = slice(None)
        if self._python_fill:
            inside = np.all((points[:, :dims] >= self._lower) & (points[:, :dims] <= self._upper), axis=1)
        try:
            sample = _sample(self._table, points[inside], t)
        except FlowDomainError as error:
            raise self._domain_error(error, points) from None
        if not self._python_fill or inside.all():
            return sample
        n, outside = points.shape[0], ~inside
        velocity, gradient, time_derivative = np.empty((n, 3)), np.empty((n, 3, 3)), np.empty((n, 3))
        velocity[inside], gradient[inside], time_derivative[inside] = sample
        velocity[outside], gradient[outside], time_derivative[outside] = self._fill.evaluate(
            points[outside], t)
        return FlowSample(velocity, gradient, time_derivative)
