"""Divergence stops with a named quantity and keeps the trajectory; joint laws and loads."""

import numpy as np
import pytest

import softloco
from softloco.integrate import (
    PD,
    Damper,
    DivergenceError,
    Harmonic,
    Spring,
    Tabulated,
    UserMotion,
    UserTorque,
)
from softloco.integrate.laws import _harmonic, _smoothstep

J = 0.01   # rotational inertia of the pendulum's link about its joint, kg m^2


def pendulum(stiffness=0.0):
    """One link on a revolute joint about z at its centre of mass, clamped base, no gravity."""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("base", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    b.add_body("link", "base", softloco.RevoluteJoint((0, 0, 1), stiffness=stiffness),
               softloco.RigidInertia(1.0, rotational_inertia=np.diag([0.02, 0.02, J])))
    return b.build()


def released(q0=0.1, dq0=0.0):
    return softloco.State(np.eye(4), np.zeros(6), np.array([q0]), np.array([dq0]))


def test_unstable_setup_stops_with_the_energy_named_and_keeps_the_trajectory():
    """Negative damping (a destabilising controller) makes the energy grow like e^(c t / J):
    the run stops at the documented limit, the message names the time and the energy, and the
    samples computed before are kept."""
    model = pendulum(stiffness=1.0)
    with pytest.raises(DivergenceError) as info:
        softloco.simulate(model, released(), 10.0, torques={"link": Damper(-0.1)},
                          max_energy=1.0, samples=1001)
    error = info.value
    assert error.quantity == "energy" and "max_energy = 1 J" in str(error)
    assert f"t = {error.time:.9g} s" in str(error)
    # E(t) = E0 exp(0.1 t / J) with E0 = 0.005 J reaches 1 J at t = ln(200) J / 0.1 = 0.53 s
    assert abs(error.time - np.log(200.0) * J / 0.1) < 0.02
    kept = error.trajectory
    assert kept.status == "diverged" and 0 < len(kept) and kept.time[-1] <= error.time
    energy = kept.kinetic_energy + kept.elastic_energy
    growth = np.polyfit(kept.time, np.log(energy), 1)[0]
    assert abs(growth - 0.1 / J) < 0.05 * 0.1 / J   # dE/dt = (c / J) E on average


def test_too_large_fixed_step_stops_as_non_finite_or_energy():
    """RK4 far beyond its stability limit (omega dt = 30) blows up; the run says so."""
    model = pendulum(stiffness=9.0)   # omega = 30 rad/s
    with pytest.raises(DivergenceError) as info:
        softloco.simulate(model, released(), 100.0, method="rk4", dt=1.0, samples=11)
    assert info.value.quantity in ("energy", "strain", "non-finite state")
    assert len(info.value.trajectory) >= 1


def test_harmonic_ramp_starts_at_rest_and_matches_its_derivatives():
    """s(0) = s'(0) = s''(0) = 0, s(T) = 1; r_dot and r_ddot are the derivatives of r."""
    assert _smoothstep(0.0, 0.04) == (0.0, 0.0, 0.0) and _smoothstep(0.04, 0.04)[0] == 1.0
    param = np.array([0.8, 2 * np.pi * 25.0, 0.3, 0.1, 0.04])
    for t in (0.005, 0.021, 0.05):
        r, v, a = _harmonic(param, t)
        d = 1e-6
        assert abs(v - (_harmonic(param, t + d)[0] - _harmonic(param, t - d)[0]) / (2 * d)) < 1e-5
        assert abs(a - (_harmonic(param, t + d)[1] - _harmonic(param, t - d)[1]) / (2 * d)) < 1e-3
    # ramping the position leaves no mean offset after the ramp (unlike a ramped acceleration)
    times = np.linspace(0.04, 0.08, 4001)
    mean = np.mean([_harmonic(param, t)[0] for t in times])
    assert abs(mean - 0.1) < 1e-3


def test_imposed_motions_follow_their_laws_exactly():
    """Harmonic, tabulated and Python laws on imposed joints: q, dq, ddq at the samples are the
    laws' values; the torque needed to impose r is J r_ddot (free joint about its centre)."""
    times = np.linspace(0.0, 1.0, 11)
    for law, exact in ((Harmonic(0.3, 1.5, ramp=0.2), None),
                       (Tabulated(times, times**3, bc_type="not-a-knot"), lambda t: t**3),
                       (UserMotion(lambda t: (np.sin(t), np.cos(t), -np.sin(t))), np.sin)):
        trajectory = softloco.simulate(pendulum(), released(0.0), 1.0, motions={"link": law},
                                       fixed_base=True, samples=21)
        if exact is not None:
            assert np.allclose(trajectory.q[:, 0], exact(trajectory.time), atol=1e-12)
        assert np.allclose(trajectory.joint_torque[:, 0], J * trajectory.ddq[:, 0], atol=1e-12)


def test_torque_laws_spring_pd_and_python_give_the_analytic_oscillator():
    """J q'' = -k (q - r) - c q': Spring + Damper, PD and a Python law agree with the closed
    form of the damped oscillator (and with the joint's own passive spring)."""
    k, c, r = 4.0, 0.02, 0.05
    omega0, zeta = np.sqrt(k / J), c / (2 * np.sqrt(k * J))
    omega_d = omega0 * np.sqrt(1 - zeta**2)
    def exact(t):
        return r + (0.1 - r) * np.exp(-zeta * omega0 * t) * (
            np.cos(omega_d * t) + zeta * omega0 / omega_d * np.sin(omega_d * t))
    laws = [[Spring(k, rest=r), Damper(c)], PD(k, c, target=r),
            UserTorque(lambda t, q, dq, g, eta: -k * (q[0] - r) - c * dq[0])]
    for law in laws:
        trajectory = softloco.simulate(pendulum(), released(), 1.0, torques={"link": law},
                                       fixed_base=True, rtol=1e-10, atol=1e-12, samples=51)
        assert np.abs(trajectory.q[:, 0] - exact(trajectory.time)).max() < 1e-8


def _free_body():
    """A free rigid body of 1 kg (frame at its centre of mass), no gravity, tumbling."""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("body", softloco.RigidInertia(1.0, rotational_inertia=np.diag([1.0, 2.0, 3.0])))
    state = softloco.State(np.eye(4), np.array([0, 0, 0, 0.5, 0.2, -0.3]), np.zeros(0),
                           np.zeros(0))
    return b.build(), state


class _WorldPush:
    """A constant world-frame force on body 0; at its first call, runs ``nested`` (a
    function) first: a simulation inside a load, as a user's load may do."""

    def __init__(self, force, nested=None):
        self.force, self.nested, self.inner = np.asarray(force, dtype=float), nested, None

    def wrenches(self, t, model, poses, body_twists, q, dq):
        if self.nested is not None and self.inner is None:
            self.inner = self.nested()
        wrench = np.zeros((model.nb, 6))
        wrench[0, :3] = poses[0, :3, :3].T @ self.force   # body frame
        return wrench, None


def test_a_load_pushes_a_free_body_as_newton_says():
    """A constant world-frame force F on a free body (frame at its centre of mass):
    p(t) = F t^2 / (2 m); the load's report is recorded at every sample."""
    force, mass = np.array([0.3, -0.1, 0.2]), 1.0

    class Push(_WorldPush):
        def report(self, t, model, poses, body_twists, q, dq):
            return {"push": force.copy()}

    model, state = _free_body()
    trajectory = softloco.simulate(model, state, 2.0, loads=[Push(force)], rtol=1e-10,
                                   atol=1e-12, samples=11)
    expected = np.outer(trajectory.time**2 / (2 * mass), force)
    assert np.abs(trajectory.base_pose[:, :3, 3] - expected).max() < 1e-8
    assert trajectory.load_reports["push"].shape == (11, 3)


def test_a_run_inside_a_python_load_leaves_the_outer_run_its_own_loads():
    """A Python load that runs a simulation of its own (with another Python load) at its first
    call: after it, the outer run still calls its own load (each run's calls into Python go to
    its own inputs); both follow p(t) = F t^2 / (2 m) with their own forces."""
    model, state = _free_body()
    inner_force, outer_force = np.array([-0.4, 0.0, 0.1]), np.array([0.3, -0.1, 0.2])

    def nested():
        return softloco.simulate(model, state, 1.0, loads=[_WorldPush(inner_force)],
                                 rtol=1e-10, atol=1e-12, samples=5)

    outer_load = _WorldPush(outer_force, nested)
    outer = softloco.simulate(model, state, 2.0, loads=[outer_load], rtol=1e-10, atol=1e-12,
                              samples=11)
    for trajectory, force in ((outer, outer_force), (outer_load.inner, inner_force)):
        expected = np.outer(trajectory.time**2 / 2.0, force)
        assert np.abs(trajectory.base_pose[:, :3, 3] - expected).max() < 1e-8


@pytest.mark.parametrize("call, fragment", [
    (lambda m: softloco.simulate(m, released(), -1.0), "duration"),
    (lambda m: softloco.simulate(m, released(), 1.0, method="ode45"), "method"),
    (lambda m: softloco.simulate(m, released(), 1.0, method="rk4"), "dt"),
    (lambda m: softloco.simulate(m, released(), 1.0, rtol=0.0), "rtol"),
    (lambda m: softloco.simulate(m, released(), 1.0, atol=np.ones(3)), "atol"),
    (lambda m: softloco.simulate(m, released(), 1.0, sample_times=[0.5, 0.2]), "sample_times"),
    (lambda m: softloco.simulate(m, released(), 1.0, motions={"nope": Harmonic(1, 1)}), "nope"),
    (lambda m: softloco.simulate(m, released(), 1.0, motions={"link": 3.0}), "motions"),
    (lambda m: softloco.simulate(m, released(), 1.0, motions={"link": Harmonic(1, 1)},
                                 torques={"link": 1.0}), "imposed"),
    (lambda m: softloco.simulate(m, released(), 1.0, loads=[object()]), "loads"),
    (lambda m: softloco.simulate(m, released(), 1.0, checkpoint_every=1.0), "checkpoint_every"),
    (lambda m: Harmonic(1.0, 2.0, ramp=-1.0), "ramp"),
    (lambda m: Tabulated([0.0, 0.0], [1.0, 2.0]), "times"),
])
def test_bad_input_names_the_field(call, fragment):
    with pytest.raises(softloco.SoftlocoError) as info:
        call(pendulum())
    assert fragment in str(info.value)


def _curved_beam(curvature):
    """A clamped planar 20-segment beam (l = 0.5 m) released with uniform curvature (1/m)."""
    from softloco.bodies import Beam, CircularSection, GeometricallyExact

    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("clamp", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    b.add_beam("rod", Beam(0.5, CircularSection(0.01), density=1000.0, young_modulus=1e6,
                           shear_modulus=4e5, strains="planar-bending"),
               parent="clamp", discretization=GeometricallyExact(segments=20))
    model = b.build()
    return model, softloco.State(np.eye(4), np.zeros(6), np.full(model.nq, curvature),
                                 np.zeros(model.nv))


def test_strain_limit_is_the_rotation_over_a_node_not_the_curvature():
    """Beam strain joints hold strains (1/m): a curvature of 10 1/m (above 2 pi, a circle of
    radius 0.1 m) is a rotation of 0.125-0.25 rad over each node and must not count as a
    divergence; a limit of 0.1 rad over a node stops the run, naming the joint and node length."""
    model, state = _curved_beam(10.0)
    softloco.simulate(model, state, 0.002, fixed_base=True, samples=3)
    with pytest.raises(DivergenceError) as info:
        softloco.simulate(model, state, 0.002, fixed_base=True, samples=3, max_strain=0.1)
    assert info.value.quantity == "strain" and "node length" in str(info.value)
