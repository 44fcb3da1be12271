"""Quasi-steady blade-element aerodynamics (:mod:`softloco.loads.aerodynamics`, the paper's
Appendix 1.1, eqs. 40-42) against independent references.

1. The coefficients: eq. 42 at hand-computed angles, the Dickinson et al. (1999) fit against its
   formula in degrees (peak lift 1.805 at 45.6 deg), and the folding of the angle.
2. A rigid geometrically exact wing in pure translation at a known angle of attack, set up in
   world coordinates: the magnitudes ``rho c C U^2 / 2`` integrated in closed form (a tapered
   chord, which Gauss quadrature integrates exactly), lift across the motion on the suction side
   (up for a nose-up plate moving forwards, down when it moves backwards), drag against the
   motion, the moment about the leading edge of a force at c/4 (nose-down pitch moment
   ``c/4`` times the normal force), the spanwise flow ignored; the rotational force (sign and
   size, Sane & Dickinson 2002); the flat-plate added mass (kinetic energy of the plate's normal
   and pitch motion, the Munk moment ``-V x P`` of a steadily translating plate); a wind is the
   same as the opposite motion.
   In a wind, the added-mass load is Kirchhoff's in the frame of the air.
3. The same wing as a floating-frame body with a torsion mode: at zero deformation it gives the
   wrench of the geometrically exact wing and of the closed form; at a general state (twisted,
   twisting, wind, rotational force, elliptic chord) each blade force equals an independent
   world-frame evaluation with the section kinematics written out (twist ``r sin(pi X / 2l)``
   about the span), and the body wrench and the modal force equal the virtual-power
   projections of those forces (``Q = sum w sin(pi X / 2l) m_span``).
4. Symmetric flapping of two mirror-image floating-frame wings (``r1 = -r2 = A cos(omega t)``,
   mirrored twists): zero lateral force and zero roll and yaw moments at every instant, mirrored
   modal forces; with the twist lagging the stroke by 90 deg (the trailing edge trailing) the
   lift is positive and the signed drag averages to zero over a cycle.
5. Bad inputs raise errors naming the field; added mass on a floating-frame wing names
   ``added_mass``.
"""

import numpy as np
import pytest
import scipy.integrate
from scipy.spatial.transform import Rotation

import softloco
from softloco.bodies import Beam, CantileverModes, CircularSection, FloatingFrame, GeometricallyExact
from softloco.errors import ModelError
from softloco.loads.aerodynamics import QuasiSteadyAerodynamics, force_coefficients

RHO = 1.2
SPAN = 0.07
CHORD = 0.0315
LEADING_EDGE = Beam(SPAN, CircularSection(2.0e-3), 1400.0, young_modulus=9.0e7,
                    shear_modulus=3.0e7, strains="torsion")

# --------------------------------------------------------------------------------------------
# Independent helpers
# --------------------------------------------------------------------------------------------


def paper_coefficients(beta):
    """Eq. 42."""
    return 1.8 * np.sin(2.0 * beta), 1.92 - 1.55 * np.cos(2.0 * beta)


def dickinson_coefficients(beta):
    """Dickinson, Lehmann & Sane (1999), angle in degrees inside the fit."""
    a = np.degrees(beta)
    return (0.225 + 1.58 * np.sin(np.radians(2.13 * a - 7.20)),
            1.92 - 1.55 * np.cos(np.radians(2.04 * a - 9.82)))


COEFFICIENTS = {"paper": paper_coefficients, "dickinson": dickinson_coefficients}


def pose(R=None, p=(0.0, 0.0, 0.0)):
    g = np.eye(4)
    g[:3, :3] = np.eye(3) if R is None else R
    g[:3, 3] = p
    return g


def wing_axes(span, chord):
    """Section frame (columns e1, e2, e3) with e1 = span and the chord direction (0, 0, -1)
    of the section frame along ``chord`` (world): e3 = -chord, e2 = e3 x e1."""
    e1, e3 = np.asarray(span, float), -np.asarray(chord, float)
    return np.column_stack((e1, np.cross(e3, e1), e3))


def elliptic(X):
    """The paper's chord, eq. 36."""
    return CHORD * np.sqrt(1.0 - (X / SPAN) ** 2)


def clamped(placement, discretization):
    """A wing clamped to a rigid base (the base's twist drives it); no gravity."""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("clamp", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    b.add_beam("wing", LEADING_EDGE, parent="clamp", placement=placement,
               discretization=discretization)
    return b.build()


def motion(model, base_pose=None, base_twist=None, q=None, dq=None):
    base_pose = np.eye(4) if base_pose is None else base_pose
    base_twist = np.zeros(6) if base_twist is None else base_twist
    q = np.zeros(model.nq) if q is None else q
    dq = np.zeros(model.nv) if dq is None else dq
    k = softloco.forward_kinematics(model, softloco.State(base_pose, base_twist, q, dq))
    return k.body_pose, k.body_twist, q, dq


def evaluate(load, model, poses, twists, q, dq):
    """External wrench, added inertia and generalized force of the loads interface (the added
    modal inertia is checked where it matters)."""
    return load.wrenches(0.0, model, poses, twists, q, dq)[:3]


def world_wrench(out, poses, point):
    """Sum of body wrenches (body frames, about body origins) in world axes about ``point``."""
    total = np.zeros(6)
    for g, w in zip(poses, out, strict=True):
        f = g[:3, :3] @ w[:3]
        total[:3] += f
        total[3:] += g[:3, :3] @ w[3:] + np.cross(g[:3, 3] - point, f)
    return total


def reference_blade(c, span, chord, v_leading_edge, omega, coefficients="paper", c_rot=0.0,
                    wind=(0.0, 0.0, 0.0)):
    """Force per unit span (world) on a flat-plate blade of chord c whose leading edge moves at
    ``v_leading_edge`` and whose section rotates at ``omega`` (world), and the position of the
    aerodynamic centre relative to the leading edge. Written in world axes with a Gram-Schmidt
    construction of the lift direction: the plate normal pushed by the air, ``N``, points away
    from the direction of motion; lift is the part of N across the velocity."""
    ac = 0.25 * c * chord
    v = v_leading_edge + np.cross(omega, ac) - np.asarray(wind)
    U = v - (v @ span) * span
    speed = np.linalg.norm(U)
    u = U / speed
    beta = np.arccos(min(1.0, abs(u @ chord)))          # angle between U and the chord line
    CL, CD = COEFFICIENTS[coefficients](beta)
    normal = np.cross(span, chord)
    N = -np.sign(normal @ u) * normal
    lift_direction = N - (N @ u) * u
    lift_direction /= np.linalg.norm(lift_direction)
    q = 0.5 * RHO * c * speed**2
    force = q * CL * lift_direction - q * CD * u
    if c_rot:
        # adds to the normal force when the rotation increases the angle of attack
        rate = omega @ span
        increases = np.sign(np.cross(span, chord) @ u) * np.sign(chord @ u) * rate < 0.0
        force += (1.0 if increases else -1.0) * c_rot * RHO * abs(rate) * c**2 * speed * N
    return force, ac, beta


# --------------------------------------------------------------------------------------------
# 1. Coefficients
# --------------------------------------------------------------------------------------------


def test_paper_coefficients_are_eq_42_and_fold_the_angle():
    """Eq. 42 at hand-computed angles (sin 30 = 1/2, cos 60 = 1/2, ...), and the angle between a
    velocity and the chord line: beta, pi - beta and -beta give the same coefficients."""
    table = [(0.0, 0.0, 0.37), (15.0, 0.9, 1.92 - 1.55 * np.sqrt(3.0) / 2.0),
             (30.0, 0.9 * np.sqrt(3.0), 1.145), (45.0, 1.8, 1.92), (60.0, 0.9 * np.sqrt(3.0), 2.695),
             (75.0, 0.9, 1.92 + 1.55 * np.sqrt(3.0) / 2.0), (90.0, 0.0, 3.47)]
    for degrees, CL, CD in table:
        got = force_coefficients(np.radians(degrees), "paper")
        assert got[0] == pytest.approx(CL, abs=1e-14) and got[1] == pytest.approx(CD, abs=1e-14)
    beta = np.radians(np.linspace(0.0, 90.0, 19))
    for other in (np.pi - beta, -beta, beta + np.pi):
        for a, b in zip(force_coefficients(beta), force_coefficients(other), strict=True):
            assert np.abs(a - b).max() < 1e-14


def test_dickinson_fit():
    """The fit against its formula (angles in degrees inside), and its landmarks: C_L peaks at
    2.13 beta - 7.2 = 90 deg, beta = 45.63 deg, C_L = 1.805; C_L(0) = 0.0270, C_L(90) = 0.1010;
    C_D(0) = 0.3927, C_D(90) = 3.4609, increasing from its minimum at 4.81 deg. Eq. 42 is its
    rounded form: they differ by at most 0.11 (C_L) and 0.22 (C_D) over [0, 90 deg] (measured
    0.101 at 90 deg and 0.217)."""
    beta = np.radians(np.linspace(0.0, 90.0, 9001))
    CL, CD = force_coefficients(beta, "dickinson")
    a = np.degrees(beta)
    assert np.abs(CL - (0.225 + 1.58 * np.sin(np.radians(2.13 * a - 7.20)))).max() < 1e-14
    assert np.abs(CD - (1.92 - 1.55 * np.cos(np.radians(2.04 * a - 9.82)))).max() < 1e-14
    peak = np.argmax(CL)
    assert a[peak] == pytest.approx(97.2 / 2.13, abs=0.01) and CL[peak] == pytest.approx(1.805)
    assert CL[0] == pytest.approx(0.02697, abs=1e-5) and CL[-1] == pytest.approx(0.10103, abs=1e-5)
    assert CD[0] == pytest.approx(0.39271, abs=1e-5) and CD[-1] == pytest.approx(3.46088, abs=1e-5)
    assert np.all(np.diff(CD[a > 9.82 / 2.04]) > 0.0)
    CL42, CD42 = force_coefficients(beta, "paper")
    assert np.abs(CL - CL42).max() < 0.11 and np.abs(CD - CD42).max() < 0.22


# --------------------------------------------------------------------------------------------
# 2. A rigid geometrically exact wing in translation
# --------------------------------------------------------------------------------------------


def TAPER(X):
    return CHORD * (1.0 - 0.5 * X / SPAN)


INT_C = 0.75 * CHORD * SPAN                     # int c dX
INT_XC = CHORD * SPAN**2 / 3.0                  # int X c dX
INT_CC = 7.0 / 12.0 * CHORD**2 * SPAN           # int c^2 dX
ROOT = np.array([0.01, 0.02, 0.03])


def translating_wing(beta, discretization=None):
    """The wing along world y, chord at the nose-up angle beta below the -x axis
    (d = (-cos beta, 0, -sin beta)): a plate moving along +x with its leading edge higher than its
    trailing edge."""
    chord = np.array([-np.cos(beta), 0.0, -np.sin(beta)])
    R = wing_axes((0.0, 1.0, 0.0), chord)
    model = clamped(pose(R, ROOT), discretization or GeometricallyExact(segments=4, gauss_points=3))
    return model, chord


@pytest.mark.parametrize("coefficients", ["paper", "dickinson"])
@pytest.mark.parametrize("degrees", [10.0, 30.0, 45.0, 60.0, 80.0])
@pytest.mark.parametrize("sense", [1.0, -1.0])
def test_translating_wing_forces_directions_and_moment(coefficients, degrees, sense):
    """Speed U = 3 m/s along sense * x, plus 2 m/s along the span (ignored). Expected, from the
    tapered chord's integrals: lift ``rho C_L U^2 int c / 2`` along +z moving forwards (the upper
    face is the suction side) and -z moving backwards (the trailing edge leads: the plate is at
    a negative incidence), drag ``rho C_D U^2 int c / 2`` against the motion, and the moment about
    the root leading edge of forces at the quarter chord; about the span (y) it is
    ``+1/4 int c N`` with N the normal force per unit chord: a nose-down moment for N up.
    Measured errors <= 4e-16 relative."""
    beta = np.radians(degrees)
    model, chord = translating_wing(beta)
    load = QuasiSteadyAerodynamics("wing", TAPER, air_density=RHO, coefficients=coefficients)
    U = 3.0
    poses, twists, q, dq = motion(model, base_twist=[sense * U, 2.0, 0.0, 0.0, 0.0, 0.0])
    out, added, modal = evaluate(load, model, poses, twists, q, dq)
    assert added is None and modal is None
    got = world_wrench(out, poses, ROOT)

    CL, CD = COEFFICIENTS[coefficients](beta)
    x, y, z = np.eye(3)
    per_chord = 0.5 * RHO * U**2 * (CL * sense * z - CD * sense * x)      # force / (span c)
    force = per_chord * INT_C
    moment = np.cross(y, per_chord) * INT_XC + 0.25 * np.cross(chord, per_chord) * INT_CC
    scale = np.linalg.norm(force)
    assert np.abs(got[:3] - force).max() < 1e-14 * scale
    assert np.abs(got[3:] - moment).max() < 1e-14 * scale * SPAN
    lift, drag = got[:3] @ (sense * z), -got[:3] @ (sense * x)
    assert lift == pytest.approx(0.5 * RHO * U**2 * CL * INT_C, rel=1e-14)
    assert drag == pytest.approx(0.5 * RHO * U**2 * CD * INT_C, rel=1e-14)
    normal_up = np.array([-np.sin(beta), 0.0, np.cos(beta)])
    N = per_chord @ normal_up
    assert sense * N > 0.0
    assert got[4] == pytest.approx(0.25 * N * INT_CC, rel=1e-13)

    # spanwise distributions and the reports
    elements = load.blade_elements(0.0, model, poses, twists, q, dq)["wing"]
    assert np.abs(elements["angle_of_attack"] - beta).max() < 1e-14
    c = TAPER(elements["X"])
    assert np.abs(elements["lift"] - 0.5 * RHO * c * CL * U**2).max() < 1e-14 * RHO * CHORD * U**2
    leading_edges = elements["pose"][:, :3, 3]
    assert np.abs(leading_edges - (ROOT + np.outer(elements["X"], y))).max() < 1e-15
    report = load.report(0.0, model, poses, twists, q, dq)
    # the same terms as the body wrenches, summed per point instead of per body
    assert np.abs(report["wing.wrench"] - got).max() < 1e-15 * np.abs(got).max()
    assert report["wing.lift"] == pytest.approx(got[2], rel=1e-15)
    assert report["wing.drag"] == pytest.approx(-got[0], rel=1e-15)
    assert report["wing.blade_lift"] == pytest.approx(0.5 * RHO * U**2 * CL * INT_C, rel=1e-14)
    assert report["wing.blade_drag"] == pytest.approx(drag, rel=1e-14)
    assert report["wing.power"] == pytest.approx(-drag * U, rel=1e-13)


@pytest.mark.parametrize("pitch_axis, c_rot", [(0.0, 0.75 * np.pi), (0.25, 0.5 * np.pi)])
@pytest.mark.parametrize("rate", [40.0, -40.0])
def test_rotational_force(pitch_axis, c_rot, rate):
    """A constant-chord wing at 30 deg moving along +x at 3 m/s and pitching about its leading
    edge (the span line through the root) at ``rate`` about +y: the rotational force (load with
    ``rotational=True`` minus without) is ``C_rot rho |omega| c^2 |U_ac| l`` along the plate
    normal, C_rot = pi (3/4 - pitch_axis), U_ac the in-plane quarter-chord velocity; it adds to
    the (upward) normal force when the rotation increases the angle of attack (rate < 0 about +y
    is nose-up), and acts at the quarter chord. Measured error <= 3e-16 relative (the rotational
    force is 0.6 to 1.4 times the translational normal force here)."""
    beta = np.radians(30.0)
    chord = np.array([-np.cos(beta), 0.0, -np.sin(beta)])
    model = clamped(pose(wing_axes((0.0, 1.0, 0.0), chord)), GeometricallyExact(segments=3))
    poses, twists, q, dq = motion(model, base_twist=[3.0, 0.0, 0.0, 0.0, rate, 0.0])
    kwargs = dict(air_density=RHO, coefficients="dickinson")
    plain = world_wrench(evaluate(QuasiSteadyAerodynamics("wing", CHORD, **kwargs), model, poses,
                                  twists, q, dq)[0], poses, np.zeros(3))
    rotating = QuasiSteadyAerodynamics("wing", CHORD, rotational=True, pitch_axis=pitch_axis,
                                       **kwargs)
    got = world_wrench(evaluate(rotating, model, poses, twists, q, dq)[0], poses, np.zeros(3))
    normal_up = np.array([-np.sin(beta), 0.0, np.cos(beta)])
    y = np.array([0.0, 1.0, 0.0])
    v_ac = np.array([3.0, 0.0, 0.0]) + np.cross(rate * y, 0.25 * CHORD * chord)
    size = c_rot * RHO * abs(rate) * CHORD**2 * np.linalg.norm(v_ac) * SPAN
    expected = (1.0 if rate < 0.0 else -1.0) * size * normal_up
    delta = got - plain
    assert np.abs(delta[:3] - expected).max() < 1e-14 * size
    moment = np.cross(y, expected) * SPAN / 2.0 + np.cross(0.25 * CHORD * chord, expected)
    assert np.abs(delta[3:] - moment).max() < 1e-14 * size * SPAN


def flat_plate_kinetic_energy(model, poses, twists, chord_world, span_world, root):
    """(1/2) int [rho pi c^2/4 (v_mid . n)^2 + rho pi c^4/128 (omega . s)^2] dX of the rigid
    wing (constant chord), v_mid the world velocity of the mid-chord point, by adaptive
    quadrature."""
    g, eta = poses[0], twists[0]            # the base moves the whole (rigid) wing
    v0, w = g[:3, :3] @ eta[:3], g[:3, :3] @ eta[3:]
    normal = np.cross(span_world, chord_world)

    def density(X):
        point = root + X * span_world + 0.5 * CHORD * chord_world
        v = v0 + np.cross(w, point - g[:3, 3])
        return 0.5 * (RHO * np.pi * CHORD**2 / 4.0 * (v @ normal) ** 2
                      + RHO * np.pi * CHORD**4 / 128.0 * (w @ span_world) ** 2)

    return scipy.integrate.quad(density, 0.0, SPAN, epsabs=0.0, epsrel=1e-13)[0]


def test_added_mass_of_a_flat_plate():
    """Added mass of the geometrically exact wing (constant chord, 30 deg):

    * the added inertias returned (segment frames) give the kinetic energy of the plate's
      potential flow, ``int (rho pi c^2/4 (v_mid . n)^2 + rho pi c^4/128 omega_s^2) / 2``, at
      random rigid twists (measured <= 2.3e-16 relative);
    * their velocity term in steady translation is the Munk couple, per unit span
      ``-V x P`` with ``P = rho pi c^2/4 (V . n) n``: no force, a moment turning the plate
      broadside (nose-up here); in general it does no work (``ad_eta^T`` is a power-free
      gyroscopic term).
    """
    beta = np.radians(30.0)
    chord = np.array([-np.cos(beta), 0.0, -np.sin(beta)])
    model = clamped(pose(wing_axes((0.0, 1.0, 0.0), chord), ROOT), GeometricallyExact(segments=4))
    load = QuasiSteadyAerodynamics("wing", CHORD, air_density=RHO, added_mass=True)
    plain = QuasiSteadyAerodynamics("wing", CHORD, air_density=RHO)
    rng = np.random.default_rng(3)
    y = np.array([0.0, 1.0, 0.0])
    for _ in range(5):
        eta = np.concatenate((rng.normal(0.0, 2.0, 3), rng.normal(0.0, 30.0, 3)))
        poses, twists, q, dq = motion(model, base_twist=eta)
        out, added, modal = evaluate(load, model, poses, twists, q, dq)
        energy = 0.5 * sum(t @ A @ t for t, A in zip(twists, added, strict=True))
        exact = flat_plate_kinetic_energy(model, poses, twists, chord, y, ROOT)
        assert energy == pytest.approx(exact, rel=1e-13)
        velocity_term = out - evaluate(plain, model, poses, twists, q, dq)[0]
        power = sum(w @ t for w, t in zip(velocity_term, twists, strict=True))
        assert abs(power) < 1e-13 * np.abs(velocity_term).sum() * np.abs(twists).max()
    V = np.array([3.0, 0.0, 0.0])
    poses, twists, q, dq = motion(model, base_twist=np.concatenate((V, np.zeros(3))))
    out = evaluate(load, model, poses, twists, q, dq)[0] - evaluate(plain, model, poses, twists,
                                                                      q, dq)[0]
    got = world_wrench(out, poses, ROOT)
    normal = np.cross(y, chord)
    P = RHO * np.pi * CHORD**2 / 4.0 * (V @ normal) * normal
    munk = -np.cross(V, P) * SPAN
    assert np.abs(got[:3]).max() < 1e-16 and np.abs(got[3:] - munk).max() < 1e-14 * np.abs(munk).max()
    assert munk[1] < 0.0      # about -y: nose-up, towards broadside


def hat6(xi):
    out = np.zeros((4, 4))
    out[:3, :3] = [[0.0, -xi[5], xi[4]], [xi[5], 0.0, -xi[3]], [-xi[4], xi[3], 0.0]]
    out[:3, 3] = xi[:3]
    return out


def coad(eta, wrench):
    """ad_eta^T [P; L] = [-W x P; -V x P - W x L] (docs/physics.md#conventions)."""
    V, W, P, L = eta[:3], eta[3:], wrench[:3], wrench[3:]
    return np.concatenate((-np.cross(W, P), -np.cross(V, P) - np.cross(W, L)))


def test_added_mass_in_a_wind():
    """The velocity part of the added-mass load in a uniform wind w, against Kirchhoff's
    equations written in the frame moving with the air (inertial), where the plate's twist is
    ``eta_r(t)``: load ``-d(M_f eta_r)/dt + ad_{eta_r}^T (M_f eta_r)``. The base turns at a
    constant body twist xi (so d(eta)/dt = 0 and the whole load is its velocity part); eta_r(t)
    of each segment from its pose ``g0 exp(t xi^) o_b`` (scipy expm), d/dt by central
    differences (step 1e-6 s). The wind's rate term is about half of the load here. Measured:
    agreement to 2.2e-11 relative (the difference quotient's round-off)."""
    import scipy.linalg

    beta = np.radians(30.0)
    chord = np.array([-np.cos(beta), 0.0, -np.sin(beta)])
    model = clamped(pose(wing_axes((0.0, 1.0, 0.0), chord), ROOT), GeometricallyExact(segments=3))
    base = pose(Rotation.from_rotvec([0.2, -0.4, 0.9]).as_matrix(), [1.0, 2.0, 3.0])
    xi = np.array([0.5, -1.0, 2.0, 8.0, -5.0, 12.0])
    wind = np.array([1.5, -0.5, 0.7])
    poses, twists, q, dq = motion(model, base, xi)
    with_mass = QuasiSteadyAerodynamics("wing", CHORD, wind=wind, added_mass=True)
    without = QuasiSteadyAerodynamics("wing", CHORD, wind=wind)
    out, added, _ = evaluate(with_mass, model, poses, twists, q, dq)
    velocity_part = out - evaluate(without, model, poses, twists, q, dq)[0]
    step = 1e-6
    for b in range(1, model.nb):
        offset = np.linalg.inv(base) @ poses[b]

        def relative_momentum(t, b=b, offset=offset):
            g = base @ scipy.linalg.expm(t * hat6(xi)) @ offset
            eta = twists[b] - np.concatenate((g[:3, :3].T @ wind, np.zeros(3)))
            return added[b] @ eta, eta

        momentum, eta_r = relative_momentum(0.0)
        rate = (relative_momentum(step)[0] - relative_momentum(-step)[0]) / (2.0 * step)
        expected = -rate + coad(eta_r, momentum)
        assert np.abs(velocity_part[b] - expected).max() < 1e-8 * np.abs(expected).max(), b
    assert np.all(velocity_part[0] == 0.0)


def test_wind_is_relative_motion():
    """A wing moving at (V, Omega) in a wind w gives the circulatory loads of the same wing
    moving at (V - R^T w, Omega) in still air (measured: equal to 2.6e-15 relative)."""
    beta = np.radians(25.0)
    chord = np.array([-np.cos(beta), 0.0, -np.sin(beta)])
    model = clamped(pose(wing_axes((0.0, 1.0, 0.0), chord), ROOT), GeometricallyExact(segments=3))
    base = pose(Rotation.from_rotvec([0.2, -0.4, 0.9]).as_matrix(), [1.0, 2.0, 3.0])
    wind = np.array([1.5, -0.5, 0.7])
    eta = np.array([0.3, 1.0, -2.0, 5.0, -7.0, 9.0])
    still = eta.copy()
    still[:3] -= base[:3, :3].T @ wind
    windy = QuasiSteadyAerodynamics("wing", TAPER, wind=wind, rotational=True)
    calm = QuasiSteadyAerodynamics("wing", TAPER, rotational=True)
    a = evaluate(windy, model, *motion(model, base, eta))[0]
    b = evaluate(calm, model, *motion(model, base, still))[0]
    assert np.abs(a - b).max() < 1e-14 * np.abs(b).max()


# --------------------------------------------------------------------------------------------
# 3. Floating frame against geometrically exact, and the modal projection
# --------------------------------------------------------------------------------------------


def test_floating_frame_and_geometrically_exact_wings_agree_at_rest_shape():
    """Constant chord at 35 deg, root at the origin moving along +x at U = 2 m/s and rotating
    about -z at 30 rad/s: every section moves along x at U + omega X (the quarter-chord offset
    adds a spanwise velocity only), so the angle of attack is uniform and the loads are
    polynomials in X that both quadratures integrate exactly:
    ``F = rho c (C_L z - C_D x) int (U + omega X)^2 / 2``. The floating-frame wing (4 load
    points) and the geometrically exact one (5 segments x 2 points) both give it (measured
    <= 2e-16 relative), and the modal force of the torsion mode is
    ``int sin(pi X / 2l) m_span dX`` (adaptive quadrature; the 4-point Gauss rule of the load
    points is off by 3.1e-7 relative, measured)."""
    beta = np.radians(35.0)
    chord = np.array([-np.cos(beta), 0.0, -np.sin(beta)])
    placement = pose(wing_axes((0.0, 1.0, 0.0), chord))
    U, omega = 2.0, 30.0
    eta = [U, 0.0, 0.0, 0.0, 0.0, -omega]
    x, y, z = np.eye(3)
    CL, CD = dickinson_coefficients(beta)
    per_speed2 = 0.5 * RHO * CHORD * (CL * z - CD * x)
    I0 = U**2 * SPAN + U * omega * SPAN**2 + omega**2 * SPAN**3 / 3.0
    I1 = U**2 * SPAN**2 / 2.0 + 2.0 * U * omega * SPAN**3 / 3.0 + omega**2 * SPAN**4 / 4.0
    force = per_speed2 * I0
    moment = np.cross(y, per_speed2) * I1 + 0.25 * CHORD * np.cross(chord, per_speed2) * I0
    results = {}
    for kind, discretization in (("ffa", FloatingFrame(CantileverModes(SPAN, torsion=1))),
                                 ("gea", GeometricallyExact(segments=5, gauss_points=2))):
        model = clamped(placement, discretization)
        load = QuasiSteadyAerodynamics("wing", CHORD, coefficients="dickinson")
        poses, twists, q, dq = motion(model, base_twist=eta)
        out, added, modal = evaluate(load, model, poses, twists, q, dq)
        got = world_wrench(out, poses, np.zeros(3))
        assert np.abs(got[:3] - force).max() < 1e-14 * np.linalg.norm(force), kind
        assert np.abs(got[3:] - moment).max() < 1e-14 * np.linalg.norm(force) * SPAN, kind
        results[kind] = (got, modal, model)
    got, modal, model = results["ffa"]
    assert results["gea"][1] is None
    span_moment = 0.25 * CHORD * np.cross(chord, per_speed2) @ y        # m_span / (U + omega X)^2
    Q = scipy.integrate.quad(lambda X: np.sin(np.pi * X / (2.0 * SPAN)) * span_moment
                             * (U + omega * X) ** 2, 0.0, SPAN, epsabs=0.0, epsrel=1e-13)[0]
    modes = model.joint_slice("wing.modes")
    assert modal[modes][0] == pytest.approx(Q, rel=1e-6)
    others = np.ones(model.nv, dtype=bool)
    others[modes] = False
    assert np.all(modal[others] == 0.0)


def test_floating_frame_wing_at_a_general_state():
    """A twisted, twisting floating-frame wing (elliptic chord, Dickinson coefficients,
    rotational force, a wind) on a base in general motion. The section kinematics written out
    independently: leading edge at ``p_j + R_j X e1`` moving at ``v_j + omega_j x R_j X e1``,
    section axes ``R_j Rx(theta(X))``, ``theta = r sin(pi X / 2l)``, spinning at
    ``omega_j + theta_dot(X) R_j e1``. Each blade force equals the world-frame reference; the body
    wrench is their resultant about the floating-frame origin and the modal force their virtual
    power per unit modal velocity, ``Q = sum w sin(pi X / 2l) (a x f) . R_j e1`` with a the
    quarter-chord arm (the velocity of the forces' points depends on r_dot only through the spin
    of the sections). The angles of attack at the 4 points are 46 to 73 deg. Measured: blade
    forces <= 7e-16 relative, angles <= 3.3e-16 rad, body wrench and Q <= 6e-16 relative."""
    placement = pose(Rotation.from_rotvec([0.3, 0.2, -0.5]).as_matrix(), [0.0, 0.004, 0.014])
    model = clamped(placement, FloatingFrame(CantileverModes(SPAN, torsion=1)))
    base = pose(Rotation.from_rotvec([0.1, 0.33, -0.2]).as_matrix(), [0.5, -0.2, 1.0])
    eta = np.array([0.4, -0.3, 0.5, 4.0, -6.0, 20.0])
    modes = model.joint_slice("wing.modes")
    q, dq = np.zeros(model.nq), np.zeros(model.nv)
    q[modes], dq[modes] = 0.6, -45.0
    wind = np.array([0.3, -1.0, 0.2])
    c_rot = 0.75 * np.pi
    load = QuasiSteadyAerodynamics("wing", elliptic, coefficients="dickinson", rotational=True,
                                   wind=wind)
    poses, twists, q, dq = motion(model, base, eta, q, dq)
    out, added, modal = evaluate(load, model, poses, twists, q, dq)
    elements = load.blade_elements(0.0, model, poses, twists, q, dq)["wing"]
    j = model.body_index("wing")
    g, (V, W) = poses[j], (twists[j][:3], twists[j][3:])
    R, p = g[:3, :3], g[:3, 3]
    v_j, w_j = R @ V, R @ W
    e1 = R[:, 0]
    force, moment, Q = np.zeros(3), np.zeros(3), 0.0
    nodes, weights = np.polynomial.legendre.leggauss(4)       # the 4 load points on [0, l]
    for k, (X, w) in enumerate(zip(0.5 * SPAN * (1.0 + nodes), 0.5 * SPAN * weights, strict=True)):
        shape = np.sin(np.pi * X / (2.0 * SPAN))
        axes = R @ Rotation.from_rotvec([q[modes][0] * shape, 0.0, 0.0]).as_matrix()
        leading_edge = p + X * e1
        v = v_j + np.cross(w_j, X * e1)
        spin = w_j + dq[modes][0] * shape * e1
        c = elliptic(X)
        chord = -axes[:, 2]
        f, arm, beta = reference_blade(c, axes[:, 0], chord, v, spin, "dickinson", c_rot, wind)
        assert np.abs(elements["pose"][k][:3, 3] - leading_edge).max() < 1e-15
        assert np.abs(elements["pose"][k][:3, :3] - axes).max() < 1e-15
        assert elements["X"][k] == pytest.approx(X, rel=1e-15)
        got = elements["pose"][k][:3, :3] @ elements["wrench"][k][:3]
        assert np.abs(got - f).max() < 1e-13 * np.linalg.norm(f), k
        assert elements["angle_of_attack"][k] == pytest.approx(beta, abs=1e-13)
        force += w * f
        moment += w * np.cross(leading_edge + arm - p, f)
        Q += w * shape * (np.cross(arm, f) @ e1)
    scale = np.linalg.norm(force)
    assert np.abs(R @ out[j][:3] - force).max() < 1e-13 * scale
    assert np.abs(R @ out[j][3:] - moment).max() < 1e-13 * scale * SPAN
    assert modal[modes][0] == pytest.approx(Q, rel=1e-12)
    assert added is None


# --------------------------------------------------------------------------------------------
# 4. Symmetric flapping
# --------------------------------------------------------------------------------------------

AMPLITUDE, FREQUENCY, TWIST = np.radians(50.0), 25.0, np.radians(40.0)


def flapping_model():
    """A thorax with two hinges (revolute about the thorax z axis) at (0, +-4 mm, 14 mm) and
    mirror-image floating-frame wings: right span +y, left span -y, chord down (-z) for both.
    The mirror is y -> -y; the left section axes are ``S R_right diag(1, -1, 1)``."""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("thorax", softloco.RigidInertia(8.6e-3, rotational_inertia=np.diag(
        [1.5e-6, 1.5e-6, 2.5e-7])))
    right = np.column_stack(([0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]))
    S = np.diag([1.0, -1.0, 1.0])
    left = S @ right @ np.diag([1.0, -1.0, 1.0])
    for side, sign, R in (("right", 1.0, right), ("left", -1.0, left)):
        b.add_body(f"hinge_{side}", "thorax", softloco.RevoluteJoint((0.0, 0.0, 1.0)),
                   softloco.RigidInertia(1e-6, rotational_inertia=np.eye(3) * 1e-12),
                   placement=pose(np.eye(3), [0.0, sign * 0.004, 0.014]),
                   joint_name=f"stroke_{side}")
        b.add_beam(f"wing_{side}", LEADING_EDGE, parent=f"hinge_{side}", placement=pose(R),
                   discretization=FloatingFrame(CantileverModes(SPAN, torsion=1)))
    return b.build()


def flapping_state(model, t, base=None, base_twist=None):
    """r_right = -r_left = A cos(omega t); twist theta_right = -theta_left = B sin(omega t)."""
    base = np.eye(4) if base is None else base
    omega = 2.0 * np.pi * FREQUENCY
    q, dq = np.zeros(model.nq), np.zeros(model.nv)
    for side, sign in (("right", 1.0), ("left", -1.0)):
        stroke, modes = model.joint_slice(f"stroke_{side}"), model.joint_slice(f"wing_{side}.modes")
        q[stroke], dq[stroke] = sign * AMPLITUDE * np.cos(omega * t), \
            -sign * AMPLITUDE * omega * np.sin(omega * t)
        q[modes], dq[modes] = sign * TWIST * np.sin(omega * t), \
            sign * TWIST * omega * np.cos(omega * t)
    return motion(model, base, base_twist, q, dq)


def test_symmetric_flapping_has_no_lateral_force_roll_or_yaw():
    """The thorax pitched 0.33 rad (about y, keeping the symmetry plane x-z) and moving in that
    plane, the wings' total aerodynamic wrench about the thorax origin has F_y = M_x = M_z = 0
    at every instant, and the modal forces are opposite (the mirror flips the twist). Measured:
    exactly 0 (the mirrored arithmetic is exact), with forces up to 0.13 N."""
    model = flapping_model()
    load = QuasiSteadyAerodynamics(("wing_right", "wing_left"), elliptic, coefficients="dickinson",
                                   rotational=True)
    base = pose(Rotation.from_rotvec([0.0, 0.33, 0.0]).as_matrix(), [0.1, 0.0, 0.2])
    base_twist = np.array([0.3, 0.0, 0.2, 0.0, 1.5, 0.0])
    right, left = model.joint_slice("wing_right.modes"), model.joint_slice("wing_left.modes")
    largest = 0.0
    for t in np.linspace(0.0, 1.0 / FREQUENCY, 41):
        poses, twists, q, dq = flapping_state(model, t, base, base_twist)
        out, added, modal = evaluate(load, model, poses, twists, q, dq)
        total = world_wrench(out, poses, base[:3, 3])
        scale = np.abs(total[:3]).max()
        largest = max(largest, scale)
        assert abs(total[1]) <= 1e-14 * scale
        assert abs(total[3]) <= 1e-14 * scale * SPAN and abs(total[5]) <= 1e-14 * scale * SPAN
        assert modal[left][0] == pytest.approx(-modal[right][0], rel=1e-12, abs=1e-20)
    assert largest > 1e-3


def test_flapping_with_trailing_twist_lifts_with_zero_mean_drag():
    """Upright thorax at rest; the right wing moves along +x while sin(omega t) > 0, when its
    twist B sin(omega t) > 0 swings the trailing edge back (the chord d = -(sin theta, 0,
    cos theta)): nose-up at 90 - theta, lift up in both half-strokes (as for a nose-up plate in
    translation). Over a cycle the lift is positive and the signed drag -F.x averages to zero
    (the half-strokes are mirror images in x). The mean lift stays below the bound of
    docs/physics.md#mav-parameters-and-figs-5-6
    for these wings (C_L = 1.8 everywhere at the stroke speed of the leading edge,
    ``2 rho 1.8 <(r_dot)^2> int c X^2 dX / 2`` with ``int c X^2 = pi c0 l^3 / 16``: 0.0431 N).
    Measured: mean lift 0.0351 N for both wings (0.81 of the bound), max 0.0781 N, min 0 (at the
    stroke reversals), mean drag 1.5e-18 N against a peak of 0.122 N; the reports agree with the
    wrench."""
    model = flapping_model()
    load = QuasiSteadyAerodynamics(("wing_right", "wing_left"), elliptic, name="mav")
    times = np.arange(64) / (64 * FREQUENCY)
    lift, drag = [], []
    for t in times:
        poses, twists, q, dq = flapping_state(model, t)
        out = evaluate(load, model, poses, twists, q, dq)[0]
        total = world_wrench(out, poses, np.zeros(3))
        report = load.report(t, model, poses, twists, q, dq)
        assert report["mav.lift"] == pytest.approx(total[2], rel=1e-12)
        assert report["mav.lift"] == pytest.approx(report["wing_right.lift"]
                                                   + report["wing_left.lift"], rel=1e-12)
        lift.append(total[2])
        drag.append(report["mav.drag"])
    lift, drag = np.array(lift), np.array(drag)
    omega = 2.0 * np.pi * FREQUENCY
    bound = 2.0 * 0.5 * RHO * 1.8 * (AMPLITUDE * omega) ** 2 / 2.0 * np.pi * CHORD * SPAN**3 / 16.0
    assert bound == pytest.approx(0.0431, abs=1e-4)
    assert 0.5 * bound < lift.mean() < bound
    assert lift.min() >= -1e-12 * lift.max()
    assert abs(drag.mean()) < 1e-12 * np.abs(drag).max()
    assert np.abs(drag).max() > 0.1 * lift.max()


# --------------------------------------------------------------------------------------------
# 5. Bad input
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kwargs, field", [
    (dict(chord=-0.01), "chord"), (dict(chord="wide"), "chord"), (dict(chord=0.0), "chord"),
    (dict(chord_direction=(1.0, 0.0, 0.0)), "chord_direction"),
    (dict(chord_direction=(0.0, 0.0, 0.0)), "chord_direction"),
    (dict(chord_direction=(0.0, 1.0)), "chord_direction"),
    (dict(air_density=0.0), "air_density"), (dict(air_density=np.nan), "air_density"),
    (dict(coefficients="wagner"), "coefficients"), (dict(rotational="yes"), "rotational"),
    (dict(added_mass=1), "added_mass"),
    (dict(wind=(1.0, 2.0)), "wind"), (dict(wind=(np.inf, 0.0, 0.0)), "wind"),
    (dict(pitch_axis=None), "pitch_axis"), (dict(wing=3), "wing"), (dict(wing=()), "wing"),
    (dict(wing=("a", "a")), "wing"), (dict(forward=(0.0, 0.0, 1.0)), "forward"),
    (dict(vertical=(0.0, 0.0, 0.0)), "vertical"),
])
def test_bad_arguments_name_the_field(kwargs, field):
    arguments = dict(wing="wing", chord=CHORD) | kwargs
    with pytest.raises(ModelError, match=rf"^{field}"):
        QuasiSteadyAerodynamics(**arguments)


def test_bad_bindings_name_the_field():
    """Errors found when the load meets the model: an unknown wing, a rigid body without
    material points, a chord function negative at the load points or of the wrong shape."""
    ffa = clamped(pose(), FloatingFrame(CantileverModes(SPAN, torsion=1)))
    gea = clamped(pose(), GeometricallyExact(segments=2))
    cases = [
        (QuasiSteadyAerodynamics("tail", CHORD), ffa, "wing"),
        (QuasiSteadyAerodynamics("clamp", CHORD), ffa, "wing"),
        (QuasiSteadyAerodynamics("wing", lambda X: CHORD - X), gea, "chord"),
        (QuasiSteadyAerodynamics("wing", lambda X: np.ones(7)), gea, "chord"),
    ]
    for load, model, field in cases:
        poses, twists, q, dq = motion(model)
        with pytest.raises(ModelError, match=rf"^{field}"):
            load.wrenches(0.0, model, poses, twists, q, dq)
    # accepted: added mass on either wing, a chord vanishing at the tip
    for load, model in ((QuasiSteadyAerodynamics("wing", CHORD, added_mass=True), gea),
                        (QuasiSteadyAerodynamics("wing", CHORD, added_mass=True), ffa),
                        (QuasiSteadyAerodynamics("wing", lambda X: CHORD * (1.0 - X / SPAN)), gea)):
        out, added, _, _ = load.wrenches(0.0, model, *motion(model))
        assert np.all(out == 0.0)
