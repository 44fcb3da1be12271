"""Large-deflection statics and buckling of planar cantilevers against the elastica.

Reference values (docs/physics.md#reference-values) are tabulated to 5 decimals; an independent Kirchhoff
rod BVP (``beams.kirchhoff_rod``, scipy's solve_bvp) reproduces every one of them to its rounding
(|difference| <= 0.5e-5) and serves as the exact solution for the convergence fits.
Beam: EI = 1 N m^2, mu = 1 kg/m, l = 1 m, planar bending (K3, in the plane (s, n)); a load along
-n (world -y) drops the tip in -y.
"""

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize

from softloco import SoftlocoError
from softloco.bodies import Beam, CircularSection, beam_shape, beam_strains
from softloco.dynamics.statics import linearize, natural_frequencies, solve_statics
from softloco.loads import TipLoad

from .beams import cantilever, convergence_order, kirchhoff_rod

LENGTH = 1.0
EI = 1.0
MU = 1.0
RADIUS = 1e-3
SIZES = (12, 25, 50)
ROUNDING = 0.5e-5 + 1e-9   # half a unit of the tables' last digit
TIP_LOAD = {1: (0.30172, 0.05643), 2: (0.49346, 0.16064), 5: (0.71379, 0.38763),
            10: (0.81061, 0.55500)}
SELF_WEIGHT = {1: (0.12347, 0.00875), 5: (0.49591, 0.15334), 10: (0.70020, 0.34365)}
P_CRITICAL = 2.4674   # Euler, clamped-free, EI / l^2
P_BECK = 20.05        # flutter of the follower-loaded cantilever (Beck's column), EI / l^2


def planar_beam():
    return Beam(LENGTH, CircularSection(RADIUS), MU / (np.pi * RADIUS**2),
                stiffness=(1.0, 1.0, 1.0, 1.0, EI, EI), strains="planar-bending")


def tip_drop_and_shortening(model, state):
    tip = beam_shape(model, state, "rod").positions[-1]
    assert abs(tip[2]) < 1e-12
    return np.array([-tip[1] / LENGTH, (LENGTH - tip[0]) / LENGTH])


def _check_large_deflection(table_values, solve, reference):
    """Tabulated values at N = 50 within 0.5 %, and second-order convergence to the BVP."""
    exact = np.array([-reference[1], LENGTH - reference[0]]) / LENGTH
    table = np.array(table_values)
    assert np.all(np.abs(exact - table) <= ROUNDING), (exact, table)
    errors = np.array([solve(N) - exact for N in SIZES])
    relative_to_table = (exact + errors[-1]) / table - 1.0
    assert np.all(np.abs(relative_to_table) < 5e-3), relative_to_table
    for component in range(2):
        order = convergence_order(SIZES, errors[:, component])
        assert order > 1.7, (component, order, errors[:, component])
    return errors


@pytest.mark.parametrize("alpha", sorted(TIP_LOAD))
def test_dead_tip_load_large_deflection(alpha):
    P = alpha * EI / LENGTH**2
    beam = planar_beam()

    def solve(N):
        model = cantilever(beam, N)
        result = solve_statics(model, [TipLoad("rod", (0.0, -P, 0.0, 0.0, 0.0, 0.0))],
                               increments=max(1, alpha // 2))
        return tip_drop_and_shortening(model, result.state)

    sol = kirchhoff_rod(LENGTH, (EI, EI, EI), tip_force=(0.0, -P, 0.0))
    errors = _check_large_deflection(TIP_LOAD[alpha], solve, sol.y[:3, -1])
    # measured at N = 50: relative errors 1.7e-4 to 2.9e-4 (drop and shortening); order 2.0
    assert np.all(np.abs(errors[-1]) < 1e-3)
    if alpha == 1:
        tangent = sol.y[3:12, -1].reshape(3, 3)[:, 0]
        assert np.degrees(np.arctan2(-tangent[1], tangent[0])) == pytest.approx(26.43, abs=0.005)


@pytest.mark.parametrize("weight", sorted(SELF_WEIGHT))
def test_heavy_cantilever_under_self_weight(weight):
    """Gravity in the model (``q l^3 / EI`` = 1, 5, 10), applied by load continuation."""
    q = weight * EI / LENGTH**3
    beam = planar_beam()

    def solve(N):
        model = cantilever(beam, N, gravity=(0.0, -q / MU, 0.0))
        assert model.beams["rod"].beam.mass_per_length(np.array([0.3]))[0] == pytest.approx(MU)
        result = solve_statics(model, increments=max(1, weight // 2))
        return tip_drop_and_shortening(model, result.state)

    sol = kirchhoff_rod(LENGTH, (EI, EI, EI), distributed_force=(0.0, -q, 0.0))
    errors = _check_large_deflection(SELF_WEIGHT[weight], solve, sol.y[:3, -1])
    assert np.all(np.abs(errors[-1]) < 1e-3)
    if weight == 5:
        tangent = sol.y[3:12, -1].reshape(3, 3)[:, 0]
        assert -np.arctan2(tangent[1], tangent[0]) == pytest.approx(0.6970, abs=5e-5)


@pytest.mark.parametrize("N", [10, 50])
def test_pure_tip_moment_closes_the_beam_into_a_circle(N):
    """M = 2 pi EI / l. The exact equilibrium of the discrete beam has every joint at the
    curvature kappa = M / EI; segment k then points at the angle kappa h (k + 1/2), so the nodes
    are the vertices of a regular N-gon inscribed in the circle of radius
    ``R_h = h / (2 sin(kappa h / 2))`` (R_h / R = x / sin x, x = pi / N) and the N chords close it:
    the tip returns onto the root exactly. Bound, from the strains actually found: a curvature
    error d kappa_k over L_k turns everything distal by at most L_k |d kappa_k| with an arm of
    at most l, so ``|tip - root| <= l^2 max_k |kappa_k - M / EI|`` (+ round-off). The tip frame
    lags by kappa h / 2 = pi / N (the free end's last half segment carries no strain)."""
    M = 2.0 * np.pi * EI / LENGTH
    model = cantilever(planar_beam(), N)
    result = solve_statics(model, [TipLoad("rod", (0.0, 0.0, 0.0, 0.0, 0.0, M))])
    X, xi = beam_strains(model, result.state, "rod")
    assert X.size == N
    kappa = M / EI
    curvature_error = np.abs(xi[:, 5] - kappa).max()
    assert curvature_error < 1e-9 * kappa, xi[:, 5]
    assert np.abs(xi[:, [0]] - 1.0).max() < 1e-15 and np.abs(xi[:, 1:5]).max() < 1e-15
    shape = beam_shape(model, result.state, "rod")
    gap = np.linalg.norm(shape.positions[-1] - shape.positions[0])
    bound = LENGTH**2 * curvature_error + 1e-12 * LENGTH
    assert gap <= bound, (gap, bound)   # measured ~1e-15 l
    h = LENGTH / N
    radius = h / (2.0 * np.sin(kappa * h / 2.0))
    centre = np.array([0.0, radius, 0.0])
    distances = np.linalg.norm(shape.positions - centre, axis=1)
    assert np.abs(distances - radius).max() < 1e-12 * LENGTH
    x = np.pi / N
    assert radius / (EI / M) == pytest.approx(x / np.sin(x), rel=1e-12)   # 1 + (pi/N)^2/6 + ...
    tip_tangent = shape.frames[-1][:3, 0]
    lag = np.arctan2(-tip_tangent[1], tip_tangent[0])    # tip angle is 2 pi - lag
    assert 0.0 <= lag <= np.pi / N + 1e-12, lag


def _lowest_stiffness_eigenvalue(model, P, frame="world"):
    lin = linearize(model, loads=[TipLoad("rod", (-P, 0.0, 0.0, 0.0, 0.0, 0.0), frame=frame)])
    assert np.abs(lin.stiffness - lin.stiffness.T).max() < 1e-9 * np.abs(lin.stiffness).max()
    return np.linalg.eigvalsh(0.5 * (lin.stiffness + lin.stiffness.T))[0]


def test_euler_buckling_under_a_dead_axial_load():
    """The tangent stiffness about the straight state, under a compressive dead tip load, loses
    positive definiteness at the discrete critical load, which converges to Euler's P_cr at
    second order; the first natural frequency drops to zero there."""
    pcr = P_CRITICAL * EI / LENGTH**2
    beam = planar_beam()
    sizes = (10, 20, 40)
    errors = []
    for N in sizes:
        model = cantilever(beam, N)
        critical = scipy.optimize.brentq(
            lambda P, m=model: _lowest_stiffness_eigenvalue(m, P), 0.9 * pcr, 1.1 * pcr,
            xtol=1e-9)
        errors.append(critical / pcr - 1.0)
    assert abs(errors[-1]) < 2e-3, errors            # measured -1.3e-4 ... see order
    order = convergence_order(sizes, errors)
    assert order > 1.7, (order, errors)
    model = cantilever(beam, 50)
    assert _lowest_stiffness_eigenvalue(model, 0.98 * pcr) > 0.0
    assert _lowest_stiffness_eigenvalue(model, 1.02 * pcr) < 0.0
    unloaded, _ = natural_frequencies(model, count=1)
    near, _ = natural_frequencies(model, loads=[TipLoad("rod", (-0.98 * pcr, 0, 0, 0, 0, 0))],
                                  count=1)
    # Rayleigh quotient estimate: omega^2 ~ omega_0^2 (1 - P / P_cr)
    assert near[0] / unloaded[0] == pytest.approx(np.sqrt(0.02), rel=0.1)


def _follower_eigenvalues(model, P):
    """Eigenvalues lambda = omega^2 of the (non-symmetric) linearization under a follower
    compressive tip load, sorted by modulus."""
    lin = linearize(model, loads=[TipLoad("rod", (-P, 0.0, 0.0, 0.0, 0.0, 0.0), frame="local")])
    eigenvalues = scipy.linalg.eigvals(lin.stiffness, lin.mass)
    return eigenvalues[np.argsort(np.abs(eigenvalues))]


def test_follower_load_flutter_of_becks_column():
    """A follower load does no static buckling (the stiffness stays regular) but the first two
    modes coalesce into flutter at P = 20.05 EI / l^2; converges at second order."""
    beam = planar_beam()
    sizes = (10, 20, 40)
    errors = []
    for N in sizes:
        model = cantilever(beam, N)
        low, high = 15.0, 25.0
        while high - low > 1e-4:
            middle = 0.5 * (low + high)
            lowest = _follower_eigenvalues(model, middle)[:2]
            if np.abs(lowest.imag).max() > 1e-9 * np.abs(lowest).max():
                high = middle
            else:
                low = middle
        errors.append(low / P_BECK - 1.0)
        # below the flutter load the system is stable: both eigenvalues real and positive
        below = _follower_eigenvalues(model, 0.95 * low)[:2]
        assert np.all(below.real > 0.0) and np.all(np.abs(below.imag) < 1e-9 * np.abs(below))
    # measured -3.0e-2, -7.5e-3, -1.9e-3
    assert abs(errors[-1]) < 3e-3, errors
    order = convergence_order(sizes, errors)
    assert order > 1.7, (order, errors)


def test_natural_frequencies_under_a_follower_load():
    model = cantilever(planar_beam(), 20)
    P = 10.0 * EI / LENGTH**2
    exact = np.sqrt(_follower_eigenvalues(model, P)[0].real)
    try:
        omega, _ = natural_frequencies(
            model, loads=[TipLoad("rod", (-P, 0.0, 0.0, 0.0, 0.0, 0.0), frame="local")], count=1)
    except SoftlocoError:
        return   # refusing a non-conservative load is an acceptable answer
    assert omega[0] == pytest.approx(exact, rel=1e-6)
