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
"""

import math
import operator
from typing import NamedTuple

import numba
import numpy as np
import scipy.interpolate

from softloco.errors import ModelError, StateError, field_error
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


class UniformFlow(AmbientFlow):
    """A uniform, steady stream ``velocity`` (3,) m/s, world axes (default: fluid at rest)."""

    def __init__(self, velocity=(0.0, 0.0, 0.0)):
        self.stream = as_float_array(velocity, (3,), "velocity", ModelError)

    def evaluate(self, points, t):
        n = np.shape(points)[0]
        return FlowSample(np.broadcast_to(self.stream, (n, 3)).copy(), np.zeros((n, 3, 3)),
                          np.zeros((n, 3)))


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


# error_model="numpy" drops the division-by-zero check (r_c > 0 keeps s > 0) and lets LLVM
# vectorize the loop over points; "contract" allows fused multiply-adds, nothing else.
@numba.njit(cache=True, error_model="numpy", fastmath={"contract"})
def _street_kernel(points, xs, ys, strengths, core2, free_stream, vortex_speed):
    """Velocity (n, 3), gradient (n, 3, 3) and dv/dt (n, 3) of the street at ``points`` (n, 3).

    Vortex i sits at (xs[i], ys[i]) with ``strengths[i] = Gamma_i / 2 pi``. With
    (dx, dy) = p - p_i, s = dx^2 + dy^2 + r_c^2 (``core2`` = r_c^2), a = strengths[i] / s and
    b = 2 a / s, the vortex adds

        u = -a dy,  v = a dx,
        du/dx = b dx dy = -dv/dy,  du/dy = b dy^2 - a,  dv/dx = a - b dx^2,

    and the rigid translation at v_c gives dv/dt = -v_c dv/dx. The sums run over the vortices
    outside and the points inside, in contiguous (n,) accumulators.
    """
    n = points.shape[0]
    px = points[:, 0].copy()
    py = points[:, 1].copy()
    u = np.full(n, free_stream)
    v = np.zeros(n)
    ux = np.zeros(n)
    uy = np.zeros(n)
    vx = np.zeros(n)
    for i in range(xs.shape[0]):
        xi, yi, strength = xs[i], ys[i], strengths[i]
        for k in range(n):
            dx = px[k] - xi
            dy = py[k] - yi
            q = 1.0 / (dx * dx + dy * dy + core2)
            a = strength * q
            b = 2.0 * a * q
            u[k] -= a * dy
            v[k] += a * dx
            ux[k] += b * dx * dy
            uy[k] += b * dy * dy - a
            vx[k] += a - b * dx * dx
    velocity = np.zeros((n, 3))
    gradient = np.zeros((n, 3, 3))
    time_derivative = np.zeros((n, 3))
    for k in range(n):
        velocity[k, 0] = u[k]
        velocity[k, 1] = v[k]
        gradient[k, 0, 0] = ux[k]
        gradient[k, 0, 1] = uy[k]
        gradient[k, 1, 0] = vx[k]
        gradient[k, 1, 1] = -ux[k]
        time_derivative[k, 0] = -vortex_speed * ux[k]
        time_derivative[k, 1] = -vortex_speed * vx[k]
    return velocity, gradient, time_derivative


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
    ``evaluate`` is analytic (no finite differences), summed in a Numba kernel.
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
        self._strengths = self._circulations / (2.0 * math.pi)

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
        points = _points(points)
        shift = self._phase + self._vortex_speed * _number(t, "t", StateError)
        return FlowSample(*_street_kernel(points, self._offsets + shift, self._rows, self._strengths,
                                          self._core_radius**2, self._free_stream, self._vortex_speed))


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
    solves) and are evaluated with ``scipy.interpolate.NdBSpline``. (``RegularGridInterpolator``
    with ``method="cubic"`` builds the same kind of spline but solves for its coefficients with
    an iterative solver, to a tolerance.)

    Points outside the grid's box raise a StateError naming the point and the bounds, unless
    ``fill`` is an :class:`AmbientFlow`, which then gives the flow there (e.g. the free stream
    ``UniformFlow``; the field is then discontinuous at the box's faces). A time ``t`` outside
    ``times`` always raises a StateError naming "t".
    """

    def __init__(self, x, y, velocity, z=None, times=None, *, fill=None):
        self._space = [_axis(x, "x"), _axis(y, "y")] + ([] if z is None else [_axis(z, "z")])
        self._times = None if times is None else _axis(times, "times")
        axes = ([] if self._times is None else [self._times]) + self._space
        if fill is not None and not isinstance(fill, AmbientFlow):
            raise field_error(ModelError, "fill", fill, "must be None or an AmbientFlow")
        self._fill = fill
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
        self._spline = scipy.interpolate.NdBSpline(tuple(knots), coefficients, 3)
        self._components = shape[-1]
        self._lower = np.array([axis[0] for axis in self._space])
        self._upper = np.array([axis[-1] for axis in self._space])

    def _bounds(self):
        """The grid's box as text."""
        return ", ".join(f"{name} in [{lo:g}, {hi:g}] m"
                         for name, lo, hi in zip("xyz", self._lower, self._upper, strict=False))

    def evaluate(self, points, t):
        """:class:`FlowSample` at ``points`` (n, 3) world frame (m), time ``t`` (s)."""
        points = _points(points)
        t = _number(t, "t", StateError)
        if self._times is not None and not self._times[0] <= t <= self._times[-1]:
            raise field_error(StateError, "t", t,
                              f"is outside the grid's times [{self._times[0]:g}, {self._times[-1]:g}] s")
        n, dims, c = points.shape[0], len(self._space), self._components
        inside = np.all((points[:, :dims] >= self._lower) & (points[:, :dims] <= self._upper), axis=1)
        if self._fill is None and not inside.all():
            k = int(np.argmin(inside))
            raise field_error(StateError, f"points[{k}]", points[k].tolist(),
                              f"is outside the grid ({self._bounds()}) and no fill flow is given")
        xi = points[inside, :dims]
        if self._times is not None:
            xi = np.column_stack((np.full(len(xi), t), xi))
        lead = xi.shape[1] - dims  # 1 with a time axis, 0 without
        velocity, gradient, time_derivative = np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3))
        velocity[inside, :c] = self._spline(xi)
        for b in range(dims):
            gradient[inside, :c, b] = self._spline(xi, nu=np.eye(xi.shape[1], dtype=int)[lead + b])
        if lead:
            time_derivative[inside, :c] = self._spline(xi, nu=np.eye(xi.shape[1], dtype=int)[0])
        if not inside.all():
            sample = self._fill.evaluate(points[~inside], t)
            velocity[~inside], gradient[~inside], time_derivative[~inside] = sample
        return FlowSample(velocity, gradient, time_derivative)
