"""Small vibrations of discretized Cosserat beams against the classical beam solutions.

Euler-Bernoulli bending (docs/physics.md#reference-values): cantilever ``omega_n = (beta_n l)^2
sqrt(EI / (mu l^4))`` with ``beta_n l = 1.875104, 4.694091, 7.854757`` and free-free
``4.730041, 7.853205``; uniform torsion of a cantilever ``omega_n = (2n - 1) (pi / 2l)
sqrt(G J_t / (rho J_polar))``.

The discrete model carries the rotary inertia of its sections (a Rayleigh beam): the sections
here are slender (r / l = 1e-3, a rotary-inertia shift of order (beta r)^2 / 4 < 2e-5, far below
the discretization errors measured) so that the Euler-Bernoulli values apply. The clamped beams
converge at second order (the root joint standing for [0, h/2],
docs/physics.md#geometrically-exact-discretization); the
fitted orders are asserted.
"""

import numpy as np
import pytest

from softloco.bodies import Beam, CircularSection, EllipticSection
from softloco.dynamics.statics import natural_frequencies

from .beams import cantilever, convergence_order, free_beam

LENGTH = 1.0
DENSITY = 1000.0
YOUNG = 2.0e9
SHEAR = 0.8e9
CANTILEVER = np.array([1.875104, 4.694091, 7.854757])
FREE_FREE = np.array([4.730041, 7.853205])
SIZES = (12, 25, 50)


def bending_scale(EI, mu):
    """sqrt(EI / (mu l^4)), rad/s."""
    return np.sqrt(EI / (mu * LENGTH**4))


def ellipse(a, b):
    """Area, I_n (about n, = int a'^2 dA: bending K2), I_a (bending K3), torsion constant J_t
    and polar moment of an ellipse of half-axes a (along n) and b (along a)."""
    return dict(area=np.pi * a * b, I_n=np.pi * a * b**3 / 4.0, I_a=np.pi * a**3 * b / 4.0,
                J_t=np.pi * a**3 * b**3 / (a**2 + b**2), polar=np.pi * a * b * (a**2 + b**2) / 4.0)


def planar_beam(radius=1e-3 * LENGTH):
    """Planar-bending beam of circular section and its Euler-Bernoulli scale."""
    p = ellipse(radius, radius)
    beam = Beam(LENGTH, CircularSection(radius), DENSITY, young_modulus=YOUNG,
                shear_modulus=SHEAR, strains="planar-bending")
    return beam, bending_scale(YOUNG * p["I_a"], DENSITY * p["area"])


def test_cantilever_in_plane_bending():
    beam, scale = planar_beam()
    exact = CANTILEVER**2 * scale
    errors = []
    for N in SIZES:
        omega, _ = natural_frequencies(cantilever(beam, N), count=3)
        errors.append(omega / exact - 1.0)
    errors = np.array(errors)
    # measured at N = 50: -1.8e-4, -6.4e-4, -1.06e-3
    assert np.all(np.abs(errors[-1]) < 5e-3), errors[-1]
    for mode in range(3):
        order = convergence_order(SIZES, errors[:, mode])
        assert order > 1.7, (mode, order, errors[:, mode])  # measured 2.00


def _family(modes, dof_per_joint, component, count):
    """Indices of the first ``count`` modes whose coordinates are (> 99%) the given component."""
    selected = []
    for i in range(modes.shape[1]):
        shape = modes[:, i].reshape(-1, dof_per_joint)
        if np.sum(shape[:, component] ** 2) > 0.99 * np.sum(shape**2):
            selected.append(i)
        if len(selected) == count:
            return selected
    raise AssertionError(f"fewer than {count} modes of component {component}")


def test_cantilever_out_of_plane_and_in_plane_bending_of_a_3d_beam():
    """An inextensible Kirchhoff beam (twist and both bendings free) with an elliptic section
    (I_a = 4 I_n): the K2 family (bending in (s, a), stiffness E I_n) and the K3 family (in
    (s, n), E I_a) separate and each follows Euler-Bernoulli with its own stiffness."""
    b = 0.5e-3 * LENGTH
    beam = Beam(LENGTH, EllipticSection(2.0 * b, b), DENSITY, young_modulus=YOUNG,
                shear_modulus=SHEAR, strains="inextensible-kirchhoff")
    p = ellipse(2.0 * b, b)
    exact_out = CANTILEVER**2 * bending_scale(YOUNG * p["I_n"], DENSITY * p["area"])
    exact_in = CANTILEVER**2 * bending_scale(YOUNG * p["I_a"], DENSITY * p["area"])
    assert exact_in[0] / exact_out[0] == pytest.approx(2.0)
    errors_out, errors_in = [], []
    for N in SIZES:
        omega, modes = natural_frequencies(cantilever(beam, N))
        # free components per joint: (K1, K2, K3)
        errors_out.append(omega[_family(modes, 3, 1, 3)] / exact_out - 1.0)
        errors_in.append(omega[_family(modes, 3, 2, 3)] / exact_in - 1.0)
    for errors in (np.array(errors_out), np.array(errors_in)):
        assert np.all(np.abs(errors[-1]) < 5e-3), errors[-1]
        for mode in range(3):
            order = convergence_order(SIZES, errors[:, mode])
            assert order > 1.7, (mode, order, errors[:, mode])


def test_free_free_bending():
    """A free-floating beam (its base condensed, zero momentum): the first two flexible
    frequencies. The free ends are exact in this discretization: convergence is faster than
    second order (measured about 4.5)."""
    beam, scale = planar_beam(radius=1e-4 * LENGTH)
    exact = FREE_FREE**2 * scale
    sizes = (5, 10, 20)
    errors = []
    for N in sizes:
        omega, _ = natural_frequencies(free_beam(beam, N), base="free", count=2)
        errors.append(omega / exact - 1.0)
    errors = np.array(errors)
    # measured at N = 20: -2.4e-6, -1.8e-5
    assert np.all(np.abs(errors[-1]) < 1e-4), errors[-1]
    for mode in range(2):
        order = convergence_order(sizes, errors[:, mode])
        assert order > 3.5, (mode, order, errors[:, mode])


@pytest.mark.parametrize("aspect", [1.0, 2.0], ids=["circle", "ellipse"])
def test_cantilever_torsion(aspect):
    """Torsion modes; for the ellipse J_t = pi a^3 b^3 / (a^2 + b^2) differs from J_polar."""
    b = 0.01 * LENGTH
    section = EllipticSection(aspect * b, b)
    beam = Beam(LENGTH, section, DENSITY, young_modulus=YOUNG, shear_modulus=SHEAR,
                strains="torsion")
    p = ellipse(aspect * b, b)
    J_t, J_polar = p["J_t"], p["polar"]
    assert J_t / J_polar == pytest.approx(1.0 if aspect == 1.0 else 16.0 / 25.0)
    n = np.arange(1, 4)
    exact = (2 * n - 1) * np.pi / (2 * LENGTH) * np.sqrt(SHEAR * J_t / (DENSITY * J_polar))
    errors = []
    for N in SIZES:
        omega, _ = natural_frequencies(cantilever(beam, N), count=3)
        errors.append(omega / exact - 1.0)
    errors = np.array(errors)
    # measured at N = 50: -4.1e-5, -3.7e-4, -1.03e-3
    assert np.all(np.abs(errors[-1]) < 5e-3), errors[-1]
    for mode in range(3):
        order = convergence_order(SIZES, errors[:, mode])
        assert order > 1.7, (mode, order, errors[:, mode])
