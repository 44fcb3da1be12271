"""Ambient flows (softloco.loads.flows) against closed forms.

1. The von Karman street of Sect. 8 (eq. 38 with docs/physics.md#vortex-street, A1-A4): it is
   divergence-free; its vorticity is the regularized cores' ``Gamma_i r_c^2 / (pi s_i^2)``
   (s_i = r_i^2 + r_c^2), small away from the cores and ``Gamma / (pi r_c^2)`` at a core's centre;
   the analytic gradient and time derivative are the derivatives of the velocity; a long street
   carries each vortex at ``v_c = v_inf - (Gamma / 2L) tanh(pi D / L)`` (the velocity induced by
   the other vortices, the classical consistency of the street); the centreline mean is
   ``v_inf - Gamma / L`` (docs/physics.md#reference-values); the field translates rigidly at v_c.
2. CallableFlow: a linear strain ``v = (k x, -k y, 0)`` has the material acceleration
   ``(k^2 x, k^2 y, 0)``; its finite-difference derivatives match the analytic ones.
3. GriddedFlow: cubic polynomials in (t, x, y, z) are reproduced exactly with their derivatives;
   the street sampled on a grid is reproduced between nodes within the cubic spline's
   ``O(h^4)`` (velocity) and ``O(h^3)`` (gradient) bounds, with the matching convergence orders.
4. Bad input names the offending field.
"""

import math

import numpy as np
import pytest

from softloco.errors import ModelError, StateError
from softloco.loads.flows import CallableFlow, GriddedFlow, KarmanVortexStreet, UniformFlow

V_INF, GAMMA, L, D = 0.57, 0.05, 0.208, 0.07  # docs/physics.md#dead-fish-parameters


def street_points(street, t, count, margin, rng, x=(-0.6, 0.6), y=(-0.1, 0.1)):
    """``count`` random world points (z random too) at least ``margin`` from every vortex."""
    centres, _ = street.vortices(t)
    points = np.column_stack((rng.uniform(*x, 4 * count), rng.uniform(*y, 4 * count),
                              rng.uniform(-1.0, 1.0, 4 * count)))
    distance = np.linalg.norm(points[:, None, :2] - centres[None, :, :], axis=2).min(axis=1)
    points = points[distance > margin][:count]
    assert len(points) == count
    return points


def core_vorticity(street, points, t):
    """Vorticity of the regularized cores, sum of Gamma_i r_c^2 / (pi (r_i^2 + r_c^2)^2)."""
    centres, circulations = street.vortices(t)
    r2 = ((points[:, None, :2] - centres[None]) ** 2).sum(axis=2)
    rc2 = street.core_radius**2
    return (circulations * rc2 / (math.pi * (r2 + rc2) ** 2)).sum(axis=1)


def central_jacobian(velocity, points, t, h):
    """(n, 3, 3) central differences d v_a / d x_b of ``velocity(points, t)``, step h."""
    jacobian = np.zeros((len(points), 3, 3))
    for b in range(3):
        step = np.zeros(3)
        step[b] = h
        jacobian[:, :, b] = (velocity(points + step, t) - velocity(points - step, t)) / (2 * h)
    return jacobian


# --------------------------------------------------------------------------------------------
# 1. Karman vortex street
# --------------------------------------------------------------------------------------------


def test_street_constants():
    street = KarmanVortexStreet()
    v_c = V_INF - GAMMA / (2 * L) * math.tanh(math.pi * D / L)
    assert street.vortex_speed == pytest.approx(v_c, rel=1e-14)
    assert round(street.vortex_speed, 4) == 0.4757
    assert round(street.passage_frequency, 2) == 14.37
    assert street.passage_frequency == pytest.approx(2 * math.pi * v_c / L, rel=1e-14)
    assert street.period == pytest.approx(L / v_c, rel=1e-14)
    assert round(street.period, 3) == 0.437
    # layout A3 at t = 0: alternating rows, upper row clockwise, consecutive vortices L/2 apart
    centres, circulations = street.vortices(0.0)
    assert centres.shape == (64, 2) and circulations.shape == (64,)
    np.testing.assert_allclose(np.diff(centres[:, 0]), L / 2, rtol=1e-12)
    np.testing.assert_allclose(centres[:, 0].mean(), 0.0, atol=1e-14)
    np.testing.assert_array_equal(centres[::2, 1], D / 2)
    np.testing.assert_array_equal(centres[1::2, 1], -D / 2)
    np.testing.assert_array_equal(circulations[::2], -GAMMA)
    np.testing.assert_array_equal(circulations[1::2], GAMMA)
    moved, _ = KarmanVortexStreet(phase=0.1, centre_y=0.02).vortices(0.5)
    np.testing.assert_allclose(moved - centres, np.broadcast_to((0.1 + 0.5 * v_c, 0.02), (64, 2)),
                               atol=1e-14)


def test_street_divergence_free_and_vorticity_of_cores():
    street = KarmanVortexStreet(phase=0.031)
    t, rc = 0.173, street.core_radius
    rng = np.random.default_rng(0)
    points = street_points(street, t, 400, 5 * rc, rng)
    sample = street.evaluate(points, t)
    g = sample.gradient
    scale = np.abs(g).max(axis=(1, 2))
    # in-plane: no z velocity, no z row or column in the gradient
    assert np.all(sample.velocity[:, 2] == 0) and np.all(g[:, 2, :] == 0) and np.all(g[:, :, 2] == 0)
    # divergence, analytic and from central differences of the velocity
    assert np.abs(np.trace(g, axis1=1, axis2=2)).max() <= 1e-14 * scale.max()
    fd = central_jacobian(street.velocity, points, t, 1e-6)
    fd_divergence = np.trace(fd, axis1=1, axis2=2)
    assert np.abs(fd_divergence / scale).max() < 1e-6
    # curl = the regularized cores' vorticity, at most ~1/676 of a core's peak 5 r_c away
    curl = g[:, 1, 0] - g[:, 0, 1]
    peak = GAMMA / (math.pi * rc**2)
    np.testing.assert_allclose(curl, core_vorticity(street, points, t), rtol=1e-9, atol=1e-12 * peak)
    np.testing.assert_allclose(fd[:, 1, 0] - fd[:, 0, 1], curl, rtol=0, atol=1e-6 * scale.max())
    assert np.abs(curl).max() < 1.1 * peak / 26**2
    # ... but at a core's centre the curl is the core's peak vorticity: clearly non-zero
    centres, circulations = street.vortices(t)
    core = np.array([[*centres[30], 0.0], [*centres[31], 0.0]])
    core_curl = street.evaluate(core, t).gradient
    core_curl = core_curl[:, 1, 0] - core_curl[:, 0, 1]
    np.testing.assert_allclose(core_curl, circulations[30:32] / (math.pi * rc**2), rtol=2e-3)
    assert abs(core_curl[0]) > 100 * np.abs(curl).max()


def test_street_derivatives_match_finite_differences():
    street = KarmanVortexStreet(phase=-0.05, centre_y=0.01)
    t = 0.29
    rng = np.random.default_rng(1)
    points = street_points(street, t, 300, 0.5 * street.core_radius, rng, x=(-0.4, 0.4))
    sample = street.evaluate(points, t)
    fd = central_jacobian(street.velocity, points, t, 1e-6)
    error = np.abs(fd - sample.gradient).max(axis=(1, 2)) / np.abs(sample.gradient).max(axis=(1, 2))
    assert error.max() < 1e-6
    dt = 1e-6
    fd_t = (street.velocity(points, t + dt) - street.velocity(points, t - dt)) / (2 * dt)
    error_t = np.abs(fd_t - sample.time_derivative).max(axis=1) / np.abs(sample.time_derivative).max(axis=1)
    assert error_t.max() < 1e-6
    # the material acceleration from the analytic parts is dv/dt + (grad v) v
    expected = fd_t + np.einsum("kab,kb->ka", fd, sample.velocity)
    np.testing.assert_allclose(sample.material_acceleration, expected,
                               atol=1e-6 * np.abs(expected).max())


def test_long_street_carries_its_vortices_at_v_c():
    # vortex i's own regularized field vanishes at its centre, so the velocity there is the
    # free stream plus the velocity the OTHER vortices induce
    street = KarmanVortexStreet(count=2001, core_radius=1e-4, phase=0.012)
    centres, _ = street.vortices(0.0)
    own = np.array([[*centres[1000], 0.0], [*centres[1001], 0.0]])
    velocity = street.velocity(own, 0.0)
    v_c = V_INF - GAMMA / (2 * L) * math.tanh(math.pi * D / L)
    np.testing.assert_allclose(velocity[:, 0], v_c, rtol=1e-3)
    np.testing.assert_allclose(velocity[:, 1], 0.0, atol=1e-3 * v_c)
    # what is left is the opposite row's truncated tails, |x| > X = 2001 L / 4:
    # 2 int_X^inf Gamma D / (2 pi L x^2) dx = Gamma D / (pi L X)
    truncation = GAMMA * D / (math.pi * L * 2001 * L / 4)
    np.testing.assert_allclose(velocity[:, 0] - v_c, truncation, rtol=0.05)
    # the same sum with the vortex removed, written out independently
    others = np.delete(np.arange(2001), 1000)
    r = own[0, :2] - centres[others]
    strengths = street.vortices(0.0)[1][others] / (2 * math.pi * ((r**2).sum(axis=1) + 1e-8))
    induced = np.array([-(strengths * r[:, 1]).sum(), (strengths * r[:, 0]).sum()])
    np.testing.assert_allclose(velocity[0, :2], (V_INF + induced[0], induced[1]), atol=1e-12)


def test_centreline_mean_velocity():
    count = 2001
    street = KarmanVortexStreet(count=count, core_radius=1e-4)
    n = 400  # the field is L-periodic along the centreline: the uniform rule is spectral
    x = np.arange(n) * (L / n) - L / 2
    points = np.column_stack((x, np.zeros(n), np.zeros(n)))
    # each row (spacing L, at D/2 from the centreline) ends at |x| = X = count L / 4 and so
    # misses the deficit 2 int_X^inf Gamma (D/2) / (2 pi L x^2) dx = Gamma D / (2 pi L X)
    truncation = 2 * GAMMA * D / (2 * math.pi * L * count * L / 4)
    for t in (0.0, 0.1):
        velocity = street.velocity(points, t)
        mean = velocity[:, 0].mean()
        assert mean == pytest.approx(V_INF - GAMMA / L, rel=1e-3)
        assert abs(mean - 0.3296) < 1e-4
        assert mean - (V_INF - GAMMA / L) == pytest.approx(truncation, rel=0.05)
        assert abs(velocity[:, 1].mean()) < 1e-3 * V_INF
        # the deficit is not uniform: the passing vortices modulate the centreline velocity
        assert np.ptp(velocity[:, 1]) > 0.1


def test_street_translates_rigidly():
    street = KarmanVortexStreet(phase=0.02)
    rng = np.random.default_rng(2)
    points = street_points(street, 0.0, 200, 0.0, rng)
    dt = 0.37
    now = street.evaluate(points, 0.0)
    later = street.evaluate(points + (street.vortex_speed * dt, 0.0, 0.0), dt)
    for a, b in zip(now, later, strict=True):
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-12 * np.abs(a).max())
    # and it is not steady: the field at a fixed point changes
    assert np.abs(street.velocity(points, dt) - now.velocity).max() > 0.1


# --------------------------------------------------------------------------------------------
# 2. Uniform and callable flows, material acceleration
# --------------------------------------------------------------------------------------------


def test_uniform_flow():
    sample = UniformFlow((0.3, -0.1, 0.2)).evaluate(np.zeros((4, 3)), 1.0)
    np.testing.assert_array_equal(sample.velocity, np.tile((0.3, -0.1, 0.2), (4, 1)))
    np.testing.assert_array_equal(sample.material_acceleration, 0.0)


def test_strain_flow_material_acceleration():
    k = 1.7

    def strain(points, t):
        return np.column_stack((k * points[:, 0], -k * points[:, 1], np.zeros(len(points))))

    def strain_gradient(points, t):
        return np.broadcast_to(np.diag((k, -k, 0.0)), (len(points), 3, 3))

    rng = np.random.default_rng(3)
    points = rng.uniform(-2.0, 2.0, (50, 3))
    expected = np.column_stack((k**2 * points[:, 0], k**2 * points[:, 1], np.zeros(50)))
    analytic = CallableFlow(strain, gradient=strain_gradient).evaluate(points, 0.4)
    np.testing.assert_allclose(analytic.material_acceleration, expected, rtol=1e-14, atol=1e-14)
    differenced = CallableFlow(strain).evaluate(points, 0.4)
    np.testing.assert_allclose(differenced.gradient, analytic.gradient, rtol=0, atol=1e-8 * k)
    np.testing.assert_array_equal(differenced.time_derivative, 0.0)
    np.testing.assert_allclose(differenced.material_acceleration, expected, rtol=1e-7, atol=1e-7)


def test_callable_flow_differences_an_unsteady_flow():
    street = KarmanVortexStreet(phase=0.04)
    # the field varies over r_c in space and over the core's passage r_c / v_c in time
    flow = CallableFlow(street.velocity, length_scale=street.core_radius,
                        time_scale=street.core_radius / street.vortex_speed)
    rng = np.random.default_rng(4)
    points = street_points(street, 0.21, 100, 0.5 * street.core_radius, rng)
    exact, sample = street.evaluate(points, 0.21), flow.evaluate(points, 0.21)
    np.testing.assert_array_equal(sample.velocity, exact.velocity)
    for name in ("gradient", "time_derivative"):
        a, b = getattr(sample, name), getattr(exact, name)
        axes = tuple(range(1, a.ndim))
        assert (np.abs(a - b).max(axis=axes) / np.abs(b).max(axis=axes)).max() < 1e-7, name
    # an unsteady field with a known time derivative: v = (cos(w t) y, x sin(w t), 0)
    w = 3.0

    def velocity(p, t):
        return np.column_stack((math.cos(w * t) * p[:, 1], p[:, 0] * math.sin(w * t), 0 * p[:, 2]))

    sample = CallableFlow(velocity, time_scale=1 / w).evaluate(points, 0.7)
    expected = np.column_stack((-w * math.sin(w * 0.7) * points[:, 1],
                                w * math.cos(w * 0.7) * points[:, 0], np.zeros(100)))
    np.testing.assert_allclose(sample.time_derivative, expected, atol=1e-8)


# --------------------------------------------------------------------------------------------
# 3. Gridded flows
# --------------------------------------------------------------------------------------------


def test_gridded_flow_reproduces_cubic_polynomials_in_space_and_time():
    def field(t, x, y, z):
        return np.stack((x**3 * y - t**2 * z + 1.0, y**3 + t**3 * x * z, x * y * z**2 + t * y), axis=-1)

    def derivatives(t, x, y, z):
        gradient = np.array([[3 * x**2 * y, x**3, -t**2],
                             [t**3 * z, 3 * y**2, t**3 * x],
                             [y * z**2, x * z**2 + t, 2 * x * y * z]])
        return gradient, np.array([-2 * t * z, 3 * t**2 * x * z, y])

    axes = [np.array([0.0, 0.3, 0.5, 0.9, 1.2]), np.linspace(-1.0, 1.0, 6),
            np.array([-0.5, -0.1, 0.0, 0.4, 0.7]), np.linspace(0.0, 0.3, 4)]
    velocity = field(*np.meshgrid(*axes, indexing="ij"))
    flow = GriddedFlow(axes[1], axes[2], velocity, z=axes[3], times=axes[0])
    rng = np.random.default_rng(5)
    points = np.column_stack((rng.uniform(-1.0, 1.0, 30), rng.uniform(-0.5, 0.7, 30),
                              rng.uniform(0.0, 0.3, 30)))
    t = 0.77
    sample = flow.evaluate(points, t)
    np.testing.assert_allclose(sample.velocity, field(t, *points.T), atol=1e-12)
    for k, p in enumerate(points):
        gradient, time_derivative = derivatives(t, *p)
        np.testing.assert_allclose(sample.gradient[k], gradient, atol=1e-11)
        np.testing.assert_allclose(sample.time_derivative[k], time_derivative, atol=1e-11)
    with pytest.raises(StateError, match="t = 1.5"):
        flow.evaluate(points, 1.5)


def sampled_street(street, h, t=0.0):
    """The street's in-plane velocity on a grid of spacing h over [-0.15, 0.15] x [-0.08, 0.08]."""
    x = np.linspace(-0.15, 0.15, round(0.3 / h) + 1)
    y = np.linspace(-0.08, 0.08, round(0.16 / h) + 1)
    X, Y = np.meshgrid(x, y, indexing="ij")
    nodes = np.column_stack((X.ravel(), Y.ravel(), np.zeros(X.size)))
    return x, y, street.velocity(nodes, t)[:, :2].reshape(len(x), len(y), 2)


def test_gridded_street_converges_at_the_splines_order():
    street = KarmanVortexStreet(phase=0.03)
    rc = street.core_radius
    rng = np.random.default_rng(6)
    points = np.column_stack((rng.uniform(-0.15, 0.15, 500), rng.uniform(-0.08, 0.08, 500),
                              rng.uniform(-1.0, 1.0, 500)))
    exact = street.evaluate(points, 0.0)
    errors = []
    for h in (0.002, 0.001):
        sample = GriddedFlow(*sampled_street(street, h)).evaluate(points, 0.0)
        velocity_error = np.abs(sample.velocity - exact.velocity).max()
        gradient_error = np.abs(sample.gradient - exact.gradient).max()
        # the cubic spline's bounds: (h / r_c)^4 and (h / r_c)^3 times the cores' velocity and
        # gradient scales Gamma / (2 pi r_c) and Gamma / (2 pi r_c^2)
        assert velocity_error < (h / rc) ** 4 * GAMMA / (2 * math.pi * rc)
        assert gradient_error < (h / rc) ** 3 * GAMMA / (2 * math.pi * rc**2)
        errors.append((velocity_error, gradient_error))
    velocity_order, gradient_order = np.log2(np.divide(errors[0], errors[1]))
    assert velocity_order > 3.5 and gradient_order > 2.7
    np.testing.assert_array_equal(sample.time_derivative, 0.0)


def test_gridded_unsteady_street_time_derivative():
    street = KarmanVortexStreet(phase=0.03, core_radius=0.02)
    times = np.arange(8) * 0.002
    x, y, _ = sampled_street(street, 0.002)
    velocity = np.stack([sampled_street(street, 0.002, t)[2] for t in times])
    flow = GriddedFlow(x, y, velocity, times=times)
    rng = np.random.default_rng(7)
    points = np.column_stack((rng.uniform(-0.15, 0.15, 200), rng.uniform(-0.08, 0.08, 200),
                              np.zeros(200)))
    t = 0.0071
    exact, sample = street.evaluate(points, t), flow.evaluate(points, t)
    scale = np.abs(exact.time_derivative).max()
    assert np.abs(sample.time_derivative - exact.time_derivative).max() < 1e-2 * scale
    assert np.abs(sample.velocity - exact.velocity).max() < 1e-4 * V_INF


def test_gridded_flow_outside_the_grid():
    street = KarmanVortexStreet()
    x, y, velocity = sampled_street(street, 0.01)
    flow = GriddedFlow(x, y, velocity)
    inside, outside = [0.1, 0.05, 3.0], [0.2, 0.0, 0.0]
    with pytest.raises(StateError, match=r"points\[1\].*x in \[-0.15, 0.15\] m, y in \[-0.08, 0.08\] m"):
        flow.evaluate([inside, outside], 0.0)
    filled = GriddedFlow(x, y, velocity, fill=UniformFlow((V_INF, 0.0, 0.0)))
    sample = filled.evaluate([inside, outside], 0.0)
    np.testing.assert_array_equal(sample.velocity[1], (V_INF, 0.0, 0.0))
    np.testing.assert_array_equal(sample.gradient[1], 0.0)
    np.testing.assert_allclose(sample.velocity[0], flow.velocity([inside], 0.0)[0], rtol=1e-15)
    np.testing.assert_allclose(sample.velocity[0], street.velocity([inside], 0.0)[0], rtol=1e-2)


# --------------------------------------------------------------------------------------------
# 4. Bad input
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("keyword", "value"), [
    ("spacing", -0.2), ("gap", 0.0), ("circulation", math.nan), ("core_radius", 0.0),
    ("free_stream", "fast"), ("count", 0), ("count", 2.5), ("phase", math.inf),
])
def test_street_rejects_bad_parameters(keyword, value):
    with pytest.raises(ModelError, match=f"(?s)^{keyword} = "):
        KarmanVortexStreet(**{keyword: value})


def test_bad_points_and_times():
    street = KarmanVortexStreet()
    with pytest.raises(StateError, match="(?s)^points = .*shape"):
        street.evaluate(np.zeros((5, 2)), 0.0)
    with pytest.raises(StateError, match="(?s)^points = .*finite"):
        street.evaluate([[0.0, math.nan, 0.0]], 0.0)
    with pytest.raises(StateError, match="(?s)^t = "):
        street.evaluate(np.zeros((1, 3)), math.nan)


def test_callable_flow_checks_its_functions():
    points = np.zeros((4, 3))
    with pytest.raises(ModelError, match="(?s)^velocity = "):
        CallableFlow(None)
    with pytest.raises(ModelError, match="(?s)^gradient = "):
        CallableFlow(lambda p, t: p, gradient=3.0)
    with pytest.raises(ModelError, match=r"(?s)^velocity\(points, t\) = .*shape \(4, 3\)"):
        CallableFlow(lambda p, t: p[:, :2]).evaluate(points, 0.0)
    with pytest.raises(ModelError, match=r"(?s)^gradient\(points, t\) = .*finite"):
        CallableFlow(lambda p, t: p, gradient=lambda p, t: np.full((4, 3, 3), np.nan)).evaluate(points, 0.0)
    with pytest.raises(ModelError, match=r"(?s)^time_derivative\(points, t\) = .*shape"):
        CallableFlow(lambda p, t: p, time_derivative=lambda p, t: p[0]).evaluate(points, 0.0)
    with pytest.raises(ModelError, match="(?s)^length_scale = "):
        CallableFlow(lambda p, t: p, length_scale=-1.0)


def test_gridded_flow_checks_its_data():
    x, y, z = np.linspace(0, 1, 5), np.linspace(0, 1, 6), np.linspace(0, 1, 4)
    with pytest.raises(ModelError, match=r"(?s)^velocity = .*\(5, 6, 2\) or \(5, 6, 3\).*got \(5, 6, 4\)"):
        GriddedFlow(x, y, np.zeros((5, 6, 4)))
    with pytest.raises(ModelError, match=r"(?s)^velocity = .*\(5, 6, 4, 3\)"):
        GriddedFlow(x, y, np.zeros((5, 6, 4, 2)), z=z)
    with pytest.raises(ModelError, match=r"(?s)^velocity = .*\(4, 5, 6, 2\)"):
        GriddedFlow(x, y, np.zeros((5, 6, 2)), times=[0.0, 1.0, 2.0, 3.0])
    with pytest.raises(ModelError, match="(?s)^times = .*at least 4"):
        GriddedFlow(x, y, np.zeros((3, 5, 6, 2)), times=[0.0, 1.0, 2.0])
    with pytest.raises(ModelError, match="(?s)^y = .*increasing"):
        GriddedFlow(x, y[::-1], np.zeros((5, 6, 2)))
    with pytest.raises(ModelError, match="(?s)^velocity = .*finite"):
        GriddedFlow(x, y, np.full((5, 6, 2), np.inf))
    with pytest.raises(ModelError, match="(?s)^fill = "):
        GriddedFlow(x, y, np.zeros((5, 6, 2)), fill=(1.0, 0.0, 0.0))
