"""Radau's Jacobian refreshed in its velocity columns only, on a small dead fish in the vortex
street (velocity-dependent hydrodynamic loads, position-dependent flow)."""

import numpy as np
import pytest

from softloco.integrate.carry import C_JAC_CURRENT, C_NFEV, C_NJEV, N_COUNTERS
from softloco.integrate.laws import compile_laws
from softloco.integrate.radau import JAC_FULL, JAC_VELOCITIES, jacobian
from softloco.integrate.runner import run_system
from softloco.integrate.system import Q_START, derivative
from softloco.loads.points import compile_point_loads
from softloco.scenarios import dead_fish_kvs

RTOL = 1e-5


@pytest.fixture(scope="module")
def fish():
    """A 6-segment fish's system and two states of it (n,) (the chart's theta zero)."""
    p = dead_fish_kvs.FishParameters()
    model = dead_fish_kvs.build_model(p, segments=6, gauss_points=2)
    point_loads, _, _ = compile_point_loads(model, dead_fish_kvs.loads(p, p.street(True)))
    system = run_system(model, compile_laws(model, None, None), point_loads, False, False)
    n = Q_START + model.nq + model.nv
    rng = np.random.default_rng(4)
    states = []
    for _ in range(2):
        y = np.zeros(n)
        y[6:] = rng.normal(scale=0.2, size=n - 6)
        y[6] += 0.3                                  # drifting forward, against the stream
        states.append(y)
    return system, model.nq, states


def _jacobian(system, t, y, jac, velocities_only=False):
    """``jac`` (n, n) refreshed at (t, y) (whole or in its velocity columns), its counters."""
    f = np.empty_like(y)
    derivative(system, t, np.eye(4), y, f)
    counters = np.zeros(N_COUNTERS, dtype=np.int64)
    jacobian(system, t, np.eye(4), y, f, RTOL, np.full(y.size, 1e-8), jac, counters,
             velocities_only)
    return counters


def test_velocity_columns_are_those_of_a_whole_jacobian(fish):
    system, nq, (y_old, y_new) = fish
    n = y_old.size
    position = np.r_[0:6, Q_START:Q_START + nq]
    velocity = np.setdiff1d(np.arange(n), position)
    old, whole = np.zeros((n, n)), np.zeros((n, n))
    _jacobian(system, 0.1, y_old, old)
    counters = _jacobian(system, 0.2, y_new, whole)
    assert counters[C_JAC_CURRENT] == JAC_FULL and counters[C_NFEV] == n + 1  # (the flow at y)
    part = old.copy()
    counters = _jacobian(system, 0.2, y_new, part, velocities_only=True)
    assert counters[C_JAC_CURRENT] == JAC_VELOCITIES and counters[C_NJEV] == 1
    assert counters[C_NFEV] == velocity.size + 1
    np.testing.assert_array_equal(part[:, velocity], whole[:, velocity])
    np.testing.assert_array_equal(part[:6, :6], whole[:6, :6])    # exact kinematic rows
    np.testing.assert_array_equal(part[6:, position], old[6:, position])
    assert np.abs(old[6:, position] - whole[6:, position]).max() > 0.0  # (a real change)


def test_velocity_columns_reuse_the_flow_to_the_bit(fish):
    """The velocity columns, which reuse the flow sampled once at y, equal to the bit the
    forward differences of evaluations that sample the street themselves."""
    system, nq, (_, y) = fish
    n, t = y.size, 0.2
    jac = np.zeros((n, n))
    _jacobian(system, t, y, jac)
    f, fp = np.empty(n), np.empty(n)
    derivative(system, t, np.eye(4), y, f)
    rows = np.r_[6:12, Q_START + nq:n]
    for col in (6, 9, Q_START + nq, Q_START + nq + 3, n - 1):
        perturbed = y.copy()
        perturbed[col] = y[col] + np.sqrt(np.finfo(float).eps) * max(abs(y[col]), 1e-8 / RTOL)
        derivative(system, t, np.eye(4), perturbed, fp)
        expected = (fp[rows] - f[rows]) / (perturbed[col] - y[col])
        np.testing.assert_array_equal(jac[rows, col], expected)


def test_velocity_columns_equal_central_differences(fish):
    """Forward differences of step sqrt(eps) |y|: their round-off, eps times the right-hand
    side's largest cancelling terms (the light nose segment's accelerations) over the step,
    reaches 1e-4 of a column here."""
    system, nq, (_, y) = fish
    n = y.size
    jac = np.zeros((n, n))
    _jacobian(system, 0.2, y, jac, velocities_only=True)
    plus, minus = np.empty(n), np.empty(n)
    for col in (6, 11, Q_START + nq, n - 1):
        step = 1e-6
        y_plus, y_minus = y.copy(), y.copy()
        y_plus[col] += step
        y_minus[col] -= step
        derivative(system, 0.2, np.eye(4), y_plus, plus)
        derivative(system, 0.2, np.eye(4), y_minus, minus)
        central = (plus - minus) / (2 * step)
        rows = np.r_[6:12, Q_START + nq:n]
        scale = np.abs(central[rows]).max()
        assert scale > 0.0
        assert np.abs(jac[rows, col] - central[rows]).max() < 1e-3 * scale
