"""Compiled ambient flows (softloco.loads.flows: FlowTable, flow_table, flow_into).

1. The gridded flows' compiled spline equals ``scipy.interpolate.NdBSpline`` on the table's
   knots and coefficients (values and derivatives, 2-D steady and unsteady, 3-D steady and
   unsteady, 2 or 3 components, to ~1e-12 relative), its knots are ``make_interp_spline``'s and it
   interpolates the data at the nodes.
2. The street equals its stream function's derivatives, written here in NumPy from
   ``vortices(t)``: psi = sum -(Gamma_i / 4 pi) ln(r_i^2 + r_c^2), v = (psi_y, -psi_x).
3. A table of several flows evaluates each row as the flow alone; its Numba type is the same for
   every mix of flows (and for no flow); flow_into runs inside a user's compiled function.
4. Out of the domain: FlowDomainError(f, k, t) from compiled code (also from the on-disk cache,
   in a fresh interpreter), the StateErrors of ``evaluate``, fill flows (uniform, street,
   gridded, or a Python flow evaluated by its own ``evaluate``).
5. flow_table refuses the flows it cannot compile.
"""

import math
import os
import subprocess
import sys

import numba
import numpy as np
import pytest
import scipy.interpolate

from softloco.errors import FlowDomainError, ModelError, StateError
from softloco.loads.flows import (
    FLOW_GRID,
    FLOW_STREET,
    FLOW_UNIFORM,
    CallableFlow,
    GriddedFlow,
    KarmanVortexStreet,
    UniformFlow,
    compilable,
    empty_flow_table,
    flow_into,
    flow_table,
)


def axis(rng, lo, hi, n):
    """n strictly increasing, unevenly spaced nodes from lo to hi."""
    steps = np.cumsum(rng.uniform(0.5, 1.5, n - 1))
    return lo + (hi - lo) * np.concatenate(([0.0], steps / steps[-1]))


def gridded(kind, rng, fill=None):
    """A random gridded flow of ``kind``: (flow, times or None, space axes, velocity data)."""
    x, y, z = axis(rng, -0.3, 0.4, 7), axis(rng, -0.2, 0.1, 6), axis(rng, 0.0, 0.25, 5)
    times = axis(rng, 0.0, 0.5, 5) if "unsteady" in kind else None
    space = (x, y, z) if kind.startswith("3d") else (x, y)
    components = 2 if kind.endswith("2c") else 3
    shape = ((len(times),) if times is not None else ()) + tuple(map(len, space)) + (components,)
    velocity = rng.normal(size=shape)
    flow = GriddedFlow(x, y, velocity, z=z if len(space) == 3 else None, times=times, fill=fill)
    return flow, times, space, velocity


def random_points(rng, space, n):
    """(n, 3) points in the box of the axes ``space``, with nodes and faces among them."""
    points = np.column_stack([rng.uniform(a[0], a[-1], n) for a in space]
                             + [rng.uniform(-1.0, 1.0, n)] * (3 - len(space)))
    points[0, :len(space)] = [a[0] for a in space]        # lower corner
    points[1, :len(space)] = [a[-1] for a in space]       # upper corner
    points[2, :len(space)] = [a[2] for a in space]        # a node
    points[3, 0] = space[0][-1]                           # on a face
    return points


def reference_spline(table, f):
    """scipy's NdBSpline on the knots and coefficients of gridded row f of ``table``."""
    axes = range(table.axis_start[f], table.axis_start[f + 1])
    knots = tuple(table.knots[table.knot_start[a]:table.knot_start[a + 1]] for a in axes)
    shape = tuple(len(k) - 4 for k in knots) + (table.grid[f, 1],)
    coefficients = table.coefficients[table.coefficient_start[f]:table.coefficient_start[f + 1]]
    return scipy.interpolate.NdBSpline(knots, coefficients.reshape(shape), 3)


def compiled(table, f, points, t):
    """(velocity, gradient, rate) of row f from flow_into, into arrays filled with NaN first."""
    n = len(points)
    out = np.full((n, 3), np.nan), np.full((n, 3, 3), np.nan), np.full((n, 3), np.nan)
    flow_into(table, f, np.ascontiguousarray(points, dtype=float), t, *out)
    return out


# --------------------------------------------------------------------------------------------
# 1. Gridded flows against scipy
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["2d steady 2c", "2d steady 3c", "2d unsteady 2c", "3d steady",
                                  "3d unsteady"])
def test_compiled_spline_matches_ndbspline(kind):
    rng = np.random.default_rng(sum(map(ord, kind)))
    flow, times, space, _ = gridded(kind, rng)
    table = flow_table([flow])
    assert table.kind.tolist() == [FLOW_GRID]
    assert table.grid[0].tolist() == [len(space), 2 if kind.endswith("2c") else 3,
                                      int(times is not None), -1]
    spline = reference_spline(table, 0)
    axes = ([times] if times is not None else []) + list(space)
    for a, nodes in zip(range(table.axis_start[0], table.axis_start[1]), axes, strict=True):
        np.testing.assert_array_equal(table.knots[table.knot_start[a]:table.knot_start[a + 1]],
                                      scipy.interpolate.make_interp_spline(nodes, nodes, k=3).t)
    points = random_points(rng, space, 200)
    lead, dims, c = int(times is not None), len(space), table.grid[0, 1]
    for t in ([times[0], 0.1234, times[-1]] if times is not None else [7.0]):
        velocity, gradient, rate = compiled(table, 0, points, t)
        xi = points[:, :dims] if times is None else np.column_stack((np.full(len(points), t),
                                                                     points[:, :dims]))
        orders = np.eye(xi.shape[1], dtype=int)           # nu: one derivative along a level
        pairs = [(velocity[:, :c], spline(xi))]
        pairs += [(gradient[:, :c, b], spline(xi, nu=orders[lead + b])) for b in range(dims)]
        pairs += [(rate[:, :c], spline(xi, nu=orders[0]) if lead else np.zeros((len(xi), c)))]
        for got, expected in pairs:
            np.testing.assert_allclose(got, expected, rtol=1e-12,
                                       atol=1e-12 * np.abs(expected).max())
        # what the grid lacks is exactly zero: v_z in-plane, the z column in 2-D
        np.testing.assert_array_equal(velocity[:, c:], 0.0)
        np.testing.assert_array_equal(rate[:, c:], 0.0)
        np.testing.assert_array_equal(gradient[:, c:, :], 0.0)
        np.testing.assert_array_equal(gradient[:, :, dims:], 0.0)
        # evaluate is the same compiled function on the flow's own table
        for a, b in zip(flow.evaluate(points, t), (velocity, gradient, rate), strict=True):
            np.testing.assert_array_equal(a, b)


def test_compiled_spline_interpolates_the_nodes():
    rng = np.random.default_rng(11)
    flow, times, space, velocity = gridded("3d unsteady", rng)
    nodes = np.stack(np.meshgrid(*space, indexing="ij"), axis=-1).reshape(-1, 3)
    for i, t in enumerate(times):
        sample = flow.evaluate(nodes, t)
        np.testing.assert_allclose(sample.velocity, velocity[i].reshape(-1, 3), rtol=0,
                                   atol=1e-12 * np.abs(velocity).max())


# --------------------------------------------------------------------------------------------
# 2. The street against its stream function
# --------------------------------------------------------------------------------------------


def street_reference(street, points, t):
    """(velocity, gradient, rate) of the street from its stream function, in NumPy.

    psi_i = -(g_i / 2) ln s_i, g_i = Gamma_i / 2 pi, s_i = (x - x_i)^2 + (y - y_i)^2 + r_c^2:
    v = (psi_y, -psi_x) and grad v = [[psi_xy, psi_yy], [-psi_xx, -psi_xy]]; the street moves
    rigidly at v_c along x, so dv/dt = -v_c dv/dx.
    """
    centres, circulations = street.vortices(t)
    g = circulations / (2.0 * math.pi)
    dx = points[:, None, 0] - centres[None, :, 0]
    dy = points[:, None, 1] - centres[None, :, 1]
    s = dx**2 + dy**2 + street.core_radius**2
    psi_x, psi_y = (-g * dx / s).sum(axis=1), (-g * dy / s).sum(axis=1)
    psi_xx = (-g * (1.0 / s - 2.0 * dx**2 / s**2)).sum(axis=1)
    psi_yy = (-g * (1.0 / s - 2.0 * dy**2 / s**2)).sum(axis=1)
    psi_xy = (2.0 * g * dx * dy / s**2).sum(axis=1)
    n = len(points)
    velocity = np.column_stack((street.free_stream + psi_y, -psi_x, np.zeros(n)))
    gradient = np.zeros((n, 3, 3))
    gradient[:, 0, 0], gradient[:, 0, 1] = psi_xy, psi_yy
    gradient[:, 1, 0], gradient[:, 1, 1] = -psi_xx, -psi_xy
    rate = -street.vortex_speed * gradient[:, :, 0]
    return velocity, gradient, rate


@pytest.mark.parametrize("t", [0.0, 0.37])
def test_street_matches_its_stream_function(t):
    street = KarmanVortexStreet(phase=0.021, centre_y=-0.013, count=40)
    rng = np.random.default_rng(12)
    points = np.column_stack((rng.uniform(-0.6, 0.8, 300), rng.uniform(-0.15, 0.1, 300),
                              rng.uniform(-1.0, 1.0, 300)))
    centres, _ = street.vortices(t)
    points[:2, :2] = centres[10:12]                        # at two cores' centres
    got = compiled(flow_table([street]), 0, points, t)
    for a, b in zip(got, street_reference(street, points, t), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())
    for a, b in zip(street.evaluate(points, t), got, strict=True):
        np.testing.assert_array_equal(a, b)


def test_uniform_flow_row():
    flow = UniformFlow((0.3, -0.1, 0.2))
    table = flow_table([flow])
    assert table.kind.tolist() == [FLOW_UNIFORM]
    velocity, gradient, rate = compiled(table, 0, np.zeros((5, 3)), 2.0)
    np.testing.assert_array_equal(velocity, np.tile((0.3, -0.1, 0.2), (5, 1)))
    np.testing.assert_array_equal(gradient, 0.0)
    np.testing.assert_array_equal(rate, 0.0)
    assert not np.signbit(rate).any()
    np.testing.assert_array_equal(flow.stream, (0.3, -0.1, 0.2))
    with pytest.raises(ValueError, match="read-only"):
        flow.stream[0] = 1.0


# --------------------------------------------------------------------------------------------
# 3. Tables of several flows, in compiled code
# --------------------------------------------------------------------------------------------


def mixed_flows(rng):
    """A street, a uniform flow and gridded flows (steady, unsteady with a uniform fill, with a
    street fill); the first fill is also flows[1]."""
    uniform = UniformFlow((0.2, 0.05, -0.01))
    street = KarmanVortexStreet(phase=0.05, count=12)
    steady, _, _, _ = gridded("3d steady", rng)
    unsteady, _, _, _ = gridded("2d unsteady 2c", rng, fill=uniform)
    street_filled, _, _, _ = gridded("2d steady 3c", rng, fill=KarmanVortexStreet(count=6))
    return [street, uniform, steady, unsteady, street_filled]


def test_table_of_several_flows_evaluates_each_row_as_the_flow_alone():
    rng = np.random.default_rng(13)
    flows = mixed_flows(rng)
    table = flow_table(flows)
    # rows: the five flows, then the street fill (the uniform fill is row 1)
    assert table.kind.tolist() == [FLOW_STREET, FLOW_UNIFORM, FLOW_GRID, FLOW_GRID, FLOW_GRID,
                                   FLOW_STREET]
    assert table.grid[:, 3].tolist() == [-1, -1, -1, 1, 5, -1]
    assert table.vortex_start.tolist() == [0, 12, 12, 12, 12, 12, 18]
    assert table.vortices.shape == (18, 3) and table.scalars.shape == (6, 8)
    for array in table:
        assert array.flags.c_contiguous and array.flags.writeable
        assert array.dtype in (np.float64, np.int64)
    # points inside and outside the grids: the fills answer outside
    points = np.column_stack((rng.uniform(-0.5, 0.6, 120), rng.uniform(-0.3, 0.2, 120),
                              rng.uniform(-0.05, 0.3, 120)))
    points[:, 2] = np.clip(points[:, 2], 0.0, 0.25)        # inside the 3-D grid along z
    inside = (points[:, 0] >= -0.3) & (points[:, 0] <= 0.4) & (points[:, 1] >= -0.2) & (
        points[:, 1] <= 0.1)
    assert 10 < inside.sum() < 110
    steady_points = points[inside]
    for f, flow in enumerate(flows):
        p = steady_points if f == 2 else points
        got = compiled(table, f, p, 0.2)
        for a, b in zip(flow.evaluate(p, 0.2), got, strict=True):
            np.testing.assert_array_equal(a, b)
    # outside their boxes the filled grids are their fills, point by point
    for f, fill in ((3, flows[1]), (4, flows[4]._fill)):
        got = compiled(table, f, points[~inside], 0.2)
        for a, b in zip(fill.evaluate(points[~inside], 0.2), got, strict=True):
            np.testing.assert_array_equal(a, b)


def test_table_type_is_the_same_for_every_mix():
    rng = np.random.default_rng(14)
    flows = mixed_flows(rng)
    types = {numba.typeof(table) for table in (empty_flow_table(), flow_table([]),
                                               flow_table(flows[:1]), flow_table(flows[1:2]),
                                               flow_table(flows[2:4]), flow_table(flows))}
    assert len(types) == 1
    empty = empty_flow_table()
    assert empty.kind.shape == (0,) and empty.scalars.shape == (0, 8)
    assert empty.vortex_start.tolist() == [0] and empty.vortices.shape == (0, 3)
    assert empty.grid.shape == (0, 4) and empty.axis_start.tolist() == [0]
    assert empty.knot_start.tolist() == [0] and empty.coefficient_start.tolist() == [0]


@numba.njit
def _accumulate(table, points, times, out):
    """Adds the velocity, the gradient's row sums and the rate of every row of ``table`` at
    every time to ``out`` (3, n, 3), compiled; returns the number of rows."""
    n = points.shape[0]
    velocity, gradient, rate = np.empty((n, 3)), np.empty((n, 3, 3)), np.empty((n, 3))
    for t in times:
        for f in range(table.kind.shape[0]):
            flow_into(table, f, points, t, velocity, gradient, rate)
            for k in range(n):
                for a in range(3):
                    out[0, k, a] += velocity[k, a]
                    out[1, k, a] += gradient[k, a, 0] + gradient[k, a, 1] + gradient[k, a, 2]
                    out[2, k, a] += rate[k, a]
    return table.kind.shape[0]


def test_flow_into_inside_compiled_code():
    rng = np.random.default_rng(15)
    street, uniform, _, unsteady, _ = mixed_flows(rng)
    flows = [street, uniform, unsteady]                      # the fill of unsteady is uniform
    table = flow_table(flows)
    points = np.column_stack((rng.uniform(-0.5, 0.6, 50), rng.uniform(-0.3, 0.2, 50),
                              np.zeros(50)))
    times = np.array([0.0, 0.25, 0.5])
    out = np.zeros((3, 50, 3))
    assert _accumulate(table, points, times, out) == 3
    expected = np.zeros((3, 50, 3))
    for t in times:
        for flow in flows:
            sample = flow.evaluate(points, t)
            expected += (sample.velocity, sample.gradient.sum(axis=2), sample.time_derivative)
    np.testing.assert_allclose(out, expected, rtol=1e-13, atol=1e-13 * np.abs(expected).max())
    assert _accumulate(empty_flow_table(), points, times, np.zeros((3, 50, 3))) == 0


# --------------------------------------------------------------------------------------------
# 4. Out of the domain
# --------------------------------------------------------------------------------------------


def test_out_of_domain_raises_from_compiled_code():
    rng = np.random.default_rng(16)
    flow, times, space, _ = gridded("2d unsteady 2c", rng)
    table = flow_table([UniformFlow(), flow])
    points = np.array([[0.0, 0.0, 0.0], [0.1, -0.1, 5.0], [0.5, 0.0, 0.0], [0.6, 0.0, 0.0]])
    with pytest.raises(FlowDomainError) as info:
        compiled(table, 1, points, 0.2)
    assert (info.value.flow, info.value.point, info.value.time) == (1, 2, 0.2)
    assert "flow 1: point 2" in str(info.value)
    for t in (times[0] - 1e-9, times[-1] + 0.1, math.nan):
        with pytest.raises(FlowDomainError) as info:
            compiled(table, 1, points[:2], t)
        assert (info.value.flow, info.value.point) == (1, -1)
        assert info.value.time == t or math.isnan(t)
    with pytest.raises(FlowDomainError):                      # no point, still the time
        compiled(table, 1, np.zeros((0, 3)), 9.0)
    compiled(table, 1, np.zeros((0, 3)), times[-1])            # the last time is in
    # NaN coordinates are outside every box
    with pytest.raises(FlowDomainError) as info:
        compiled(table, 1, [[0.0, math.nan, 0.0]], 0.2)
    assert info.value.point == 0


def test_domain_errors_of_evaluate_name_the_point_or_the_time():
    rng = np.random.default_rng(17)
    outer, times, _, _ = gridded("2d unsteady 2c", rng)     # x in [-0.3, 0.4], y in [-0.2, 0.1]
    x, y = np.linspace(-0.1, 0.1, 5), np.linspace(-0.05, 0.05, 4)
    inner = GriddedFlow(x, y, rng.normal(size=(5, 4, 2)), fill=outer)
    assert compilable(inner)
    points = [[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.45, 0.0, 0.0]]
    # point 1 is the outer grid's, point 2 is outside both: the message gives the outer box
    sample = inner.evaluate(points[:2], 0.1)
    for a, b in zip(outer.evaluate(points[1:2], 0.1), sample, strict=True):
        np.testing.assert_array_equal(a[0], b[1])
    with pytest.raises(StateError, match=r"^points\[2\] = \[0.45, 0.0, 0.0\]: is outside the grid "
                                         r"\(x in \[-0.3, 0.4\] m, y in \[-0.2, 0.1\] m\)"):
        inner.evaluate(points, 0.1)
    # the outer grid's times, only needed by a point outside the inner grid
    inner.evaluate(points[:1], 2.0)
    with pytest.raises(StateError, match=rf"^t = 2.0: is outside the grid's times \[0, "
                                         rf"{times[-1]:g}\] s"):
        inner.evaluate(points[:2], 2.0)
    # the StateError of a flow that is its own row is unchanged
    with pytest.raises(StateError, match=r"^points\[1\] = \[0.45, 0.0, 0.0\]: is outside the grid "
                                         r"\(x in \[-0.3, 0.4\] m, y in \[-0.2, 0.1\] m\) and no "
                                         r"fill flow is given"):
        outer.evaluate(points[1:], 0.1)


def test_python_fill_is_evaluated_by_its_own_evaluate():
    rng = np.random.default_rng(18)
    x, y, velocity = np.linspace(-0.1, 0.1, 5), np.linspace(-0.05, 0.05, 4), rng.normal(size=(5, 4, 3))
    calls = []

    def swirl(points, t):
        calls.append(len(points))
        return np.column_stack((-points[:, 1], points[:, 0], np.full(len(points), t)))

    fill = CallableFlow(swirl)
    flow, alone = GriddedFlow(x, y, velocity, fill=fill), GriddedFlow(x, y, velocity)
    assert not compilable(flow) and compilable(alone)
    points = np.array([[0.0, 0.0, 0.0], [0.3, 0.2, 0.0], [0.05, 0.01, 1.0]])
    sample = flow.evaluate(points, 0.5)
    assert calls[-1] == 1                                  # the fill saw the one point outside
    for a, b, c in zip(sample, fill.evaluate(points[1:2], 0.5), alone.evaluate(points[[0, 2]], 0.5),
                       strict=True):
        np.testing.assert_array_equal(a[1], b[0])
        np.testing.assert_array_equal(a[[0, 2]], c)
    calls.clear()
    flow.evaluate(points[[0, 2]], 0.5)
    assert calls == []                                     # no point outside: not called


RAISE_FROM_CACHE = """
import numpy as np
from softloco.errors import FlowDomainError
from softloco.loads.flows import GriddedFlow, UniformFlow, flow_into, flow_table
flow = GriddedFlow(np.linspace(0, 1, 5), np.linspace(0, 2, 6), np.zeros((4, 5, 6, 2)),
                   times=[0.0, 1.0, 2.0, 3.0])
table = flow_table([UniformFlow(), flow])
points = np.array([[0.5, 0.5, 0.0], [3.0, 0.5, 0.0]])
out = np.empty((2, 3)), np.empty((2, 3, 3)), np.empty((2, 3))
for t in (1.0, 7.5):
    try:
        flow_into(table, 1, points, t, *out)
    except FlowDomainError as error:
        print(error.flow, error.point, error.time)
"""


def test_domain_error_is_raised_with_its_arguments_from_the_disk_cache(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    for run in ("compiles and saves", "loads from the cache"):
        done = subprocess.run([sys.executable, "-c", RAISE_FROM_CACHE], capture_output=True,
                              text=True, env=env, timeout=600, check=False)
        assert done.returncode == 0, (run, done.stderr)
        assert done.stdout.split("\n") == ["1 1 1.0", "1 -1 7.5", ""], run
    assert any(name.startswith("flows.flow_into") for _, _, names in os.walk(tmp_path)
               for name in names)


# --------------------------------------------------------------------------------------------
# 5. What flow_table refuses
# --------------------------------------------------------------------------------------------


class _MyUniform(UniformFlow):
    def evaluate(self, points, t):
        return super().evaluate(points, t)


@pytest.mark.parametrize("flow", [
    CallableFlow(lambda p, t: p),
    _MyUniform(),
    GriddedFlow(np.linspace(0, 1, 4), np.linspace(0, 1, 4), np.zeros((4, 4, 2)),
                fill=CallableFlow(lambda p, t: p)),
    "a flow",
    None,
])
def test_flow_table_refuses_what_it_cannot_compile(flow):
    assert not compilable(flow)
    with pytest.raises(ModelError, match="(?s)^flow = .*compiled code"):
        flow_table([UniformFlow(), flow])
