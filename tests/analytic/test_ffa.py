"""Floating Frame Approach (the paper's Sect. 5.1-5.2 and Appendix 2) against closed forms.

1. The MAV wing of Sect. 7 (docs/physics.md#mav-parameters: circular leading edge r = 2 mm,
   rho = 1400 kg/m^3, l = 0.07 m, G = 30 MPa, one torsion mode ``sin(pi X / 2l)``). The general
   quadrature of :func:`softloco.dynamics.modal.modal_terms` must give the constants of
   Appendix 2, computed here from their integral definitions in closed form,

       mu0 = rho A l,  mu_x0 = rho A l^2 / 2,  mu_xx0 = rho A l^3 / 3,  mu2 = rho I_p l,
       mu2tau1 = rho I_p int sin(pi X / 2l) dX = rho I_p 2l / pi,
       mu2tautau11 = rho I_p int sin^2 = rho I_p l / 2,
       k_tau = G I_p int (pi / 2l)^2 cos^2 = G I_p pi^2 / (8 l),

   and the body matrices of eq. 49 at random states. Eq. 49 is complete for this wing: the
   twist rotates each section about its own axis, and a circular section's inertia
   ``diag(rho I_p, rho I_p / 2, rho I_p / 2)`` is invariant under that rotation, so the kinetic
   energy ``T = eta^T M eta / 2 + mu2tau1 theta_dot Omega_s + mu2tautau11 theta_dot^2 / 2`` does
   not depend on theta. Hence no centrifugal or gyroscopic term appears in Q_j (dT/dtheta = 0),
   and the only velocity term the spinning sections add to F_j is
   ``b_j = -Omega x (mu2tau1 theta_dot e1)`` (the co-adjoint action on the modal momentum), which
   is the paper's b_j. The exact kinematics thus reproduce eq. 49 term by term (asserted here to
   round-off); nothing the paper drops is non-zero for this wing.

2. A general basis (all four kinds of modes, an elliptic section, large deformation, gravity):
   ``modal_terms`` against an independent Lagrangian derivation written in this file, with the
   kinetic energy of the sections' exact motion (scipy rotations) and the Hamel equations of the
   floating frame, ``d/dt dT/d eta = ad_eta^T dT/d eta + F`` and
   ``d/dt dT/d r_dot - dT/dr = Q``.

3. Small vibrations of a clamped uniform beam (docs/physics.md#floating-frame-discretization,
   docs/physics.md#reference-values), from the forward
   dynamics of the model with the base clamped (``base_acceleration = 0``): torsion
   ``(2n - 1)(pi / 2l) sqrt(G J_t / (rho I_p))``, stretching ``(2n - 1)(pi / 2l) sqrt(E / rho)``
   and Euler-Bernoulli bending in both planes. The modal body keeps the rotary inertia of its
   sections (a Rayleigh beam): with a Euler-Bernoulli mode w the one-mode frequency is exactly
   ``omega_EB^2 / (1 + (I / A) int w'^2 / int w^2)``, and that is the analytic value used.
"""

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.optimize
from scipy.spatial.transform import Rotation

import softloco
from softloco.bodies import (
    Beam,
    CantileverModes,
    CircularSection,
    EllipticSection,
    NumericalModes,
    RitzPolynomials,
    TabulatedModes,
)
from softloco.bodies.ffa import FloatingFrame, compile_modal_body
from softloco.dynamics.modal import modal_terms

# --------------------------------------------------------------------------------------------
# Independent helpers
# --------------------------------------------------------------------------------------------


def hat(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def coad(eta):
    """ad_eta^T with ad_eta = [[W^, V^], [0, W^]] (docs/physics.md#conventions)."""
    out = np.zeros((6, 6))
    out[:3, :3] = out[3:, 3:] = hat(eta[3:])
    out[:3, 3:] = hat(eta[:3])
    return out.T


def cantilever_roots(count):
    """beta_n l of a clamped-free Euler-Bernoulli beam: roots of 1 + cos x cosh x = 0."""
    return np.array([scipy.optimize.brentq(lambda x: 1.0 + np.cos(x) * np.cosh(x),
                                           (n - 0.5) * np.pi - 1.0, (n - 0.5) * np.pi + 1.0,
                                           xtol=1e-15) for n in range(1, count + 1)])


def eb_mode(beta_l, X, length):
    """Clamped-free Euler-Bernoulli mode of root beta_l at X, unit tip deflection: (w, w')."""
    b = beta_l / length
    s = (np.cosh(beta_l) + np.cos(beta_l)) / (np.sinh(beta_l) + np.sin(beta_l))
    tip = np.cosh(beta_l) - np.cos(beta_l) - s * (np.sinh(beta_l) - np.sin(beta_l))
    x = b * X
    w = np.cosh(x) - np.cos(x) - s * (np.sinh(x) - np.sin(x))
    slope = b * (np.sinh(x) + np.sin(x) - s * (np.cosh(x) - np.cos(x)))
    return w / tip, slope / tip


def rotary_ratio(beta_l, length):
    """int w'^2 / int w^2 of a cantilever mode (1/m^2), by adaptive quadrature."""
    num = scipy.integrate.quad(lambda X: eb_mode(beta_l, X, length)[1] ** 2, 0.0, length,
                               epsabs=0.0, epsrel=1e-13, limit=200)[0]
    den = scipy.integrate.quad(lambda X: eb_mode(beta_l, X, length)[0] ** 2, 0.0, length,
                               epsabs=0.0, epsrel=1e-13, limit=200)[0]
    return num / den


def terms(body, r, dr, eta, gravity=(0.0, 0.0, 0.0)):
    """modal_terms of a compiled ModalBody: M, Mc, m, F, Q."""
    return modal_terms(body.scalars, body.inertia, body.shapes, body.count, body.stiffness,
                       body.damping, np.asarray(r, dtype=float), np.asarray(dr, dtype=float),
                       np.asarray(eta, dtype=float), np.asarray(gravity, dtype=float))


def clamped(beam, basis, inertia_points=12):
    """A modal beam clamped to a rigid base; no gravity."""
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    builder.add_base("clamp", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    builder.add_beam("rod", beam, parent="clamp",
                     discretization=FloatingFrame(basis, inertia_points=inertia_points))
    return builder.build()


def frequencies_from_dynamics(model, step=1e-6):
    """Natural frequencies (rad/s, ascending) of the clamped model from its forward dynamics:
    ``r_ddot = -A r`` about rest, A by central differences of the modal accelerations."""
    block = model.joint_slice("rod.modes")
    n = block.stop - block.start
    A = np.empty((n, n))
    for k in range(n):
        accelerations = []
        for sign in (1.0, -1.0):
            q = np.zeros(model.nq)
            q[block.start + k] = sign * step
            result = softloco.forward_dynamics(model, softloco.State.at_rest(model, q=q),
                                               base_acceleration=np.zeros(6))
            accelerations.append(result.joint_acceleration[block])
        A[:, k] = -(accelerations[0] - accelerations[1]) / (2.0 * step)
    eigenvalues = np.linalg.eigvals(A)
    assert np.all(np.abs(eigenvalues.imag) < 1e-9 * np.abs(eigenvalues)), eigenvalues
    return np.sort(np.sqrt(eigenvalues.real))


def frequencies_from_matrices(model):
    """Natural frequencies from the generalized eigenproblem of the model's modal stiffness
    (ModalBody.stiffness) and modal mass (``m`` of modal_terms at rest)."""
    body = model.modal_bodies[model.body_index("rod")]
    _, _, m, _, _ = terms(body, np.zeros(body.count), np.zeros(body.count), np.zeros(6))
    return np.sqrt(scipy.linalg.eigh(body.stiffness, m, eigvals_only=True))


# --------------------------------------------------------------------------------------------
# 1. The MAV wing (Appendix 2, eq. 49)
# --------------------------------------------------------------------------------------------

WING_LENGTH, WING_RADIUS, WING_DENSITY, WING_SHEAR = 0.07, 2.0e-3, 1400.0, 30.0e6
WING_AREA = np.pi * WING_RADIUS**2
WING_POLAR = np.pi * WING_RADIUS**4 / 2.0


def wing_constants():
    """Appendix 2's constants from their integral definitions, in closed form."""
    rho, l, A, Ip = WING_DENSITY, WING_LENGTH, WING_AREA, WING_POLAR
    return {
        "mu0": rho * A * l, "mu_x0": rho * A * l**2 / 2.0, "mu_xx0": rho * A * l**3 / 3.0,
        "mu2": rho * Ip * l, "mu2tau1": rho * Ip * 2.0 * l / np.pi,
        "mu2tautau11": rho * Ip * l / 2.0, "k_tau": WING_SHEAR * Ip * np.pi**2 / (8.0 * l),
    }


def wing_body(inertia_points=12):
    # E is required by Beam but plays no part in a torsion mode (its strain has twist only)
    beam = Beam(WING_LENGTH, CircularSection(WING_RADIUS), WING_DENSITY,
                young_modulus=3.0 * WING_SHEAR, shear_modulus=WING_SHEAR, strains="torsion")
    return compile_modal_body(beam, FloatingFrame(CantileverModes(WING_LENGTH, torsion=1),
                                                  inertia_points=inertia_points))


def eq49(c, eta, theta, theta_dot):
    """The wing's generalized Newton-Euler model, eq. 49 of the paper written out (no external
    load): M_j, F_j, coupling M_j, m_j, Q_j."""
    V, W = eta[:3], eta[3:]
    m = c["mu0"]
    ms = np.array([c["mu_x0"], 0.0, 0.0])
    J = np.diag([c["mu2"], c["mu_xx0"] + 0.5 * c["mu2"], c["mu_xx0"] + 0.5 * c["mu2"]])
    M = np.block([[m * np.eye(3), hat(ms).T], [hat(ms), J]])
    b = theta_dot * np.array([0.0, -c["mu2tau1"] * W[2], c["mu2tau1"] * W[1]])
    force = m * np.cross(V, W) - np.cross(W, np.cross(W, ms))
    moment_rigid = np.cross(ms, np.cross(V, W)) - np.cross(W, J @ W)
    coupling = np.array([[0.0, 0.0, 0.0, c["mu2tau1"], 0.0, 0.0]])
    return dict(M=M, force=force, moment_rigid=moment_rigid, b=b, coupling=coupling,
                m=np.array([[c["mu2tautau11"]]]), Q=np.array([-c["k_tau"] * theta]))


def test_appendix_2_constants_match_the_reference_table():
    """The closed forms give the values printed in docs/physics.md#mav-parameters (to their digits),
    and the first torsion frequency 522.80 Hz."""
    c = wing_constants()
    printed = {"mu0": 1.2315e-3, "mu_x0": 4.310e-5, "mu_xx0": 2.011e-6, "mu2": 2.463e-9,
               "mu2tau1": 1.568e-9, "mu2tautau11": 1.2315e-9, "k_tau": 1.329e-2}
    for name, value in printed.items():
        assert c[name] == pytest.approx(value, rel=5e-4), name   # largest: mu_xx0, 2.3e-4
    frequency = np.sqrt(c["k_tau"] / c["mu2tautau11"]) / (2.0 * np.pi)
    assert frequency == pytest.approx(522.8036, rel=1e-7)


@pytest.mark.parametrize("points", [12, 4])
def test_wing_quadrature_reproduces_appendix_2_constants(points):
    """The general quadrature (12 points by default; the paper uses 4) at rest against the
    closed forms. Measured: 12 points, all <= 6e-16; 4 points, all <= 6e-16 but mu2tau1
    (-2.3e-8: 4 Gauss points do not integrate sin exactly)."""
    c = wing_constants()
    body = wing_body(points)
    M, Mc, m, F, Q = terms(body, [0.0], [0.0], np.zeros(6))
    got = {"mu0": M[0, 0], "mu_x0": M[5, 1], "mu_xx0": M[5, 5] - 0.5 * M[3, 3], "mu2": M[3, 3],
           "mu2tau1": Mc[0, 3], "mu2tautau11": m[0, 0], "k_tau": body.stiffness[0, 0]}
    for name, exact in c.items():
        tolerance = 1e-7 if (points == 4 and name == "mu2tau1") else 1e-10
        assert abs(got[name] / exact - 1.0) < tolerance, (name, got[name] / exact - 1.0)
    # the structure of eq. 49 at rest, and the rigid inertia the builder uses for the body
    expected = eq49(c, np.zeros(6), 0.0, 0.0)
    scale = np.sqrt(np.outer(np.diag(expected["M"]), np.diag(expected["M"])))
    assert np.abs((M - expected["M"]) / scale).max() < 1e-12
    coupling_tolerance = 1e-7 if points == 4 else 1e-12
    assert np.abs(Mc - expected["coupling"]).max() < coupling_tolerance * c["mu2tau1"]
    assert np.abs(F).max() == 0.0 and np.abs(Q).max() == 0.0
    rigid = body.rigid_inertia.matrix()
    assert np.abs((rigid - expected["M"]) / scale).max() < 1e-12


def test_wing_body_matrices_equal_eq_49_at_random_states():
    """modal_terms (exact section kinematics, 12 points) against eq. 49 at random floating-frame
    twists, twist angles (up to 1 rad) and twist rates. F is checked in two parts: the rigid
    part (theta_dot = 0) and the paper's b_j = F(theta_dot) - F(0). Measured over 8 states:
    M, m, coupling <= 6e-16 (normalised), rigid F <= 2.4e-16, b_j <= 4e-13, Q <= 6e-16."""
    c = wing_constants()
    body = wing_body()
    rng = np.random.default_rng(49)
    for _ in range(8):
        eta = np.concatenate((rng.normal(0.0, 1.0, 3), rng.normal(0.0, 100.0, 3)))
        theta, theta_dot = rng.uniform(-1.0, 1.0), rng.normal(0.0, 300.0)
        expected = eq49(c, eta, theta, theta_dot)
        M, Mc, m, F, Q = terms(body, [theta], [theta_dot], eta)
        _, _, _, F_still, _ = terms(body, [theta], [0.0], eta)
        scale = np.sqrt(np.outer(np.diag(expected["M"]), np.diag(expected["M"])))
        assert np.abs((M - expected["M"]) / scale).max() < 1e-12
        assert np.abs(Mc - expected["coupling"]).max() < 1e-12 * c["mu2tau1"]
        assert abs(m[0, 0] / expected["m"][0, 0] - 1.0) < 1e-12
        V, W = eta[:3], eta[3:]
        force_scale = c["mu0"] * np.linalg.norm(V) * np.linalg.norm(W) \
            + c["mu_x0"] * np.linalg.norm(W) ** 2
        moment_scale = c["mu_x0"] * np.linalg.norm(V) * np.linalg.norm(W) \
            + c["mu_xx0"] * np.linalg.norm(W) ** 2
        assert np.linalg.norm(F_still[:3] - expected["force"]) < 1e-12 * force_scale
        assert np.linalg.norm(F_still[3:] - expected["moment_rigid"]) < 1e-12 * moment_scale
        b = F - F_still
        assert np.linalg.norm(b[:3]) < 1e-12 * force_scale
        assert np.linalg.norm(b[3:] - expected["b"]) < 1e-10 * np.linalg.norm(expected["b"])
        # Q_j = -k theta: no velocity-dependent term (they would scale as mu2tau1 |W|^2)
        q_scale = c["k_tau"] * abs(theta) + c["mu2tau1"] * np.linalg.norm(W) ** 2
        assert abs(Q[0] - expected["Q"][0]) < 1e-12 * q_scale


def test_elliptic_leading_edge_departs_from_eq_49():
    """Counter-check that the comparison above can fail: with a non-circular section the
    twisted sections' inertia depends on theta, which eq. 49 (written for a section invariant
    under the twist) does not have; the exact quadrature sees it (the Lagrangian test below
    checks those terms). Here (I_n - I_a) / (I_n + I_a) = -0.6 (a = 2b); measured
    M[4, 5] = -0.227 M[3, 3] at theta = 0.8 rad (0 at theta = 0)."""
    beam = Beam(WING_LENGTH, EllipticSection(2.0 * WING_RADIUS, WING_RADIUS), WING_DENSITY,
                young_modulus=3.0 * WING_SHEAR, shear_modulus=WING_SHEAR, strains="torsion")
    body = compile_modal_body(beam, FloatingFrame(CantileverModes(WING_LENGTH, torsion=1)))
    M0, _, _, _, _ = terms(body, [0.0], [0.0], np.zeros(6))
    M1, _, _, _, _ = terms(body, [0.8], [0.0], np.zeros(6))
    assert abs(M0[4, 5]) < 1e-15 * M0[3, 3]
    assert abs(M1[4, 5]) > 0.1 * M0[3, 3], M1[4, 5] / M0[3, 3]


# --------------------------------------------------------------------------------------------
# 2. Independent Lagrangian derivation for a general basis
# --------------------------------------------------------------------------------------------


def left_jacobian(theta):
    """J_l(theta) of SO(3): d/dt exp(theta^) = (J_l theta_dot)^ exp(theta^)."""
    t = np.linalg.norm(theta)
    K = hat(theta)
    if t < 1e-8:
        return np.eye(3) + 0.5 * K + K @ K / 6.0
    return np.eye(3) + (1.0 - np.cos(t)) / t**2 * K + (t - np.sin(t)) / t**3 * K @ K


def generalized_inertia(beam, basis, X, w, r):
    """G(r) (6 + ne, 6 + ne) with T = [eta; r_dot]^T G [eta; r_dot] / 2, from the sections'
    exact motion: centroid at X e1 + Phi_d r, frame exp((Phi_r r)^), section inertia
    rho diag(A, A, A, I_n + I_a, I_n, I_a)."""
    p = beam.section.properties(X)
    rho = beam.density
    d, rot, _, _ = basis.evaluate(X)
    ne = r.size
    G = np.zeros((6 + ne, 6 + ne))
    for n in range(X.size):
        theta = rot[n] @ r
        R = Rotation.from_rotvec(theta).as_matrix()
        position = np.array([X[n], 0.0, 0.0]) + d[n] @ r
        linear = np.hstack((np.eye(3), -hat(position), d[n]))          # centroid velocity
        angular = np.hstack((np.zeros((3, 3)), np.eye(3), left_jacobian(theta) @ rot[n]))
        in_section = R.T @ angular                                      # section-frame spin
        D = rho * np.diag([p.I_n[n] + p.I_a[n], p.I_n[n], p.I_a[n]])
        G += w[n] * (rho * p.area[n] * linear.T @ linear + in_section.T @ D @ in_section)
    return G


def lagrangian_terms(beam, basis, X, w, r, dr, eta, gravity, K, D, step=1e-5):
    """M, Mc, m, F, Q of eq. 17 from the Hamel equations of T(eta, r, r_dot) (see module doc)."""
    ne = r.size
    G = generalized_inertia(beam, basis, X, w, r)
    v = np.concatenate((eta, dr))
    dG = []
    for k in range(ne):
        e = np.zeros(ne)
        e[k] = step
        dG.append((generalized_inertia(beam, basis, X, w, r + e)
                   - generalized_inertia(beam, basis, X, w, r - e)) / (2.0 * step))
    G_dot = sum(dr[k] * dG[k] for k in range(ne))
    # gravity: virtual work of rho A g on the centroids
    p = beam.section.properties(X)
    d, _, _, _ = basis.evaluate(X)
    F_g, Q_g = np.zeros(6), np.zeros(ne)
    for n in range(X.size):
        mass = w[n] * beam.density * p.area[n]
        position = np.array([X[n], 0.0, 0.0]) + d[n] @ r
        F_g += mass * np.concatenate((gravity, np.cross(position, gravity)))
        Q_g += mass * d[n].T @ gravity
    F = coad(eta) @ (G[:6] @ v) - G_dot[:6] @ v + F_g
    Q = (0.5 * np.array([v @ dG[k] @ v for k in range(ne)]) - G_dot[6:] @ v + Q_g
         - K @ r - D @ dr)
    return G[:6, :6], G[6:, :6], G[6:, 6:], F, Q


def test_left_jacobian_helper_against_scipy():
    rng = np.random.default_rng(3)
    theta, rate = rng.normal(size=3), rng.normal(size=3)
    h = 1e-6
    R = Rotation.from_rotvec
    dR = (R(theta + h * rate).as_matrix() - R(theta - h * rate).as_matrix()) / (2 * h)
    spin = dR @ R(theta).as_matrix().T
    assert np.abs(spin - hat(left_jacobian(theta) @ rate)).max() < 1e-9


def test_general_modal_terms_match_an_independent_lagrangian_derivation():
    """All four kinds of modes (stretch, twist, bending in both planes), an elliptic section,
    large deformation (tip deflections of 10-20 % of the span, twist up to 0.6 rad), random
    twists, gravity and damping. Measured: matrices <= 3e-16, F <= 2e-11 and the inertial and
    gravity part of Q <= 3e-11 relative (the finite differences of G in the reference)."""
    length = 0.5
    beam = Beam(length, EllipticSection(0.02, 0.01), 1200.0, young_modulus=5e6,
                shear_modulus=2e6, strains="reissner", damping=(1e-2, 1e-2, 1e-2, 1e-3, 1e-3, 1e-3))
    basis = CantileverModes(length, torsion=1, axial=1, bending_n=2, bending_a=1)
    body = compile_modal_body(beam, FloatingFrame(basis))
    X, w = body.scalars[:, 0], body.scalars[:, 1]
    rng = np.random.default_rng(17)
    for _ in range(4):
        r = np.array([rng.uniform(-0.6, 0.6), rng.uniform(-0.02, 0.02),
                      *rng.uniform(-0.1, 0.1, 2), rng.uniform(-0.1, 0.1)])
        dr = rng.normal(0.0, 1.0, body.count)
        eta = rng.normal(0.0, 1.0, 6)
        gravity = rng.normal(0.0, 10.0, 3)
        got = terms(body, r, dr, eta, gravity)
        ref = lagrangian_terms(beam, basis, X, w, r, dr, eta, gravity, body.stiffness,
                               body.damping)
        for name, a, b in zip(("M", "Mc", "m"), got[:3], ref[:3], strict=True):
            assert np.abs(a - b).max() < 1e-12 * np.abs(b).max(), name
        F, Q = got[3], got[4]
        F_ref, Q_ref = ref[3], ref[4]
        assert np.linalg.norm(F[:3] - F_ref[:3]) < 1e-8 * np.linalg.norm(F_ref[:3])
        assert np.linalg.norm(F[3:] - F_ref[3:]) < 1e-8 * np.linalg.norm(F_ref[3:])
        # Q is dominated by -K r: compare its inertial and gravity part on its own scale
        elastic = body.stiffness @ r + body.damping @ dr
        assert np.linalg.norm((Q + elastic) - (Q_ref + elastic)) < 1e-8 * np.linalg.norm(
            Q_ref + elastic)


# --------------------------------------------------------------------------------------------
# 3. Modal frequencies of a clamped uniform beam
# --------------------------------------------------------------------------------------------

LENGTH, DENSITY, YOUNG, SHEAR = 1.0, 1000.0, 2.0e9, 0.8e9
HALF_WIDTH, HALF_HEIGHT = 2.0e-4, 1.0e-4          # along n and along a: I_a = 4 I_n


def uniform_beam():
    return Beam(LENGTH, EllipticSection(HALF_WIDTH, HALF_HEIGHT), DENSITY, young_modulus=YOUNG,
                shear_modulus=SHEAR, strains="reissner")


def analytic_frequencies(kind, count):
    """Exact frequencies (rad/s) of the uniform clamped-free beam of :func:`uniform_beam` for the
    Galerkin model on cantilever modes: exact for torsion and stretch; Euler-Bernoulli with the
    first-order rotary-inertia correction for bending (second order < 1e-12 here)."""
    a, b, l = HALF_WIDTH, HALF_HEIGHT, LENGTH
    area = np.pi * a * b
    I_n, I_a = np.pi * a * b**3 / 4.0, np.pi * a**3 * b / 4.0
    odd = (2 * np.arange(1, count + 1) - 1) * np.pi / (2.0 * l)
    if kind == "torsion":
        J_t = np.pi * a**3 * b**3 / (a**2 + b**2)
        return odd * np.sqrt(SHEAR * J_t / (DENSITY * (I_n + I_a)))
    if kind == "axial":
        return odd * np.sqrt(YOUNG / DENSITY)
    I = I_a if kind == "bending_n" else I_n        # deflection along n bends about a
    roots = cantilever_roots(count)
    eb = roots**2 * np.sqrt(YOUNG * I / (DENSITY * area * l**4))
    return eb * np.array([1.0 - 0.5 * (I / area) * rotary_ratio(x, l) for x in roots])


@pytest.mark.parametrize("kind", ["torsion", "axial", "bending_n", "bending_a"])
def test_one_mode_gives_its_analytic_frequency(kind):
    """One cantilever mode alone. For bending the exact one-mode value
    omega_EB / sqrt(1 + (I/A) int w'^2 / int w^2) is used. Measured: <= 4e-12."""
    model = clamped(uniform_beam(), CantileverModes(LENGTH, **{kind: 1}))
    omega = frequencies_from_dynamics(model)
    if kind.startswith("bending"):
        a, b = HALF_WIDTH, HALF_HEIGHT
        I = np.pi * a**3 * b / 4.0 if kind == "bending_n" else np.pi * a * b**3 / 4.0
        area = np.pi * a * b
        root = cantilever_roots(1)[0]
        exact = root**2 * np.sqrt(YOUNG * I / (DENSITY * area * LENGTH**4)) / np.sqrt(
            1.0 + (I / area) * rotary_ratio(root, LENGTH))
    else:
        exact = analytic_frequencies(kind, 1)[0]
    assert abs(omega[0] / exact - 1.0) < 1e-9, omega[0] / exact - 1.0


def test_several_bending_modes_in_both_planes():
    """Four cantilever bending modes in each plane in one body: the generalized eigenvalues are
    the first four Euler-Bernoulli frequencies of each plane (with the rotary-inertia shift,
    7e-7 for the fourth in-plane mode). Measured <= 1e-12 (12 or 24 inertia points); both ways of
    getting them (forward dynamics, eigenproblem of the model's K and m) agree to 1e-13."""
    model = clamped(uniform_beam(), CantileverModes(LENGTH, bending_n=4, bending_a=4))
    omega = frequencies_from_dynamics(model)
    exact = np.sort(np.concatenate((analytic_frequencies("bending_n", 4),
                                    analytic_frequencies("bending_a", 4))))
    assert np.abs(omega / exact - 1.0).max() < 1e-8, omega / exact - 1.0
    assert np.abs(frequencies_from_matrices(model) / omega - 1.0).max() < 1e-8


@pytest.mark.parametrize("kind", ["torsion", "axial"])
def test_several_torsion_or_stretch_modes(kind):
    """Three torsion (or stretch) modes: (2n - 1) times the first frequency. Measured 2e-16."""
    model = clamped(uniform_beam(), CantileverModes(LENGTH, **{kind: 3}))
    omega = frequencies_from_dynamics(model)
    exact = analytic_frequencies(kind, 3)
    assert np.abs(omega / exact - 1.0).max() < 1e-9, omega / exact - 1.0


def test_mixed_basis_modes_decouple():
    """A basis of every kind at once: at rest the kinds do not couple, so its frequencies are
    the union of the separate ones (the eigenproblem of the model's K and m; the frequencies span
    four decades). Measured 4e-14."""
    basis = CantileverModes(LENGTH, torsion=2, axial=1, bending_n=2, bending_a=2)
    omega = np.sort(frequencies_from_matrices(clamped(uniform_beam(), basis)))
    exact = np.sort(np.concatenate([analytic_frequencies(kind, n) for kind, n in
                                    (("torsion", 2), ("axial", 1), ("bending_n", 2),
                                     ("bending_a", 2))]))
    assert np.abs(omega / exact - 1.0).max() < 1e-8, omega / exact - 1.0


def test_ritz_polynomials_converge_to_the_first_bending_frequency_from_above():
    """Rayleigh-Ritz on (X/l)^2 .. (X/l)^(n+1), n = 1..6, from the eigenproblem of the model's
    modal stiffness and mass. Reference: the first frequency with the rotary-inertia correction
    (the model's exact value). The one-term value is known in closed form:
    omega^2 = 20 EI / (rho A l^4) / (1 + (I/A) 20 / (3 l^2)) (measured 7e-16). Measured errors:
    0.272, 4.75e-3, 3.02e-4, 1.54e-6, 3.85e-8, 8.1e-11."""
    radius = 1e-4
    beam = Beam(LENGTH, CircularSection(radius), DENSITY, young_modulus=YOUNG,
                shear_modulus=SHEAR, strains="kirchhoff")
    I_over_A = radius**2 / 4.0
    scale = np.sqrt(YOUNG * I_over_A / (DENSITY * LENGTH**4))
    root = cantilever_roots(1)[0]
    exact = root**2 * scale * (1.0 - 0.5 * I_over_A * rotary_ratio(root, LENGTH))
    errors = []
    for n in range(1, 7):
        omega = frequencies_from_matrices(clamped(beam, RitzPolynomials(LENGTH, bending_n=n)))
        errors.append(omega[0] / exact - 1.0)
        if n == 1:
            one_term = np.sqrt(20.0) * scale / np.sqrt(1.0 + I_over_A * 20.0 / (3.0 * LENGTH**2))
            assert abs(omega[0] / one_term - 1.0) < 1e-12
    errors = np.array(errors)
    assert np.all(np.diff(errors) < 0.0), errors          # nested subspaces: monotone
    assert np.all(errors[:5] > 0.0), errors               # an upper bound (>> round-off here)
    assert abs(errors[5]) < 1e-9, errors
    assert errors[3] < 1e-5 and errors[4] < 1e-7, errors


def test_tabulated_analytic_modes_give_the_analytic_frequencies():
    """The analytic cantilever modes sampled at 101 points as TabulatedModes (cubic splines):
    the first three in-plane frequencies. Measured 7e-9, -2.8e-7, 3.7e-7 relative to the same
    modes in closed form (CantileverModes), which are within 1e-5 of Euler-Bernoulli (the
    rotary-inertia shift: -5.8e-7, -4.1e-6, -9.7e-6)."""
    beam = Beam(LENGTH, CircularSection(1e-3), DENSITY, young_modulus=YOUNG,
                shear_modulus=SHEAR, strains="planar-bending")
    X = np.linspace(0.0, LENGTH, 101)
    d, rot, _, _ = CantileverModes(LENGTH, bending_n=3).evaluate(X)
    tabulated = frequencies_from_dynamics(clamped(beam, TabulatedModes(X, d, rot)))
    closed = frequencies_from_dynamics(clamped(beam, CantileverModes(LENGTH, bending_n=3)))
    assert np.abs(tabulated / closed - 1.0).max() < 1e-5, tabulated / closed - 1.0
    roots = cantilever_roots(3)
    eb = roots**2 * np.sqrt(YOUNG * 1e-6 / 4.0 / (DENSITY * LENGTH**4))
    assert np.abs(closed / eb - 1.0).max() < 2e-5


def test_natural_frequencies_of_a_modal_model():
    from softloco.dynamics.statics import natural_frequencies

    model = clamped(uniform_beam(), CantileverModes(LENGTH, bending_n=2))
    omega, _ = natural_frequencies(model)
    assert np.abs(omega / frequencies_from_dynamics(model) - 1.0).max() < 1e-6


# NumericalModes of a slender planar beam, compared with the analytic modes --------------------

NUMERICAL_SEGMENTS = 100


@pytest.fixture(scope="module")
def numerical():
    beam = Beam(LENGTH, CircularSection(1e-3), DENSITY, young_modulus=YOUNG,
                shear_modulus=SHEAR, strains="planar-bending")
    return beam, NumericalModes(beam, 3, segments=NUMERICAL_SEGMENTS)


def _normalised(numerical_basis, X):
    """Displacement along n and rotation about a of each numerical mode, scaled to a unit tip
    deflection."""
    d, rot, _, _ = numerical_basis.evaluate(X)
    tip = d[-1, 1]
    return d / tip, rot / tip


def test_numerical_modes_displacements_match_the_analytic_shapes(numerical):
    """The numerical modes of a slender planar cantilever (100 segments) against the
    Euler-Bernoulli shapes, unit tip deflection. Measured max differences 1.7e-5, 2.2e-4,
    6.6e-4."""
    _, basis = numerical
    X = np.linspace(0.0, LENGTH, 41)
    d, rot = _normalised(basis, X)
    roots = cantilever_roots(3)
    for k in range(3):
        w, _ = eb_mode(roots[k], X, LENGTH)
        assert np.abs(d[:, 1, k] - w).max() < 1e-3, (k, np.abs(d[:, 1, k] - w).max())
        assert np.abs(d[:, [0, 2], k]).max() < 1e-9    # in-plane: no stretch, no deflection
        assert np.abs(rot[:, :2, k]).max() < 1e-9      # along a


def test_numerical_modes_rotations_match_the_analytic_slopes(numerical):
    """Phi_r vanishes at the clamp and follows w' (unit tip deflection). Measured max
    differences 4.2e-5, 2.2e-4, 5.8e-4 of max |w'| (before the fix of 2745e6b the rotations
    were the chord slopes half a segment ahead: 1.3e-2, 2.3e-2, 3.9e-2, and Phi_r(0) != 0)."""
    _, basis = numerical
    X = np.linspace(0.0, LENGTH, 41)
    _, rot = _normalised(basis, X)
    roots = cantilever_roots(3)
    for k in range(3):
        _, slope = eb_mode(roots[k], X, LENGTH)
        error = np.abs(rot[:, 2, k] - slope).max() / np.abs(slope).max()
        assert error < 2e-3, (k, error)
        assert abs(rot[0, 2, k]) < 1e-9 * np.abs(slope).max()


def test_numerical_modes_give_the_analytic_frequencies(numerical):
    """A modal body on the three numerical modes: its frequencies are Euler-Bernoulli's within
    1e-3. Measured -4.6e-5, -2.4e-4, -5.0e-4 (12 inertia points; -2.0e-5, -1.4e-4, -3.3e-4 with
    the quadrature converged). They fall BELOW the exact values: the sampled shapes are not
    exactly shear-free (max |w' - Phi_r| / max |Phi_r| = 6e-5, 3.7e-4, 1.0e-3) and the modal
    stiffness keeps only the free strains, so the Rayleigh-Ritz upper bound does not hold for
    them."""
    beam, basis = numerical
    omega = frequencies_from_dynamics(clamped(beam, basis))
    roots = cantilever_roots(3)
    eb = roots**2 * np.sqrt(YOUNG * 1e-6 / 4.0 / (DENSITY * LENGTH**4))
    assert np.abs(omega / eb - 1.0).max() < 1e-3, omega / eb - 1.0
