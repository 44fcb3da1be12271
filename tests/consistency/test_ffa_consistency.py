"""Floating-frame (modal) bodies inside the mixed algorithm: FFA against GEA, conservation laws,
power and momentum balances, and the inverse/forward/mixed round trips
(docs/physics.md#the-mixed-newton-euler-algorithm,
docs/physics.md#floating-frame-discretization, docs/physics.md#reference-values).

Time integration uses a small Runge-Kutta-Munthe-Kaas method of order 4 written here on top of
``softloco.mixed_dynamics`` (independent of softloco's integrators): over a step the base pose
is ``g_n exp(Theta^)`` with ``dTheta/dt = eta_0 + ad_Theta eta_0 / 2 + ad_Theta^2 eta_0 / 12``
(dexp^-1 truncated after the term that keeps the fourth order).

Rates of invariants (energy, momentum) at one instant are five-point central differences
along the state's velocity ``(g_0 eta_0^, eta_0_dot, q_dot, q_ddot)`` given by the dynamics
(fourth-order accurate whatever curve realises that velocity; the plain two-point difference
is not accurate enough for the fast modal motions here).
"""

import numpy as np
import pytest
import scipy.integrate
import scipy.optimize

import softloco
from softloco.bodies import Beam, CircularSection, EllipticSection, GeometricallyExact, beam_shape
from softloco.bodies.ffa import FloatingFrame
from softloco.bodies.modes import CantileverModes

# --------------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------------


def hat(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def ad(twist):
    out = np.zeros((6, 6))
    out[:3, :3] = out[3:, 3:] = hat(twist[3:])
    out[:3, 3:] = hat(twist[:3])
    return out


def exp_se3(twist):
    """SE(3) exponential of [v; w] (Rodrigues), 4x4."""
    v, w = twist[:3], twist[3:]
    t = np.linalg.norm(w)
    W = hat(w)
    if t < 1e-6:
        R = np.eye(3) + W + W @ W / 2.0
        V = np.eye(3) + W / 2.0 + W @ W / 6.0
    else:
        R = np.eye(3) + np.sin(t) / t * W + (1.0 - np.cos(t)) / t**2 * W @ W
        V = np.eye(3) + (1.0 - np.cos(t)) / t**2 * W + (t - np.sin(t)) / t**3 * W @ W
    g = np.eye(4)
    g[:3, :3], g[:3, 3] = R, V @ v
    return g


def rotation(axis, angle):
    g = np.eye(4)
    g[:3, :3] = exp_se3(np.concatenate((np.zeros(3), angle * np.asarray(axis, float))))[:3, :3]
    return g


def rk4_step(model, state, t, dt, controls=None):
    """One RKMK4 step of the mixed dynamics; ``controls(t, state)`` gives mixed_dynamics kwargs."""
    nv = model.nv
    controls = controls or (lambda t, state: {})

    def derivative(y, time):
        theta, twist, q, dq = y[:6], y[6:12], y[12:12 + nv], y[12 + nv:]
        current = softloco.State(state.base_pose @ exp_se3(theta), twist, q, dq)
        result = softloco.mixed_dynamics(model, current, **controls(time, current))
        a = ad(theta)
        return np.concatenate((twist + 0.5 * a @ twist + a @ a @ twist / 12.0,
                               result.base_acceleration, dq, result.joint_acceleration))

    y0 = np.concatenate((np.zeros(6), state.base_twist, state.q, state.dq))
    k1 = derivative(y0, t)
    k2 = derivative(y0 + 0.5 * dt * k1, t + 0.5 * dt)
    k3 = derivative(y0 + 0.5 * dt * k2, t + 0.5 * dt)
    k4 = derivative(y0 + dt * k3, t + dt)
    y = y0 + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return softloco.State(state.base_pose @ exp_se3(y[:6]), y[6:12], y[12:12 + nv], y[12 + nv:])


def modal_elastic_energy(model, state):
    """sum over modal bodies of r^T K r / 2, K from the compiled ModalBody."""
    total = 0.0
    for j, body in model.modal_bodies.items():
        r = state.q[model.joint_slice(f"{model.body_names[j]}.modes")]
        total += 0.5 * r @ body.stiffness @ r
    return float(total)


def modal_dissipation(model, state):
    """sum over modal bodies of r_dot^T D r_dot (W)."""
    total = 0.0
    for j, body in model.modal_bodies.items():
        dr = state.dq[model.joint_slice(f"{model.body_names[j]}.modes")]
        total += dr @ body.damping @ dr
    return float(total)


def joint_dissipation(model, state):
    """sum over joints of q_dot^T C q_dot (W), C the joints' passive damping."""
    total = 0.0
    for j in range(1, model.nb):
        s, d = model.v_start[j], model.joint_dof[j]
        if d:
            total += state.dq[s:s + d] @ model.joint_damping[s:s + d, :d] @ state.dq[s:s + d]
    return float(total)


def energy(model, state):
    """Kinetic + gravitational + elastic energy (J) of ``invariants``, whose elastic part must be
    the modal bodies' r^T K r / 2 plus the joints' springs q^T K q / 2, computed here."""
    inv = softloco.invariants(model, state)
    springs = sum(0.5 * state.q[s:s + d] @ model.joint_stiffness[s:s + d, :d] @ state.q[s:s + d]
                  for s, d in zip(model.v_start[1:], model.joint_dof[1:], strict=True))
    assert inv.elastic_energy == pytest.approx(modal_elastic_energy(model, state) + springs,
                                               rel=1e-13)
    return inv.kinetic_energy + inv.potential_energy + inv.elastic_energy


def along_flow(function, state, result, step=1e-5):
    """d/dt function(state) along the motion of the dynamics ``result`` (five-point stencil)."""
    values = {}
    for k in (-2, -1, 1, 2):
        h = k * step
        moved = softloco.State(state.base_pose @ exp_se3(h * state.base_twist),
                               state.base_twist + h * result.base_acceleration,
                               state.q + h * state.dq, state.dq + h * result.joint_acceleration)
        values[k] = function(moved)
    return (values[-2] - values[2] + 8.0 * (values[1] - values[-1])) / (12.0 * step)


def world_wrench(pose, wrench):
    """A body-frame wrench about the body origin, in world axes about the world origin."""
    R, p = pose[:3, :3], pose[:3, 3]
    f = R @ wrench[:3]
    return np.concatenate((f, R @ wrench[3:] + np.cross(p, f)))


def random_state(rng, model, modal_scale=0.02, speed=1.0):
    q = rng.normal(0.0, 0.3, model.nq)
    q[~model.joint_coordinates] = rng.normal(0.0, modal_scale, int((~model.joint_coordinates).sum()))
    pose = exp_se3(rng.normal(0.0, 0.5, 6))
    return softloco.State(pose, rng.normal(0.0, speed, 6), q, rng.normal(0.0, speed, model.nv))


# --------------------------------------------------------------------------------------------
# Models
# --------------------------------------------------------------------------------------------

WING = Beam(0.1, EllipticSection(3e-3, 1.5e-3), 1000.0, young_modulus=1e6, shear_modulus=3e4,
            strains="kirchhoff")
WING_MODES = CantileverModes(0.1, torsion=1, bending_n=1, bending_a=1)


def two_wing_model(gravity=(0.0, 0.0, 0.0), beam=WING, stiffness=0.0):
    """A rigid base with two modal wings: one clamped to the base, one clamped to a hinge body
    on a revolute joint (clamped modes 8, 17 and 69 rad/s)."""
    builder = softloco.ModelBuilder(gravity=gravity)
    builder.add_base("body", softloco.RigidInertia(5e-3, (0.0, 0.0, 0.002),
                                                   np.diag([4e-7, 3e-7, 2e-7])))
    builder.add_beam("left", beam, parent="body",
                     placement=softloco.translation((0.0, 0.01, 0.005)) @ rotation((0, 0, 1), np.pi / 2),
                     discretization=FloatingFrame(WING_MODES))
    builder.add_body("hinge", "body", softloco.RevoluteJoint((1.0, 0.0, 0.0), stiffness=stiffness),
                     softloco.RigidInertia(2e-4, (0.0, -0.002, 0.0), np.eye(3) * 1e-9),
                     placement=softloco.translation((0.0, -0.01, 0.005)))
    builder.add_beam("right", beam, parent="hinge",
                     placement=softloco.translation((0.0, -0.004, 0.0)) @ rotation((0, 0, 1), -np.pi / 2),
                     discretization=FloatingFrame(WING_MODES))
    return builder.build()


ARM = Beam(0.3, CircularSection(6e-3), 1100.0, young_modulus=2e6, shear_modulus=8e5,
           strains="reissner", damping=(1e-2, 1e-2, 1e-2, 1e-4, 1e-4, 1e-4))


def successor_model(gravity=(0.0, 0.0, -9.81)):
    """A modal beam with successors at its tip: a hub on a revolute joint carries the modal
    'arm' (stretch, twist and both bendings); at the arm's tip hang a rigid 'paddle' on a
    revolute joint (placed off-axis) and a second modal beam 'finger', itself carrying a rigid
    'nail' at its tip."""
    builder = softloco.ModelBuilder(gravity=gravity)
    builder.add_base("base", softloco.RigidInertia(0.5, (0.01, 0.0, 0.0), np.diag([2e-3, 3e-3, 4e-3])))
    builder.add_body("hub", "base", softloco.RevoluteJoint((0.0, 0.0, 1.0)),
                     softloco.RigidInertia(0.05, (0.0, 0.0, 0.0), np.eye(3) * 1e-5),
                     placement=softloco.translation((0.05, 0.0, 0.0)))
    basis = CantileverModes(0.3, torsion=1, axial=1, bending_n=2, bending_a=2)
    builder.add_beam("arm", ARM, parent="hub", placement=softloco.translation((0.02, 0.0, 0.0)),
                     discretization=FloatingFrame(basis))
    builder.add_body("paddle", "arm", softloco.RevoluteJoint((0.0, 1.0, 0.0)),
                     softloco.RigidInertia(0.02, (0.03, 0.0, 0.01), np.diag([1e-5, 2e-5, 3e-5])),
                     placement=softloco.translation((0.01, 0.02, 0.0)))
    finger = Beam(0.15, CircularSection(4e-3), 1100.0, young_modulus=2e6, shear_modulus=8e5,
                  strains="kirchhoff", damping=(0.0, 0.0, 0.0, 1e-5, 1e-5, 1e-5))
    builder.add_beam("finger", finger, parent="arm",
                     placement=rotation((0.0, 0.0, 1.0), 0.7) @ rotation((1.0, 0.0, 0.0), 0.3),
                     discretization=FloatingFrame(CantileverModes(0.15, torsion=1, bending_n=1,
                                                                  bending_a=1)))
    builder.add_body("nail", "finger", softloco.FixedJoint(),
                     softloco.RigidInertia(0.01, (0.005, 0.0, 0.0), np.eye(3) * 2e-7))
    return builder.build()


# --------------------------------------------------------------------------------------------
# 3. FFA against GEA under a harmonic motion of the clamp
# --------------------------------------------------------------------------------------------

SPAN, RADIUS, DENSITY, YOUNG = 0.5, 5e-3, 1000.0, 1e8
EI = YOUNG * np.pi * RADIUS**4 / 4.0
MU = DENSITY * np.pi * RADIUS**2
OMEGA_1 = 1.8751040687119611**2 * np.sqrt(EI / (MU * SPAN**4))      # 11.12 rad/s
FORCING = 0.5 * OMEGA_1
AMPLITUDE = 2e-3                                                     # clamp motion, m


def shaker(discretization):
    beam = Beam(SPAN, CircularSection(RADIUS), DENSITY, young_modulus=YOUNG, shear_modulus=4e7,
                strains="planar-bending")
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    builder.add_base("clamp", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3) * 1e-2))
    builder.add_beam("rod", beam, parent="clamp", discretization=discretization)
    return builder.build()


def clamp_acceleration(t):
    """Clamp at y = AMPLITUDE cos(FORCING t) (world y = the beam's n axis)."""
    return np.array([0.0, -AMPLITUDE * FORCING**2 * np.cos(FORCING * t), 0.0, 0.0, 0.0, 0.0])


def linear_steady_state(model, step=1e-7):
    """q(t) = Q cos(FORCING t) of the linearized forward dynamics about rest:
    ``q_ddot = A q + b a_clamp`` gives ``(A + FORCING^2) Q = b AMPLITUDE FORCING^2``."""
    n = model.nv
    A = np.empty((n, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = step
        plus, minus = (softloco.forward_dynamics(model, softloco.State.at_rest(model, q=s * e),
                                                 base_acceleration=np.zeros(6)).joint_acceleration
                       for s in (1.0, -1.0))
        A[:, k] = (plus - minus) / (2.0 * step)
    b = softloco.forward_dynamics(model, softloco.State.at_rest(model),
                                  base_acceleration=np.array([0.0, 1.0, 0, 0, 0, 0])).joint_acceleration
    return np.linalg.solve(A + FORCING**2 * np.eye(n), b * AMPLITUDE * FORCING**2)


def observables(model, state, t):
    """Tip deflection relative to the clamp (m), root reaction force along y (N) and moment
    about z (N m), world axes at the root (the wrench the clamp exerts on the beam)."""
    result = softloco.forward_dynamics(model, state, base_acceleration=clamp_acceleration(t))
    if model.modal_bodies:
        j = model.body_index("rod")
        tip = model.modal_bodies[j].tip_shapes[0] @ state.q[model.joint_slice("rod.modes")]
        deflection = tip[1]            # eq. 15: the tip sits at l e1 + Phi_d(l) r exactly
    else:
        j = model.body_index("rod[0]")
        deflection = beam_shape(model, state, "rod", X=[SPAN]).positions[0, 1] - state.base_pose[1, 3]
    R = result.body_pose[j][:3, :3]
    return np.array([deflection, (R @ result.body_wrench[j][:3])[1], (R @ result.body_wrench[j][3:])[2]])


def euler_bernoulli_steady_state():
    """Amplitudes of the same three quantities for a Euler-Bernoulli cantilever whose clamp
    moves as AMPLITUDE cos(FORCING t): absolute deflection U(x) with EI U'''' = mu FORCING^2 U,
    U(0) = AMPLITUDE, U'(0) = 0, U''(l) = U'''(l) = 0; reactions from the momentum balance
    (force -FORCING^2 mu int U, moment about the root -FORCING^2 mu int x U)."""
    beta = (MU * FORCING**2 / EI) ** 0.25
    bl = beta * SPAN
    system = np.array([[1.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 1.0],
                       [np.cosh(bl), np.sinh(bl), -np.cos(bl), -np.sin(bl)],
                       [np.sinh(bl), np.cosh(bl), np.sin(bl), -np.cos(bl)]])
    c = np.linalg.solve(system, [AMPLITUDE, 0.0, 0.0, 0.0])

    def U(x):
        return (c[0] * np.cosh(beta * x) + c[1] * np.sinh(beta * x) + c[2] * np.cos(beta * x)
                + c[3] * np.sin(beta * x))

    force = -FORCING**2 * MU * scipy.integrate.quad(U, 0.0, SPAN, epsabs=0.0, epsrel=1e-12)[0]
    moment = -FORCING**2 * MU * scipy.integrate.quad(lambda x: x * U(x), 0.0, SPAN, epsabs=0.0,
                                                     epsrel=1e-12)[0]
    return np.array([U(SPAN) - AMPLITUDE, force, moment])


def forced_run(model, steps, samples=16):
    """Integrate one forcing period with RK4 from the linear steady state at t = 0; return the
    sample times, the observables there and the linear prediction."""
    Q = linear_steady_state(model)
    state = softloco.State(softloco.translation((0.0, AMPLITUDE, 0.0)), np.zeros(6), Q, np.zeros(model.nv))
    start = observables(model, state, 0.0)
    dt = 2.0 * np.pi / FORCING / steps
    times, values = [], []
    for n in range(steps):
        state = rk4_step(model, state, n * dt, dt, lambda t, s: {"base_acceleration": clamp_acceleration(t)})
        if (n + 1) % (steps // samples) == 0:
            times.append((n + 1) * dt)
            values.append(observables(model, state, (n + 1) * dt))
    times = np.array(times)
    return times, np.array(values), start[None, :] * np.cos(FORCING * times)[:, None]


def test_forced_amplitudes_converge_to_euler_bernoulli_for_ffa_and_gea():
    """Steady forced response at half the first resonance, linearized about rest, against the
    Euler-Bernoulli closed form (tip deflection 1.03 mm, root force 2.93 mN, root moment
    0.787 mN m). Measured relative errors (tip, force, moment):
    FFA 1 mode 1.0e-2, 1.0e-3, 3.7e-4; 2 modes 6.4e-4, 4.5e-5, 1.7e-5; 4 modes 8e-6, 4e-6,
    2.8e-5 (the rotary inertia of the sections, absent from Euler-Bernoulli);
    GEA 10 segments 1.3e-2, 3.4e-3, 3.8e-3; 20: 3.3e-3, 8.4e-4, 9.8e-4 (second order)."""
    exact = euler_bernoulli_steady_state()
    ffa = []
    for n in (1, 2, 4):
        model = shaker(FloatingFrame(CantileverModes(SPAN, bending_n=n)))
        state = softloco.State(softloco.translation((0.0, AMPLITUDE, 0.0)), np.zeros(6),
                               linear_steady_state(model), np.zeros(model.nv))
        ffa.append(np.abs(observables(model, state, 0.0) / exact - 1.0))
    gea = []
    for N in (10, 20):
        model = shaker(GeometricallyExact(N))
        state = softloco.State(softloco.translation((0.0, AMPLITUDE, 0.0)), np.zeros(6),
                               linear_steady_state(model), np.zeros(model.nv))
        gea.append(np.abs(observables(model, state, 0.0) / exact - 1.0))
    ffa, gea = np.array(ffa), np.array(gea)
    assert ffa[0, 0] > 3e-3                           # one mode is visibly not converged...
    assert np.all(ffa[2] < 1e-4), ffa                  # ...four are
    assert ffa[2, 0] < ffa[1, 0] < ffa[0, 0]
    assert np.all(gea[1] < 5e-3), gea
    assert np.all(gea[1] < 0.4 * gea[0]), gea          # second order: 0.25 expected


def test_ffa_and_gea_agree_over_a_period_of_harmonic_clamp_motion():
    """RK4 over one forcing period of the full nonlinear dynamics (FFA: 4 cantilever modes,
    400 steps; GEA: 20 segments, 4480 steps, stable for its highest mode 8.2e3 rad/s), both
    started on their linear steady state. Each run stays on its steady state (measured drift
    <= 2e-7 FFA, 3e-6 GEA, of the amplitudes); the tip deflection and root reaction of the two
    models agree within 1 % (measured 3.3e-3, 8.4e-4, 9.7e-4) and with Euler-Bernoulli."""
    exact = euler_bernoulli_steady_state()
    runs = {}
    for name, discretization, steps in (
            ("ffa", FloatingFrame(CantileverModes(SPAN, bending_n=4)), 400),
            ("gea", GeometricallyExact(20), 4480)):
        model = shaker(discretization)
        times, values, predicted = forced_run(model, steps)
        drift = np.abs(values - predicted).max(axis=0) / np.abs(exact)
        assert np.all(drift < 1e-4), (name, drift)
        runs[name] = values
    analytic = exact[None, :] * np.cos(FORCING * times)[:, None]
    difference = np.abs(runs["ffa"] - runs["gea"]).max(axis=0) / np.abs(exact)
    assert np.all(difference < 1e-2), difference
    assert np.all(np.abs(runs["ffa"] - analytic).max(axis=0) / np.abs(exact) < 1e-4)
    assert np.all(np.abs(runs["gea"] - analytic).max(axis=0) / np.abs(exact) < 5e-3)


# --------------------------------------------------------------------------------------------
# 4. Free-floating system with modal wings: conservation and power balance
# --------------------------------------------------------------------------------------------


def test_free_floating_two_wing_system_conserves_momentum_and_energy():
    """No gravity, no damping, torque-free hinge, large initial motion (tip deflections ~5 % of
    the span, twist 0.2 rad): over 0.6 s (about 6 periods of the fastest mode) the spatial
    momentum and the energy (kinetic + r^T K r / 2) drift at the integrator's order. Measured
    relative drifts: energy 2.4e-6 (dt = 3 ms) -> 7.6e-8 (1.5 ms); momentum 3.7e-8 -> 1.7e-9;
    the modal energy swings over 5 % of the total meanwhile."""
    model = two_wing_model()
    rng = np.random.default_rng(4)
    q = np.zeros(model.nq)
    for name in ("left.modes", "right.modes"):
        q[model.joint_slice(name)] = (0.2, 0.005, -0.004)          # twist, bending n, bending a
    q[model.joint_slice("hinge")] = 0.3
    dq = rng.normal(0.0, 1.0, model.nv) * 0.1
    dq[model.joint_slice("hinge")] = 3.0
    start = softloco.State(np.eye(4), np.concatenate((rng.normal(0, 0.05, 3), rng.normal(0, 2.0, 3))),
                           q, dq)
    E0 = energy(model, start)
    h0 = softloco.invariants(model, start).spatial_momentum
    drifts = []
    for steps in (200, 400):
        state, dt = start, 0.6 / steps
        modal = [modal_elastic_energy(model, start)]
        for n in range(steps):
            state = rk4_step(model, state, n * dt, dt)
            modal.append(modal_elastic_energy(model, state))
        inv = softloco.invariants(model, state)
        drifts.append((abs(energy(model, state) - E0) / E0,
                       np.linalg.norm(inv.spatial_momentum - h0) / np.linalg.norm(h0)))
    drifts = np.array(drifts)
    # the motion is not trivial: energy flows in and out of the modes
    assert max(modal) - min(modal) > 0.02 * E0
    assert drifts[1, 0] < 1e-6 and drifts[1, 1] < 1e-8, drifts
    assert drifts[0, 0] / drifts[1, 0] > 8.0, drifts
    assert drifts[0, 1] / drifts[1, 1] > 4.0, drifts


def test_power_balance_with_an_imposed_hinge():
    """The hinge follows an imposed acceleration (bo = 1), everything else is free: at random
    states the computed hinge torque supplies exactly the rate of change of the energy,
    tau q_dot = dE/dt, and the spatial momentum stays constant (no external load). Measured
    relative errors <= 7e-9 (tau q_dot >= 3e-3 E / s here) and |dh/dt| <= 7e-13 |h| omega_max
    (omega_max = 70 rad/s, the torsion mode)."""
    model = two_wing_model()
    hinge = model.joint_slice("hinge")
    imposed = np.zeros(model.nv, dtype=bool)
    imposed[hinge] = True
    rng = np.random.default_rng(5)
    for _ in range(5):
        state = random_state(rng, model, modal_scale=0.01)
        dq = state.dq.copy()
        dq[hinge] = rng.choice((-1.0, 1.0)) * rng.uniform(3.0, 6.0)     # a flapping stroke
        state = softloco.State(state.base_pose, state.base_twist, state.q, dq)
        acceleration = np.zeros(model.nv)
        acceleration[hinge] = rng.normal(0.0, 200.0)
        result = softloco.mixed_dynamics(model, state, imposed=imposed,
                                         joint_acceleration=acceleration)
        power = result.joint_torque[hinge] @ state.dq[hinge]
        rate = along_flow(lambda s: energy(model, s), state, result)
        assert abs(rate - power) < 1e-7 * abs(power), (rate, power)
        assert abs(power) > 1e-3 * energy(model, state)                   # a real exchange
        momentum_rate = along_flow(lambda s: softloco.invariants(model, s).spatial_momentum,
                                   state, result)
        h = softloco.invariants(model, state).spatial_momentum
        assert np.linalg.norm(momentum_rate) < 1e-7 * np.linalg.norm(h) * 70.0


# --------------------------------------------------------------------------------------------
# 5. Mixed algorithm with modal bodies: round trips, masks, successors at the tip
# --------------------------------------------------------------------------------------------

MODELS = {"two wings": lambda: two_wing_model(gravity=(0.0, 0.0, -9.81), beam=Beam(
    0.1, EllipticSection(3e-3, 1.5e-3), 1000.0, young_modulus=1e6, shear_modulus=3e4,
    strains="kirchhoff", damping=(0.0, 0.0, 0.0, 1e-6, 1e-5, 1e-5)), stiffness=1e-3),
    "successors at the tip": successor_model}


@pytest.fixture(scope="module", params=list(MODELS))
def model(request):
    return MODELS[request.param]()


def _loads(rng, model):
    return rng.normal(0.0, 0.05, (model.nb, 6))


def test_inverse_of_forward_returns_the_torques(model):
    """Forward dynamics with random joint torques and external wrenches, then inverse dynamics
    fed the joint accelerations: the torques come back, and so do the base and modal
    accelerations (the modal coordinates are free in both). Measured <= 9e-12 relative (torques;
    the hinge and the modes are light, so the joint torques are small against the inertial
    wrenches they balance), <= 3e-12 for the accelerations."""
    rng = np.random.default_rng(6)
    joints = model.joint_coordinates
    for _ in range(5):
        state = random_state(rng, model)
        wrench = _loads(rng, model)
        tau = np.where(joints, rng.normal(0.0, 0.01, model.nv), 0.0)
        forward = softloco.forward_dynamics(model, state, joint_torque=tau, external_wrench=wrench)
        inverse = softloco.inverse_dynamics(model, state, joint_acceleration=forward.joint_acceleration,
                                            external_wrench=wrench)
        assert np.abs(inverse.joint_torque[joints] - tau[joints]).max() < 1e-10 * np.abs(tau).max()
        scale = np.abs(forward.joint_acceleration).max()
        assert np.abs(inverse.joint_acceleration - forward.joint_acceleration).max() < 1e-10 * scale
        assert np.abs(inverse.base_acceleration - forward.base_acceleration).max() < 1e-10 * max(
            np.abs(forward.base_acceleration).max(), 1.0)
        assert np.abs(inverse.body_wrench - forward.body_wrench).max() < 1e-10 * np.abs(
            forward.body_wrench).max()


def test_random_masks_are_consistent(model):
    """Any mask over the joint coordinates, fed the forward solution (imposed accelerations for
    imposed joints, torques for the others), reproduces it; modal coordinates cannot be
    imposed. Measured <= 6e-12 relative."""
    rng = np.random.default_rng(7)
    joints = model.joint_coordinates
    for _ in range(6):
        state = random_state(rng, model)
        wrench = _loads(rng, model)
        tau = np.where(joints, rng.normal(0.0, 0.01, model.nv), 0.0)
        forward = softloco.forward_dynamics(model, state, joint_torque=tau, external_wrench=wrench)
        mask = joints & (rng.random(model.nv) < 0.5)
        mixed = softloco.mixed_dynamics(model, state, imposed=mask,
                                        joint_acceleration=np.where(mask, forward.joint_acceleration, 0.0),
                                        joint_torque=np.where(mask, 0.0, tau), external_wrench=wrench)
        scale = np.abs(forward.joint_acceleration).max()
        assert np.abs(mixed.joint_acceleration - forward.joint_acceleration).max() < 1e-10 * scale
        assert np.abs(mixed.joint_torque[joints] - tau[joints]).max() < 1e-10 * np.abs(tau).max()
        assert np.abs(mixed.base_acceleration - forward.base_acceleration).max() < 1e-10 * max(
            np.abs(forward.base_acceleration).max(), 1.0)
    modal = np.flatnonzero(~joints)[0]
    bad = np.zeros(model.nv, dtype=bool)
    bad[modal] = True
    with pytest.raises(softloco.StateError, match="imposed"):
        softloco.mixed_dynamics(model, random_state(rng, model), imposed=bad)


def test_momentum_rate_and_power_identities(model):
    """With gravity, external wrenches on every body, modal damping, random actuation and a
    random mask: dh/dt = sum of the external and gravity wrenches (world, about the origin) and
    dE/dt = sum tau q_dot + sum eta_j . F_j - r_dot^T D r_dot (E with the gravity potential).
    Measured <= 3.3e-11 relative (the modal damping removes >= 3 % of the power scale)."""
    rng = np.random.default_rng(8)
    joints = model.joint_coordinates
    for _ in range(4):
        state = random_state(rng, model)
        wrench = _loads(rng, model)
        mask = joints & (rng.random(model.nv) < 0.5)
        result = softloco.mixed_dynamics(
            model, state, imposed=mask,
            joint_acceleration=np.where(mask, rng.normal(0.0, 5.0, model.nv), 0.0),
            joint_torque=np.where(mask | ~joints, 0.0, rng.normal(0.0, 0.01, model.nv)),
            external_wrench=wrench)
        kin = softloco.forward_kinematics(model, state)
        inv = softloco.invariants(model, state)
        expected = sum(world_wrench(kin.body_pose[j], wrench[j]) for j in range(model.nb))
        gravity = model.total_mass * model.gravity
        expected = expected + np.concatenate((gravity, np.cross(inv.center_of_mass, gravity)))
        rate = along_flow(lambda s: softloco.invariants(model, s).spatial_momentum, state,
                          result)
        assert np.linalg.norm(rate - expected) < 1e-9 * np.linalg.norm(expected), (rate, expected)

        power = (result.joint_torque @ state.dq
                 + sum(kin.body_twist[j] @ wrench[j] for j in range(model.nb))
                 - modal_dissipation(model, state) - joint_dissipation(model, state))
        rate = along_flow(lambda s: energy(model, s), state, result)
        scale = abs(result.joint_torque @ state.dq) + modal_dissipation(model, state) + sum(
            abs(kin.body_twist[j] @ wrench[j]) for j in range(model.nb))
        assert abs(rate - power) < 1e-9 * scale, (rate, power, scale)
        assert modal_dissipation(model, state) > 1e-2 * scale       # damping is exercised


def test_successors_at_the_tip_feel_the_modal_motion():
    """The paddle and the finger hang at the arm's tip section, which moves with the arm's
    modal coordinates (eq. 15 at X = l): their poses follow, and their joint wrenches balance
    the tip's inertia. Here: the world pose of the finger's root equals the arm's floating frame
    composed with the tip section pose built from the tip shapes (exact exponential)."""
    model = successor_model()
    rng = np.random.default_rng(9)
    state = random_state(rng, model, modal_scale=0.05)
    kin = softloco.forward_kinematics(model, state)
    arm = model.body_index("arm")
    body = model.modal_bodies[arm]
    r = state.q[model.joint_slice("arm.modes")]
    tip = np.eye(4)
    tip[:3, :3] = exp_se3(np.concatenate((np.zeros(3), body.tip_shapes[1] @ r)))[:3, :3]
    tip[:3, 3] = np.array([body.length, 0.0, 0.0]) + body.tip_shapes[0] @ r
    finger = model.body_index("finger")
    expected = kin.body_pose[arm] @ tip @ model.joint_placement[finger]
    assert np.abs(kin.body_pose[finger] - expected).max() < 1e-12
    assert np.abs(tip[:3, 3] - (body.length, 0.0, 0.0)).max() > 1e-3     # the tip did move


# Tip mass on a modal beam against GEA and the closed form --------------------------------------


def tip_mass_model(discretization, length, beam, mass):
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    builder.add_base("clamp", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    builder.add_beam("rod", beam, parent="clamp", discretization=discretization)
    builder.add_body("tip", "rod", softloco.FixedJoint(),
                     softloco.RigidInertia(mass, rotational_inertia=np.eye(3) * mass * 1e-10))
    return builder.build()


def first_frequency(model, step=1e-7):
    """Lowest natural frequency from the forward dynamics with the clamp held (central
    differences of the accelerations at rest)."""
    n = model.nv
    A = np.empty((n, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = step
        plus, minus = (softloco.forward_dynamics(model, softloco.State.at_rest(model, q=s * e),
                                                 base_acceleration=np.zeros(6)).joint_acceleration
                       for s in (1.0, -1.0))
        A[:, k] = -(plus - minus) / (2.0 * step)
    eigenvalues = np.linalg.eigvals(A)
    return float(np.sqrt(np.min(eigenvalues.real)))


def test_modal_beam_with_a_tip_mass_matches_gea_and_the_closed_form():
    """A planar cantilever carrying a point mass equal to its own mass. Closed form: lambda = beta
    l solves 1 + cos cosh + (M / rho A l) lambda (cos sinh - sin cosh) = 0 (lambda_1 = 1.2479).
    FFA on 1, 2, 4, 6 cantilever modes converges from above, slowly since the modes do not meet
    the tip mass's shear condition (measured 9.7e-3, 1.5e-3, 2.0e-4, 5.9e-5); GEA (tip mass on
    its tip strain joint) -7.2e-4 with 20 segments, -1.8e-4 with 40; FFA and GEA within 2.4e-4."""
    length = 0.5
    beam = Beam(length, CircularSection(2e-3), DENSITY, young_modulus=YOUNG, shear_modulus=4e7,
                strains="planar-bending")
    mu = DENSITY * np.pi * 4e-6
    ratio = 1.0
    mass = ratio * mu * length
    root = scipy.optimize.brentq(lambda x: 1.0 + np.cos(x) * np.cosh(x) + ratio * x * (
        np.cos(x) * np.sinh(x) - np.sin(x) * np.cosh(x)), 0.5, 1.8, xtol=1e-15)
    assert root == pytest.approx(1.24792, abs=1e-5)
    exact = root**2 * np.sqrt(YOUNG * np.pi * 16e-12 / 4.0 / (mu * length**4))
    ffa = np.array([first_frequency(tip_mass_model(
        FloatingFrame(CantileverModes(length, bending_n=n)), length, beam, mass)) / exact - 1.0
        for n in (1, 2, 4, 6)])
    gea = np.array([first_frequency(tip_mass_model(GeometricallyExact(N), length, beam, mass))
                    / exact - 1.0 for N in (20, 40)])
    assert np.all(ffa > 0.0) and np.all(np.diff(ffa) < 0.0), ffa      # Rayleigh-Ritz
    assert ffa[0] > 3e-3 and ffa[-1] < 1e-4, ffa
    assert abs(gea[1]) < 5e-4 and abs(gea[1]) < 0.4 * abs(gea[0]), gea
    assert abs((1.0 + ffa[-1]) / (1.0 + gea[1]) - 1.0) < 5e-4
