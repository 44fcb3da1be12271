"""Elongated-body hydrodynamics (eqs. 43-48) against classical results of potential flow.

References, each computed here independently of the load's code: d'Alembert (no force in a
steady uniform stream), Munk's moment, Jones' slender-wing lift and induced drag, Lighthill's
(1960) thrust, Taylor's (1928) force ``m_b (u.grad) u + grad(u.M u / 2)`` in a steady linear
irrotational flow, Auton, Hunt and Prud'homme's (1988) ``(m_b + m_a) Du/Dt - m_a dV/dt``, the
added mass ``rho pi b^2`` of an ellipse through the dynamics, the eq. 48 couple from a direct
integration of the pressure on a tapered surface, Galilean invariance, and Kirchhoff's
conservation of the body + fluid impulse and energy in a fluid at rest.

Sections: half-width a along n, half-height b along a; a straight beam along world x with the
identity base pose has (s, n, a) = (x, y, z).
"""

import numpy as np
import pytest
import scipy.integrate
from scipy.spatial.transform import Rotation

import softloco
from softloco.bodies import Beam, CircularSection, EllipticSection, GeometricallyExact
from softloco.errors import ModelError
from softloco.loads import DistributedLoad, sum_loads
from softloco.loads.flows import AmbientFlow, FlowSample, UniformFlow
from softloco.loads.hydrodynamics import ElongatedBodyHydrodynamics, elliptic_added_mass

RHO = 1000.0
LENGTH = 0.2
A, B = 0.01, 0.02            # half-width (n), half-height (a)
M_B = RHO * np.pi * A * B    # displaced mass per length
M2, M3 = RHO * np.pi * B**2, RHO * np.pi * A**2


class LinearFlow(AmbientFlow):
    """``v(x, t) = u0 + c t + G x``: uniform acceleration c, constant gradient G (world)."""

    def __init__(self, u0, G, c=(0.0, 0.0, 0.0)):
        self.u0, self.G, self.c = (np.asarray(v, dtype=float) for v in (u0, G, c))

    def velocity_at(self, x, t):
        return self.u0 + self.c * t + x @ self.G.T

    def evaluate(self, points, t):
        n = len(points)
        return FlowSample(self.velocity_at(np.asarray(points), t),
                          np.broadcast_to(self.G, (n, 3, 3)).copy(),
                          np.broadcast_to(self.c, (n, 3)).copy())


def beam(section=None, stiffness=(1.0, 1.0, 1.0, 1.0, 1.0, 1.0), strains="planar-bending"):
    return Beam(LENGTH, section or EllipticSection(A, B), density=RHO, stiffness=stiffness,
                strains=strains)


def free_model(body, segments=4, gauss_points=4):
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    builder.add_beam("fish", body, discretization=GeometricallyExact(
        segments=segments, gauss_points=gauss_points))
    return builder.build()


def state(model, pose=None, twist=None, q=None, dq=None):
    zeros = np.zeros(model.nv)
    return softloco.State(np.eye(4) if pose is None else pose,
                          np.zeros(6) if twist is None else twist,
                          zeros if q is None else q, zeros if dq is None else dq)


def rotation_z(angle):
    c, s = np.cos(angle), np.sin(angle)
    g = np.eye(4)
    g[:2, :2] = [[c, -s], [s, c]]
    return g


def evaluate(load, model, st, t=0.0):
    """(wrench (nb, 6), added (nb, 6, 6), report) of ``load`` in state ``st``."""
    k = softloco.forward_kinematics(model, st)
    wrench, added, _, _ = load.wrenches(t, model, k.body_pose, k.body_twist, st.q, st.dq)
    return wrench, added, load.report(t, model, k.body_pose, k.body_twist, st.q, st.dq)


def gauss(n, a=0.0, b=LENGTH):
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (b - a) * x + 0.5 * (a + b), 0.5 * (b - a) * w


# ---------------------------------------------------------------------------------------------
# 1. uniform stream: d'Alembert
# ---------------------------------------------------------------------------------------------
def tapered():
    """A fish-like tapered section (a, b vary along X)."""
    return EllipticSection(lambda X: 0.004 + 0.03 * X * (1 - X / LENGTH),
                           lambda X: 0.006 + 0.08 * X * (1 - 0.8 * X / LENGTH))


@pytest.mark.parametrize("wake", [True, False])
def test_body_aligned_with_a_uniform_stream_feels_nothing(wake):
    """A fixed straight tapered body along a uniform stream: V_r is axial, M_f V_r = 0 at
    every section and at the tip, so no force nor moment (with or without the wake term)."""
    model = free_model(beam(tapered()))
    load = ElongatedBodyHydrodynamics("fish", flow=UniformFlow((0.57, 0.0, 0.0)), wake=wake)
    wrench, _, report = evaluate(load, model, state(model))
    assert np.abs(wrench).max() < 1e-15
    assert np.abs(report["hydro_force"]).max() < 1e-15 and np.abs(report["hydro_moment"]).max() < 1e-15


def test_dalembert_inclined_tapered_body_without_wake():
    """Potential flow, steady uniform stream, any shape: zero net force (d'Alembert); the
    tapered body inclined at 30 deg in 3-D still gets the Munk moment -V_r x P only."""
    model = free_model(beam(tapered()))
    stream = np.array([0.4, 0.1, -0.2])
    load = ElongatedBodyHydrodynamics("fish", flow=UniformFlow(stream), wake=False)
    pose = rotation_z(np.radians(30.0))
    _, _, report = evaluate(load, model, state(model, pose=pose))
    assert np.abs(report["hydro_force"]).max() < 1e-14
    # reference moment: int (M_f V_r) x V_r dX in world axes, M_f of the section
    X, w = gauss(12)
    a = 0.004 + 0.03 * X * (1 - X / LENGTH)
    b = 0.006 + 0.08 * X * (1 - 0.8 * X / LENGTH)
    R = pose[:3, :3]
    Vr = -(R.T @ stream)
    moment = sum(wi * R @ np.cross(np.array([0.0, RHO * np.pi * bi**2 * Vr[1],
                                             RHO * np.pi * ai**2 * Vr[2]]), Vr)
                 for wi, ai, bi in zip(w, a, b, strict=True))
    assert np.abs(moment).max() > 1e-3
    np.testing.assert_allclose(report["hydro_moment"], moment, rtol=1e-12, atol=1e-15)


# ---------------------------------------------------------------------------------------------
# 2. non-uniform flows: Taylor, Auton
# ---------------------------------------------------------------------------------------------
def symmetric_traceless(rng, plane=False):
    G = rng.normal(size=(3, 3))
    G = 0.5 * (G + G.T)
    if plane:
        G[0, :] = G[:, 0] = 0.0
    return G - np.trace(G) / (2.0 if plane else 3.0) * np.diag([0.0, 1, 1] if plane else [1, 1, 1])


def test_taylor_force_on_a_fixed_body_in_a_steady_linear_flow():
    """Fixed uniform elliptic body in ``u = u0 + G x`` (G symmetric traceless: irrotational,
    divergence-free): per unit length Taylor's ``m_b (u.grad) u + grad(u.M u / 2)`` with the
    section's added-mass tensor M = diag(0, m_f2, m_f3); the gradient of the scalar u.M u / 2 is
    taken by finite differences, the integral by an exact Gauss rule."""
    rng = np.random.default_rng(3)
    G = 2.0 * symmetric_traceless(rng)
    flow = LinearFlow((0.3, -0.2, 0.1), G)
    model = free_model(beam())
    load = ElongatedBodyHydrodynamics("fish", flow=flow, wake=False)
    _, _, report = evaluate(load, model, state(model))
    M = np.diag([0.0, M2, M3])

    def interaction(x):
        u = flow.velocity_at(x, 0.0)
        return 0.5 * u @ M @ u

    X, w = gauss(4)
    force = np.zeros(3)
    for Xi, wi in zip(X, w, strict=True):
        x = np.array([Xi, 0.0, 0.0])
        u = flow.velocity_at(x, 0.0)
        h = 1e-4
        grad = np.array([(interaction(x + h * e) - interaction(x - h * e)) / (2 * h)
                         for e in np.eye(3)])
        force += wi * (M_B * (G @ u) + grad)
    assert np.linalg.norm(force) > 1e-2
    # measured: 3e-12 relative (finite differences of a quadratic)
    np.testing.assert_allclose(report["hydro_force"], force, rtol=1e-8)
    # M G u in place of G M u (the added mass times the fluid acceleration) is another force
    other = sum(wi * (M_B * G + M @ G) @ flow.velocity_at(np.array([Xi, 0.0, 0.0]), 0.0)
                for Xi, wi in zip(X, w, strict=True))
    assert np.linalg.norm(other - force) > 0.1 * np.linalg.norm(force)


@pytest.mark.parametrize("moving", [False, True])
def test_auton_force_on_a_cylinder_in_an_unsteady_straining_flow(moving):
    """Circular cylinder (isotropic m_a = rho pi r^2 in its section plane) in
    ``u = u0 + c t + G x`` with G a straining flow in the section plane: the force without the
    added-mass reaction is ``(m_b + m_a) Du/Dt`` across and ``m_b Du/Dt`` along the axis
    (m_f1 = 0), whatever the body's velocity (Auton, Hunt and Prud'homme 1988)."""
    radius = 0.015
    rng = np.random.default_rng(5)
    G = 3.0 * symmetric_traceless(rng, plane=True)
    c = np.array([0.2, -1.5, 0.7])
    flow = LinearFlow((0.5, 0.1, 0.2), G, c)
    model = free_model(beam(CircularSection(radius)))
    load = ElongatedBodyHydrodynamics("fish", flow=flow, wake=False)
    twist = np.array([0.3, 0.4, -0.3, 0, 0, 0]) if moving else np.zeros(6)
    t = 0.3
    _, _, report = evaluate(load, model, state(model, twist=twist), t)
    mb = ma = RHO * np.pi * radius**2
    u = flow.velocity_at(np.zeros(3), t)          # uniform along the axis (G[:, 0] = 0)
    Du = c + G @ u
    force = LENGTH * (mb * Du + ma * np.array([0.0, Du[1], Du[2]]))
    np.testing.assert_allclose(report["hydro_force"], force, rtol=1e-12)


# ---------------------------------------------------------------------------------------------
# 3. inclined body: Munk, Jones, Lighthill
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("alpha_deg", [5.0, 30.0, -60.0])
def test_munk_moment_on_an_inclined_body(alpha_deg):
    """Uniform ellipse at alpha to a stream U, no wake: no force, couple
    ``(m_f2 - m_f1) l U^2 sin(alpha) cos(alpha)`` turning it broadside."""
    U, alpha = 0.6, np.radians(alpha_deg)
    model = free_model(beam())
    load = ElongatedBodyHydrodynamics("fish", flow=UniformFlow((U, 0.0, 0.0)), wake=False)
    _, _, report = evaluate(load, model, state(model, pose=rotation_z(alpha)))
    munk = M2 * LENGTH * U**2 * np.sin(alpha) * np.cos(alpha)
    np.testing.assert_allclose(report["hydro_moment"], [0.0, 0.0, munk], rtol=1e-12, atol=1e-15)
    assert np.sign(report["hydro_moment"][2]) == np.sign(alpha)      # destabilising
    assert np.abs(report["hydro_force"]).max() < 1e-14


@pytest.mark.parametrize("alpha_deg", [2.0, -4.0])
def test_jones_lift_and_induced_drag_with_the_wake(alpha_deg):
    """With the wake, the same uniform body is a slender wing of constant span at incidence
    alpha: Jones' lift ``m(l) U^2 alpha`` (perpendicular to the stream, opposing the body's
    relative lateral velocity), induced drag ``L alpha / 2``, both to O(alpha^2), and no moment
    about the nose (the lift of a constant-span slender wing acts at its leading edge)."""
    U, alpha = 0.6, np.radians(alpha_deg)
    model = free_model(beam())
    load = ElongatedBodyHydrodynamics("fish", flow=UniformFlow((U, 0.0, 0.0)))
    _, _, report = evaluate(load, model, state(model, pose=rotation_z(alpha)))
    # the body axis points downstream at +alpha: the nose is below the stream line through the
    # tail, a negative incidence for alpha > 0, so the lift is along -y
    lift = -report["hydro_force"][1]
    drag = report["hydro_force"][0]
    np.testing.assert_allclose(lift, M2 * U**2 * alpha, rtol=2 * alpha**2)
    np.testing.assert_allclose(drag, 0.5 * lift * alpha, rtol=2 * alpha**2)
    assert drag > 0.0
    assert np.abs(report["hydro_moment"]).max() < 1e-14
    np.testing.assert_allclose(report["wake_force"], report["hydro_force"], rtol=1e-14)


def test_lighthill_thrust_of_a_moving_tail():
    """A rigid uniform body (one segment) at a small angle theta to the stream U, moving
    laterally at h_t: Lighthill's elongated-body thrust ``[m (h_t^2 - U^2 h_x^2) / 2]_tail``
    (small amplitude), and the tip wrench's power ``(eta_r^T M eta_r) V_s / 2 <= 0``."""
    U = 0.5
    model = free_model(beam(), segments=1)
    load = ElongatedBodyHydrodynamics("fish", flow=UniformFlow((U, 0.0, 0.0)))
    for theta, ht in ((0.01, 0.03 * U), (0.02, 0.005 * U), (-0.015, 0.02 * U)):
        pose = rotation_z(theta)
        R = pose[:3, :3]
        twist = np.concatenate((R.T @ [0.0, ht, 0.0], np.zeros(3)))
        _, _, report = evaluate(load, model, state(model, pose=pose, twist=twist))
        thrust = -report["hydro_force"][0]
        lighthill = 0.5 * M2 * (ht**2 - U**2 * np.tan(theta) ** 2)
        assert abs(lighthill) > 1e-6
        np.testing.assert_allclose(thrust, lighthill, rtol=2e-3)
        tip_velocity = np.array([0.0, ht, 0.0]) - [U, 0.0, 0.0]
        power = report["wake_force"] @ tip_velocity
        Vr_local = R.T @ tip_velocity
        np.testing.assert_allclose(power, 0.5 * M2 * Vr_local[1] ** 2 * Vr_local[0], rtol=1e-12)
        assert power < 0.0
        np.testing.assert_allclose(report["wake_power"], [power], rtol=1e-12)


# ---------------------------------------------------------------------------------------------
# 4. added mass through the dynamics
# ---------------------------------------------------------------------------------------------
def test_added_mass_slows_lateral_acceleration():
    """A uniform neutrally buoyant body at rest in still water pushed by a uniform lateral force
    density f accelerates at ``f / (m_b + m_f2)`` along n and ``f / (m_b + m_f3)`` along a
    (forward dynamics with the load's added inertia), without bending; ratio
    ``m_b / (m_b + m_f2) = a / (a + b)``."""
    model = free_model(beam(), segments=4)
    hydro = ElongatedBodyHydrodynamics("fish")
    st = state(model)
    k = softloco.forward_kinematics(model, st)
    f = 0.7
    for axis, added in ((1, M2), (2, M3)):
        density = np.zeros(6)
        density[axis] = f
        loads = [DistributedLoad("fish", density), hydro]
        wrench, inertia, _, _ = sum_loads(loads, 0.0, model, k.body_pose, k.body_twist, st.q, st.dq)
        r = softloco.forward_dynamics(model, st, external_wrench=wrench, added_inertia=inertia)
        expected = np.zeros(6)
        expected[axis] = f / (M_B + added)
        np.testing.assert_allclose(r.base_acceleration, expected, atol=1e-12 * f / M_B)
        assert np.abs(r.joint_acceleration).max() < 1e-9
        if axis == 1:
            np.testing.assert_allclose(r.base_acceleration[1] * (M_B + M2) / f, 1.0, rtol=1e-12)
            np.testing.assert_allclose(M_B / (M_B + M2), A / (A + B), rtol=1e-14)
    # a body coasting along its axis feels nothing and keeps its velocity
    st = state(model, twist=[0.8, 0, 0, 0, 0, 0])
    k = softloco.forward_kinematics(model, st)
    wrench, inertia, _, _ = hydro.wrenches(0.0, model, k.body_pose, k.body_twist, st.q, st.dq)
    assert np.abs(wrench).max() == 0.0
    r = softloco.forward_dynamics(model, st, external_wrench=wrench, added_inertia=inertia)
    assert np.abs(r.base_acceleration).max() < 1e-12


@pytest.mark.parametrize("buoyancy", [True, False])
def test_archimedes(buoyancy):
    """Gravity in the model, a neutrally buoyant body at rest in still water: the buoyancy
    ``-rho A g`` holds it (zero acceleration); without buoyancy it sinks along a (world z) at
    ``g m_b / (m_b + m_f3)``, slowed by the added mass."""
    g = 9.81
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, -g))
    builder.add_beam("fish", beam(), discretization=GeometricallyExact(segments=3))
    model = builder.build()
    load = ElongatedBodyHydrodynamics("fish", buoyancy=buoyancy)
    st = state(model)
    k = softloco.forward_kinematics(model, st)
    wrench, added, _, _ = load.wrenches(0.0, model, k.body_pose, k.body_twist, st.q, st.dq)
    r = softloco.forward_dynamics(model, st, external_wrench=wrench, added_inertia=added)
    expected = 0.0 if buoyancy else -g * M_B / (M_B + M3)
    np.testing.assert_allclose(r.base_acceleration, [0, 0, expected, 0, 0, 0], atol=1e-12)


def test_added_moment_of_inertia_under_a_pure_couple():
    """One rigid segment, pure couple C about a: it spins about its centre with
    ``Omega_dot = C / (J + m_f2 l^3 / 12)`` (J the body's own inertia about the centre); the nose
    (the body origin) accelerates at ``-Omega_dot l / 2`` along n."""
    model = free_model(beam(), segments=1, gauss_points=6)
    hydro = ElongatedBodyHydrodynamics("fish")
    st = state(model)
    k = softloco.forward_kinematics(model, st)
    couple = 2e-3
    _, added, _, _ = hydro.wrenches(0.0, model, k.body_pose, k.body_twist, st.q, st.dq)
    wrench = np.zeros((1, 6))
    wrench[0, 5] = couple
    r = softloco.forward_dynamics(model, st, external_wrench=wrench, added_inertia=added)
    J = RHO * (np.pi * A**3 * B / 4.0 * LENGTH + np.pi * A * B * LENGTH**3 / 12.0)
    spin = couple / (J + M2 * LENGTH**3 / 12.0)
    np.testing.assert_allclose(r.base_acceleration[5], spin, rtol=1e-12)
    np.testing.assert_allclose(r.base_acceleration[1], -spin * LENGTH / 2.0, rtol=1e-12)
    np.testing.assert_allclose(added[0], added[0].T, atol=1e-18)


def test_eq48_couple_from_the_pressure_on_a_tapered_surface():
    """Linearly tapered body: the strip couple of a lateral acceleration, integrated directly
    from the pressure ``p = -rho d(phi)/dt`` of the 2-D potential ``phi = -W (b/a) x_n`` on the
    surface ``(X, a cos t, b sin t)``, equals the coefficient the load puts in the added inertia
    (``flow_couple='derived'``), symmetrically; 'none' leaves the strip value ``int m_f2 X``.
    An accelerating lateral stream on the fixed body gives the same couple with the opposite
    sign (relative acceleration)."""
    a0, a1, b0, b1 = 0.006, 0.02, 0.01, 0.05
    section = EllipticSection(lambda X: a0 + a1 * X, lambda X: b0 + b1 * X)
    model = free_model(beam(section), segments=1, gauss_points=6)

    def pressure_couples(X):
        """(couple about a per unit W_dot along n, couple about n per unit W_dot along a)."""
        t = np.linspace(0.0, 2 * np.pi, 4001)[:-1]
        dt, h = t[1] - t[0], 1e-6

        def surface(Xs):
            a, b = a0 + a1 * Xs, b0 + b1 * Xs
            return np.stack([np.full_like(t, Xs), a * np.cos(t), b * np.sin(t)], axis=1)

        r = surface(X)
        dX = (surface(X + h) - surface(X - h)) / (2 * h)
        dtheta = np.stack([np.zeros_like(t), -(a0 + a1 * X) * np.sin(t),
                           (b0 + b1 * X) * np.cos(t)], axis=1)
        normal = np.cross(dtheta, dX)                       # outward, per dt dX
        a, b = a0 + a1 * X, b0 + b1 * X
        p_n = RHO * (b / a) * r[:, 1]                        # unit acceleration along n
        p_a = RHO * (a / b) * r[:, 2]                        # unit acceleration along a
        couple_a = np.sum(np.cross(r - [X, 0, 0], -p_n[:, None] * normal)[:, 2]) * dt
        couple_n = np.sum(np.cross(r - [X, 0, 0], -p_a[:, None] * normal)[:, 1]) * dt
        return couple_a, couple_n

    X, w = gauss(6)
    ca, cn = np.array([pressure_couples(x) for x in X]).T
    m2 = RHO * np.pi * (b0 + b1 * X) ** 2
    m3 = RHO * np.pi * (a0 + a1 * X) ** 2
    st = state(model)
    k = softloco.forward_kinematics(model, st)
    for couple, sign in (("derived", 1.0), ("none", 0.0)):
        load = ElongatedBodyHydrodynamics("fish", flow_couple=couple)
        _, added, _, _ = load.wrenches(0.0, model, k.body_pose, k.body_twist, st.q, st.dq)
        A_ = added[0]
        # load = -A eta_dot: couple about a = -A[5, 1] V_dot_2, strip part int m_f2 X
        np.testing.assert_allclose(A_[5, 1], np.sum(w * (m2 * X - sign * ca)), rtol=1e-7)
        np.testing.assert_allclose(A_[4, 2], np.sum(w * (-m3 * X - sign * cn)), rtol=1e-7)
        np.testing.assert_allclose(A_, A_.T, rtol=0, atol=1e-16)
    # the couple is 1.5e-3 of the strip term here, 1e4 times the tolerance
    assert abs(np.sum(w * ca)) > 1e-3 * abs(np.sum(w * m2 * X))
    # fixed body, lateral stream accelerating at c along n, at t = 0 (stream still zero):
    # force (m_b + m_f2) c per length and the pressure couple of the relative acceleration -c
    c = 0.9
    load = ElongatedBodyHydrodynamics("fish", flow=LinearFlow((0, 0, 0), np.zeros((3, 3)),
                                                              (0, c, 0)), wake=False)
    _, _, report = evaluate(load, model, st)
    mb = RHO * np.pi * (a0 + a1 * X) * (b0 + b1 * X)
    np.testing.assert_allclose(report["hydro_force"], [0, np.sum(w * (mb + m2)) * c, 0], rtol=1e-12)
    moment = np.sum(w * ((mb + m2) * X * c + ca * (-c)))     # relative acceleration -c
    np.testing.assert_allclose(report["hydro_moment"], [0, 0, moment], rtol=1e-7)


# ---------------------------------------------------------------------------------------------
# invariance
# ---------------------------------------------------------------------------------------------
def test_galilean_invariance_in_a_uniform_stream():
    """A deformed, rotating tapered body in a steady uniform stream u gets the load of the same
    body moving at eta - (R^T u, 0) in still water; the two differ only through the relative
    acceleration: ``d/dt(R^T u) = -Omega x R^T u`` enters the added-mass term, so
    ``F_flow = F_rest - A (Omega x R^T u, 0)`` segment by segment (wake, derived couple on)."""
    model = free_model(beam(tapered()), segments=6)
    rng = np.random.default_rng(11)
    u = np.array([0.45, -0.1, 0.2])
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_rotvec([0.3, -0.5, 0.4]).as_matrix()
    st = state(model, pose=pose, twist=rng.normal(size=6) * [0.1, 0.1, 0.1, 1, 1, 1],
               q=0.5 * rng.normal(size=model.nv), dq=rng.normal(size=model.nv))
    k = softloco.forward_kinematics(model, st)
    flow_load = ElongatedBodyHydrodynamics("fish", flow=UniformFlow(u))
    rest_load = ElongatedBodyHydrodynamics("fish")
    wrench_flow, added, _, _ = flow_load.wrenches(0.0, model, k.body_pose, k.body_twist, st.q, st.dq)
    R = k.body_pose[:, :3, :3]
    local_u = np.einsum("kba,b->ka", R, u)
    relative = k.body_twist - np.concatenate((local_u, np.zeros_like(local_u)), axis=1)
    wrench_rest, _, _, _ = rest_load.wrenches(0.0, model, k.body_pose, relative, st.q, st.dq)
    shift = np.concatenate((np.cross(k.body_twist[:, 3:], local_u), np.zeros_like(local_u)),
                           axis=1)
    expected = wrench_rest - np.einsum("kab,kb->ka", added, shift)
    assert np.abs(wrench_flow - wrench_rest).max() > 1e-4       # the correction matters
    np.testing.assert_allclose(wrench_flow, expected, rtol=1e-11, atol=1e-14)


# ---------------------------------------------------------------------------------------------
# 5. Kirchhoff: body + fluid impulse and energy in still water
# ---------------------------------------------------------------------------------------------
def fluid_impulse_and_energy(model, st):
    """World impulse (6,) about the origin and kinetic energy of the strips' fluid,
    ``sum w Ad^-T M_f eta_p`` and ``sum w eta_p^T M_f eta_p / 2`` (uniform section)."""
    layout = model.beam_layout("fish")
    segment, X, weight = layout.material_points()
    k = softloco.forward_kinematics(model, st)
    Mf = np.diag([0.0, M2, M3, RHO * np.pi * (A**2 - B**2) ** 2 / 8.0, 0.0, 0.0])
    impulse, energy = np.zeros(6), 0.0
    for seg, Xi, wi in zip(segment, X, weight, strict=True):
        g = k.body_pose[seg]
        x = Xi - seg * layout.h
        V, W = k.body_twist[seg, :3], k.body_twist[seg, 3:]
        eta = np.concatenate((V + np.cross(W, [x, 0.0, 0.0]), W))
        h = Mf @ eta
        R, p = g[:3, :3], g[:3, 3] + g[:3, 0] * x
        impulse += wi * np.concatenate((R @ h[:3], np.cross(p, R @ h[:3]) + R @ h[3:]))
        energy += 0.5 * wi * eta @ h
    return impulse, energy


def test_kirchhoff_conservation_in_still_water():
    """A free, flexible (undamped) uniform elliptic beam tumbling in still water, no wake:
    the LAEBT load is minus the rate of the fluid's impulse, so the body's momentum plus the
    strips' fluid impulse and the body's energy plus the fluid kinetic energy are conserved."""
    model = free_model(beam(stiffness=(1, 1, 1, 1, 1, 5e-3)), segments=3, gauss_points=4)
    load = ElongatedBodyHydrodynamics("fish", wake=False)
    st0 = state(model, twist=[-0.3, 0.08, -0.05, 0.4, -0.3, 1.2], dq=[0.5, -1.0])
    traj = softloco.simulate(model, st0, 0.4, rtol=1e-11, atol=1e-13, samples=9, loads=[load])
    totals, energies, fluid_share = [], [], []
    for i in range(len(traj.time)):
        st = traj.state(i)
        impulse, energy = fluid_impulse_and_energy(model, st)
        totals.append(traj.spatial_momentum[i] + impulse)
        energies.append(traj.kinetic_energy[i] + traj.elastic_energy[i] + energy)
        fluid_share.append(energy / energies[-1])
    totals, energies = np.array(totals), np.array(energies)
    assert min(fluid_share) > 0.3           # the fluid matters
    scale = np.abs(totals).max(axis=0)
    # measured: ~1e-10 relative
    assert np.abs(totals - totals[0]).max(axis=0).max() < 1e-7 * scale.max()
    np.testing.assert_allclose(energies, energies[0], rtol=1e-7)
    assert np.abs(traj.q).max() > 0.05       # it did bend and tumble
    assert np.abs(traj.base_pose[-1, :3, :3] - np.eye(3)).max() > 0.1


def test_energy_shed_into_the_wake():
    """The same beam swimming nose first with the wake term: the distributed load still
    conserves energy, so the total energy (body + strips' fluid) falls at exactly the rate the
    tip wrench works in the relative motion, ``dE/dt = (eta_r^T M_f eta_r)(e1^T eta_r) / 2 < 0``
    (the report's ``wake_power``, integrated by Simpson's rule). The sign of eq. 44 printed in
    the paper (docs/physics.md#a8-sign-of-the-tail-wrench-eq-44) would feed energy into the body instead."""
    model = free_model(beam(stiffness=(1, 1, 1, 1, 1, 5e-3)), segments=3, gauss_points=4)
    load = ElongatedBodyHydrodynamics("fish")
    st0 = state(model, twist=[-0.3, 0.08, -0.05, 0.4, -0.3, 1.2], dq=[0.5, -1.0])
    traj = softloco.simulate(model, st0, 0.4, rtol=1e-11, atol=1e-13, samples=161, loads=[load])
    energy = np.array([traj.kinetic_energy[i] + traj.elastic_energy[i]
                       + fluid_impulse_and_energy(model, traj.state(i))[1]
                       for i in range(len(traj.time))])
    power = traj.load_reports["wake_power"][:, 0]
    assert np.all(power < 0.0) and np.all(np.diff(energy) < 0.0)
    shed = scipy.integrate.cumulative_simpson(power, x=traj.time, initial=0.0)
    assert energy[0] - energy[-1] > 0.3 * energy[0]
    # measured: 2e-9 of the energy lost
    np.testing.assert_allclose(energy - energy[0], shed, atol=1e-6 * (energy[0] - energy[-1]))


# ---------------------------------------------------------------------------------------------
# 6. input errors
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, field", [
    ({"fluid_density": -1.0}, "fluid_density"),
    ({"fluid_density": "water"}, "fluid_density"),
    ({"fluid_density": np.nan}, "fluid_density"),
    ({"flow_couple": "paper"}, "flow_couple"),
    ({"wake": "yes"}, "wake"),
    ({"buoyancy": 1}, "buoyancy"),
    ({"flow": object()}, "flow"),
])
def test_bad_arguments_name_the_field(kwargs, field):
    with pytest.raises(ModelError, match=field):
        ElongatedBodyHydrodynamics("fish", **kwargs)


def test_bad_beam_names_the_field():
    with pytest.raises(ModelError, match="beam"):
        ElongatedBodyHydrodynamics(3)
    model = free_model(beam(), segments=1)
    st = state(model)
    k = softloco.forward_kinematics(model, st)
    with pytest.raises(ModelError, match="beam"):
        ElongatedBodyHydrodynamics("tail").wrenches(0.0, model, k.body_pose, k.body_twist,
                                                    st.q, st.dq)


def test_elliptic_added_mass_coefficients():
    """Ellipse of semi-axes (a along n, b along a): motion along n has added mass rho pi b^2
    (the semi-axis across the motion), a flat plate (a -> 0) moving broadside rho pi b^2, edgewise
    nothing; circle: rho pi r^2 both ways and no roll inertia."""
    m2, m3, I1, mb = elliptic_added_mass(0.0, 0.02, RHO)
    assert m2 == pytest.approx(RHO * np.pi * 0.02**2) and m3 == 0.0 and mb == 0.0
    assert I1 == pytest.approx(RHO * np.pi * 0.02**4 / 8.0)     # plate in roll: rho pi b^4 / 8
    m2, m3, I1, mb = elliptic_added_mass(0.01, 0.01, RHO)
    assert m2 == m3 == pytest.approx(RHO * np.pi * 1e-4) and I1 == 0.0 and mb == m2
