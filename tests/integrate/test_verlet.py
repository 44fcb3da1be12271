"""Position Verlet (``simulate(method="verlet")``) against closed forms: its orders, its
energy behaviour, its stability bound, the base pose on SE(3), resume and samples."""

import numpy as np
import pytest
import scipy.linalg

import softloco
import softloco.integrate.runner
from softloco.integrate import PD, Harmonic
from softloco.scenarios.floating_chain import floating_chain_model
from tests.integrate.systems import symmetric_top, top_state
from tests.integrate.test_conservation import chain_state
from tests.integrate.test_results import CtrlC, Drag

MASS, STIFFNESS, Q0 = 1.0, 4.0, 0.1       # kg, N/m, m: omega = 2 rad/s
OMEGA = np.sqrt(STIFFNESS / MASS)


def fitted_order(errors, steps):
    """Slope of -log(error) against log(steps) (least squares)."""
    return -np.polyfit(np.log(steps), np.log(errors), 1)[0]


def spring_mass(damping=0.0, gravity=(0.0, 0.0, 0.0)):
    """A point-like mass on a prismatic spring (and damper) along x from a clamped base."""
    b = softloco.ModelBuilder(gravity=gravity)
    b.add_base("base", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    b.add_body("mass", "base", softloco.PrismaticJoint((1.0, 0.0, 0.0), stiffness=STIFFNESS,
                                                        damping=damping),
               softloco.RigidInertia(MASS, rotational_inertia=np.eye(3) * 1e-3))
    return b.build()


def released(q0=Q0):
    return softloco.State(np.eye(4), np.zeros(6), np.array([q0]), np.zeros(1))


def damped_exact(t, damping):
    """q, dq of ``m q'' + c q' + k q = 0`` released at rest from Q0 (underdamped)."""
    zeta_omega = damping / (2.0 * MASS)
    omega_d = np.sqrt(OMEGA**2 - zeta_omega**2)
    decay = np.exp(-zeta_omega * t)
    q = Q0 * decay * (np.cos(omega_d * t) + zeta_omega / omega_d * np.sin(omega_d * t))
    dq = -Q0 * decay * OMEGA**2 / omega_d * np.sin(omega_d * t)
    return q, dq


def spring_errors(damping, steps, duration=5.0):
    """Largest errors of q and dq (m, m/s) against the closed form, at samples that fall
    inside steps (the dense output) and at the end, for each number of steps."""
    model = spring_mass(damping)
    times = np.linspace(0.0, duration, 38)      # not multiples of the steps but the ends
    errors = []
    for n in steps:
        trajectory = softloco.simulate(model, released(), duration, method="verlet",
                                       dt=duration / n, fixed_base=True, sample_times=times)
        q, dq = damped_exact(trajectory.time, damping)
        errors.append(max(np.abs(trajectory.q[:, 0] - q).max(),
                          np.abs(trajectory.dq[:, 0] - dq).max() / OMEGA))
    return np.array(errors)


def test_second_order_on_a_conservative_spring():
    """m q'' = -k q: the error (step ends and dense output alike) falls 4 times per halving,
    and is the leapfrog's phase error, ``omega_h = (2 / h) asin(h omega / 2)``: a lag of
    ``omega t (h omega)^2 / 24`` rad after t."""
    steps = np.array([100, 200, 400])
    errors = spring_errors(0.0, steps)
    assert abs(fitted_order(errors, steps) - 2.0) < 0.1, errors
    h = 5.0 / steps[-1]
    assert errors[-1] < 1.2 * Q0 * OMEGA * 5.0 * (h * OMEGA) ** 2 / 24.0, errors


def test_second_order_with_a_velocity_damper():
    """m q'' = -k q - c q': the damping force taken at the predicted midpoint velocity keeps the
    error falling 4 times per halving (PyElastica's kick, at the step's start velocity, would
    halve it)."""
    steps = np.array([200, 400, 800])
    errors = spring_errors(0.4, steps)
    assert abs(fitted_order(errors, steps) - 2.0) < 0.15, errors


def test_second_order_with_a_pid_state():
    """A PID (its integral z a controller state, kicked and predicted with the velocities) on
    the spring: q'' = -(k + kp) q - kd q' - ki z, z' = q, against the exact solution of the
    linear system: order 2."""
    kp, kd, ki, duration = 2.0, 0.3, 1.5, 5.0
    A = np.array([[0.0, 1.0, 0.0], [-(STIFFNESS + kp) / MASS, -kd / MASS, -ki / MASS],
                  [1.0, 0.0, 0.0]])
    exact = scipy.linalg.expm(A * duration) @ np.array([Q0, 0.0, 0.0])
    steps = np.array([100, 200, 400])
    errors = []
    for n in steps:
        trajectory = softloco.simulate(spring_mass(), released(), duration, method="verlet",
                                       dt=duration / n, fixed_base=True, samples=2,
                                       torques={"mass": PD(kp, kd, ki=ki)})
        errors.append(max(abs(trajectory.q[-1, 0] - exact[0]),
                          abs(trajectory.dq[-1, 0] - exact[1]) / OMEGA))
    assert abs(fitted_order(np.array(errors), steps) - 2.0) < 0.15, errors


def pendulum():
    """A rigid pendulum: 1 kg at 0.5 m from a revolute joint about z, gravity along -y."""
    b = softloco.ModelBuilder(gravity=(0.0, -9.81, 0.0))
    b.add_base("base", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    b.add_body("bob", "base", softloco.RevoluteJoint((0.0, 0.0, 1.0)),
               softloco.RigidInertia(1.0, com=(0.5, 0.0, 0.0), rotational_inertia=np.eye(3) * 1e-4))
    return b.build()


def test_energy_bounded_on_a_pendulum_over_many_periods():
    """A pendulum released 0.5 rad above the horizontal (119 degrees from the bottom:
    nonlinear), 300 periods at 40 steps per period: the energy error oscillates in the same
    band over the last 20 periods as over the first 20 (symplectic: no drift), below 1 % of the
    swing's energy; RK4 at the same evaluations per period drifts."""
    model = pendulum()
    period, periods = 1.77, 300            # about the period at this amplitude, s
    state = softloco.State(np.eye(4), np.zeros(6), np.array([0.5]), np.zeros(1))
    swing = 9.81 * 0.5 * (1.0 - np.cos(np.pi / 2.0 + 0.5))       # J

    def energy_error(method, steps_per_period):
        trajectory = softloco.simulate(model, state, periods * period, method=method,
                                       dt=period / steps_per_period, fixed_base=True,
                                       samples=periods * 20 + 1)
        energy = trajectory.kinetic_energy + trajectory.potential_energy
        return np.abs(energy - energy[0])

    window = 20 * 20                       # 20 periods of samples
    verlet = energy_error("verlet", 40)
    assert abs(verlet[-window:].mean() / verlet[1:window].mean() - 1.0) < 0.02
    assert verlet.max() < 1e-2 * swing
    rk4 = energy_error("rk4", 10)
    assert rk4[-window:].mean() > 3.0 * rk4[1:window].mean()


@pytest.mark.parametrize("fraction, stable", [(0.95, True), (1.05, False)])
def test_stability_bound_of_an_undamped_mode(fraction, stable):
    """The undamped spring is stable at h = 0.95 * 2 / omega and diverges at 1.05 * 2 / omega,
    the run stopping with softloco's divergence error."""
    h = fraction * 2.0 / OMEGA
    run = lambda: softloco.simulate(spring_mass(), released(), 300 * h, method="verlet",  # noqa: E731
                                    dt=h, fixed_base=True, samples=301)
    if stable:
        trajectory = run()
        # leapfrog's bounded amplitude: Q0 / sqrt(1 - (h omega / 2)^2) = 3.2 Q0 here
        assert np.abs(trajectory.q).max() < Q0 / np.sqrt(1.0 - fraction**2) * 1.001
    else:
        with pytest.raises(softloco.DivergenceError):
            run()


@pytest.mark.parametrize("fraction, stable", [(0.95, True), (1.05, False)])
def test_stability_bound_of_a_damper(fraction, stable):
    """A mass on a damper alone (rate c = C / m): the predicted kick's characteristic roots
    ``r^2 + (3 x / 2 - 1) r - x / 2 = 0``, x = h c, reach -1 at x = 1: stable at h = 0.95 / c,
    diverging at 1.05 / c."""
    rate = 0.5
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("base", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    b.add_body("mass", "base", softloco.PrismaticJoint((1.0, 0.0, 0.0), damping=rate * MASS),
               softloco.RigidInertia(MASS, rotational_inertia=np.eye(3) * 1e-3))
    h = fraction / rate
    state = softloco.State(np.eye(4), np.zeros(6), np.zeros(1), np.ones(1))
    run = lambda: softloco.simulate(b.build(), state, 400 * h, method="verlet", dt=h,  # noqa: E731
                                    fixed_base=True, samples=401)
    if stable:
        assert np.abs(run().dq[-1]).max() < 1e-3
    else:
        with pytest.raises(softloco.DivergenceError):
            run()


def test_the_energy_limit_stops_a_run_at_its_fourth_step():
    """The energy limit (below the spring's energy from the start) is checked every fourth
    step: the run stops there, with the energy named, whatever the chunks."""
    energy = 0.5 * STIFFNESS * Q0**2
    with pytest.raises(softloco.DivergenceError, match="energy") as info:
        softloco.simulate(spring_mass(), released(), 1.0, method="verlet", dt=2.0**-7,
                          fixed_base=True, max_energy=0.5 * energy)
    assert info.value.quantity == "energy" and info.value.time == 4 * 2.0**-7


def top_run(dt, duration=20.0):
    return softloco.simulate(symmetric_top(), top_state(), duration, method="verlet", dt=dt,
                             samples=401)


def test_free_body_stays_on_se3_and_keeps_its_momentum():
    """A tumbling free top: over 2e4 steps R^T R = I to 1e-14 at every sample; over 2 s its
    world spatial momentum (an invariant) drifts at second order in the step (the gyroscopic
    terms, which depend on the velocity, at the predicted midpoint velocity), 4 times less
    per halving."""
    R = top_run(1e-3).base_pose[:, :3, :3]
    assert np.abs(np.einsum("kji,kjl->kil", R, R) - np.eye(3)).max() < 1e-14
    drift = []
    for dt in (1e-3, 5e-4):
        momentum = top_run(dt, duration=2.0).spatial_momentum
        drift.append(np.abs(momentum - momentum[0]).max() / np.abs(momentum[0]).max())
    assert 3.6 < drift[0] / drift[1] < 4.4, drift
    assert drift[1] < 1e-4, drift


def chain_run(**options):
    model = floating_chain_model()
    return softloco.simulate(model, chain_state(model), 1.0, method="verlet", dt=2e-3,
                             samples=51, motions={"left0": Harmonic(0.2, 2.0, ramp=0.5)},
                             **options)


def test_resume_is_the_uninterrupted_run(tmp_path, monkeypatch):
    """A Ctrl-C at t = 0.4 s, then a resume from the checkpoint: exactly (bit for bit) the
    uninterrupted run, imposed motion and a Python load included."""
    reference = chain_run(loads=(Drag(),))
    monkeypatch.setattr(softloco.integrate.runner, "CHUNK_SECONDS", 1e-6)
    path = tmp_path / "run.h5"
    partial = chain_run(loads=(CtrlC(0.4),), output=path)
    assert partial.status == "interrupted" and 0 < len(partial) < len(reference)
    resumed = chain_run(loads=(CtrlC(2.0),), output=path, resume=True)
    assert resumed.status == "completed"
    for name in ("q", "dq", "base_pose", "base_twist", "joint_torque", "spatial_momentum"):
        assert np.array_equal(getattr(resumed, name), getattr(reference, name)), name
    assert resumed.statistics.steps == reference.statistics.steps == 500
    assert resumed.statistics.rhs_evaluations == reference.statistics.rhs_evaluations


def test_samples_at_step_ends_are_the_steps_values():
    """Steps of 2^-7 s (their ends exact in binary): sampling every step end, or a few step
    ends among times inside steps, gives the same values there bit for bit, and one
    evaluation per step (plus the start's)."""
    model = spring_mass(damping=0.1)
    h = 2.0**-7
    every = softloco.simulate(model, released(), 128 * h, method="verlet", dt=h,
                              fixed_base=True, sample_times=np.arange(129) * h)
    mixed_times = np.sort(np.concatenate((np.arange(0, 129, 16) * h, (np.arange(8) + 0.3) * h)))
    mixed = softloco.simulate(model, released(), 128 * h, method="verlet", dt=h,
                              fixed_base=True, sample_times=mixed_times)
    at_ends = np.isin(mixed.time, every.time)
    assert at_ends.sum() == 9
    for name in ("q", "dq", "ddq"):
        assert np.array_equal(getattr(mixed, name)[at_ends], getattr(every, name)[::16]), name
    assert every.statistics.rhs_evaluations == 128 + 1


def test_bad_input_names_the_field():
    """Position Verlet takes a fixed step: without dt, or with a step that is not positive,
    the error names ``dt``; an unknown method lists the methods, verlet among them."""
    model = spring_mass()
    with pytest.raises(softloco.StateError, match="dt.*'verlet'"):
        softloco.simulate(model, released(), 1.0, method="verlet", fixed_base=True)
    with pytest.raises(softloco.StateError, match="dt"):
        softloco.simulate(model, released(), 1.0, method="verlet", dt=-1e-3, fixed_base=True)
    with pytest.raises(softloco.StateError, match="verlet"):
        softloco.simulate(model, released(), 1.0, method="leapfrog", dt=1e-3, fixed_base=True)
