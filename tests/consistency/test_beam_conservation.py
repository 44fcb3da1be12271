"""Free-floating Cosserat beams: conservation of spatial momentum and energy, and the power
balance with damping (docs/physics.md#reference-values).

The time integration is a small Runge-Kutta-Munthe-Kaas method of order 4 written here on top
of ``softloco.forward_dynamics`` (independent of softloco's integrators): over a step the base
pose is ``g_n exp(Theta^)``, ``dTheta/dt = dexp^-1_{-Theta}(eta_0) = eta_0 + ad_Theta eta_0 / 2
+ ad_Theta^2 eta_0 / 12 + ...`` truncated after the ``ad_Theta^2`` term, which keeps the fourth
order.

No gravity, no external load: the spatial momentum is an exact invariant of the dynamics (its
rate, computed from the accelerations of every body, vanishes to round-off), and the
integrator keeps it, and the energy, up to its truncation error, which falls at fourth order
with the step.
"""

import numpy as np
import pytest
import scipy.linalg

import softloco
from softloco.bodies import Beam, CircularSection, GeometricallyExact, elastic_energy

DURATION = 0.2


def _hat(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _ad(twist):
    """ad of a twist [v; w] (docs/physics.md#conventions): [[w^, v^], [0, w^]]."""
    out = np.zeros((6, 6))
    out[:3, :3] = out[3:, 3:] = _hat(twist[3:])
    out[:3, 3:] = _hat(twist[:3])
    return out


def _exp(theta):
    """SE(3) exponential of a twist [v; w] as a 4x4 matrix."""
    matrix = np.zeros((4, 4))
    matrix[:3, :3] = _hat(theta[3:])
    matrix[:3, 3] = theta[:3]
    g = scipy.linalg.expm(matrix)
    g[3] = (0.0, 0.0, 0.0, 1.0)
    return g


def rk4_step(model, state, dt):
    """One RKMK4 step of the unforced free-floating dynamics."""
    nv = model.nv

    def derivative(y):
        theta, twist, q, dq = y[:6], y[6:12], y[12:12 + nv], y[12 + nv:]
        s = softloco.State(state.base_pose @ _exp(theta), twist, q, dq)
        result = softloco.forward_dynamics(model, s)
        ad = _ad(theta)
        dtheta = twist + 0.5 * ad @ twist + ad @ ad @ twist / 12.0
        return np.concatenate((dtheta, result.base_acceleration, dq, result.joint_acceleration))

    y0 = np.concatenate((np.zeros(6), state.base_twist, state.q, state.dq))
    k1 = derivative(y0)
    k2 = derivative(y0 + 0.5 * dt * k1)
    k3 = derivative(y0 + 0.5 * dt * k2)
    k4 = derivative(y0 + dt * k3)
    y = y0 + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return softloco.State(state.base_pose @ _exp(y[:6]), y[6:12], y[12:12 + nv], y[12 + nv:])


def run(model, state, dt, duration=DURATION):
    states = [state]
    for _ in range(int(round(duration / dt))):
        states.append(rk4_step(model, states[-1], dt))
    return states


def energy(model, state):
    return softloco.invariants(model, state).kinetic_energy + elastic_energy(model, state)


def dissipation(model, state):
    """Power dissipated by the beam's viscous rheology: sum over joints dq^T C dq, W."""
    power = 0.0
    for j in range(1, model.nb):
        s, d = model.v_start[j], model.joint_dof[j]
        dq = state.dq[s:s + d]
        power += dq @ model.joint_damping[s:s + d, :d] @ dq
    return power


def _beam(strains, damping=0.0):
    """l = 1 m, r = 2 cm, rho = 1000 kg/m^3: mu = 1.26 kg/m, EI = 1.26e-2 N m^2; Reissner
    variant with soft EA = GA = 5 N so that its fastest mode stays near 300 rad/s."""
    stiffness = None
    if strains == "reissner":
        stiffness = (5.0, 5.0, 5.0, 0.0126 / 1.3, 0.0126, 0.0126)
    return Beam(1.0, CircularSection(0.02), 1000.0, young_modulus=1e5, shear_modulus=1e5 / 2.6,
                stiffness=stiffness, strains=strains,
                damping=(damping,) * 6)


def free_floating(strains, tip_mass=False, damping=0.0):
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    builder.add_beam("rod", _beam(strains, damping), discretization=GeometricallyExact(segments=8))
    if tip_mass:
        # a small rigid body welded at the tip: the beam gets its tip strain joint
        builder.add_body("tip", "rod", softloco.FixedJoint(),
                         softloco.RigidInertia(0.05, com=(0.01, 0.0, 0.0),
                                               rotational_inertia=np.eye(3) * 1e-5))
    return builder.build()


def initial_state(model, seed):
    """A random pose and twist of the base; random strains and strain rates, moderate for
    stretch and shear (0.05), large for twist and bending (0.5 rad/m, about 30 degrees over l)."""
    rng = np.random.default_rng(seed)
    layout = model.beams["rod"]
    scale = np.where(layout.beam.free_strains, [0.05, 0.05, 0.05, 0.5, 0.5, 0.5], 0.0)
    scale = np.tile(scale[layout.beam.free_strains], len(layout.joint_names))
    assert scale.size == model.nv
    return softloco.State(_exp(rng.normal(size=6)), rng.normal(scale=0.1, size=6),
                          rng.normal(scale=scale), rng.normal(scale=scale))


CASES = {"kirchhoff": ("inextensible-kirchhoff", False), "reissner-tip": ("reissner", True)}


def _world_wrench(pose, wrench):
    """A body-frame wrench [f; m] about the body origin, in world axes about the world origin."""
    R, p = pose[:3, :3], pose[:3, 3]
    f = R @ wrench[:3]
    return np.concatenate((f, R @ wrench[3:] + np.cross(p, f)))


@pytest.mark.parametrize("case", sorted(CASES))
def test_momentum_rate_vanishes(case):
    """d/dt of the total spatial momentum, sum over bodies of Ad*_{g^-1} (M a - ad^T(eta) M eta)
    from the accelerations forward_dynamics returns, is zero to round-off."""
    model = free_floating(*CASES[case])
    for seed in range(3):
        state = initial_state(model, seed)
        result = softloco.forward_dynamics(model, state)
        kinematics = softloco.forward_kinematics(model, state)
        rate, scale = np.zeros(6), 0.0
        for j in range(model.nb):
            M, eta = model.body_inertia[j], kinematics.body_twist[j]
            inertial = M @ result.body_acceleration[j]
            gyroscopic = _ad(eta).T @ (M @ eta)
            rate += _world_wrench(kinematics.body_pose[j], inertial - gyroscopic)
            scale = max(scale, np.abs(_world_wrench(kinematics.body_pose[j], inertial)).max())
        assert np.abs(rate).max() < 1e-11 * scale, (rate, scale)


@pytest.mark.parametrize("case", sorted(CASES))
def test_momentum_and_energy_conserved_at_fourth_order(case):
    model = free_floating(*CASES[case])
    state0 = initial_state(model, 7)
    start = softloco.invariants(model, state0)
    E0 = energy(model, state0)
    assert elastic_energy(model, state0) > 0.1 * E0     # strained as well as moving
    mass = model.total_mass
    steps = np.array([2e-3, 1e-3, 5e-4])
    momentum_errors, energy_errors = [], []
    for dt in steps:
        states = run(model, state0, dt)
        momentum, com, drift = [], [], []
        for n, state in enumerate(states):
            inv = softloco.invariants(model, state)
            momentum.append(np.abs(inv.spatial_momentum - start.spatial_momentum).max())
            # the centre of mass moves uniformly at P / m
            com.append(np.abs(inv.center_of_mass - start.center_of_mass
                              - start.spatial_momentum[:3] / mass * n * dt).max())
            drift.append(abs(inv.kinetic_energy + elastic_energy(model, state) - E0))
        momentum_errors.append(max(momentum) / np.abs(start.spatial_momentum).max())
        energy_errors.append(max(drift) / E0)
        assert max(com) < 1e-6, max(com)
    momentum_errors, energy_errors = np.array(momentum_errors), np.array(energy_errors)
    # measured at dt = 5e-4 (relative): momentum 1.9e-9 (kirchhoff), 9.6e-9 (reissner-tip);
    # energy 2.5e-9, 8.1e-9; orders 4.0 (momentum), 4.4 and 4.9 (energy)
    assert momentum_errors[-1] < 5e-8 and energy_errors[-1] < 5e-8, (momentum_errors,
                                                                    energy_errors)
    momentum_order = np.polyfit(np.log(steps), np.log(momentum_errors), 1)[0]
    energy_order = np.polyfit(np.log(steps), np.log(energy_errors), 1)[0]
    assert momentum_order > 3.5, (momentum_order, momentum_errors)
    assert energy_order > 3.5, (energy_order, energy_errors)


@pytest.mark.parametrize("case", sorted(CASES))
def test_damped_energy_decays_by_the_dissipated_power(case):
    """E(0) - E(T) = int_0^T dq^T C dq dt (trapezoid rule on the RK4 samples)."""
    strains, tip_mass = CASES[case]
    model = free_floating(strains, tip_mass=tip_mass, damping=2e-3)
    state0 = initial_state(model, 11)
    dt = 5e-4
    states = run(model, state0, dt)
    energies = np.array([energy(model, s) for s in states])
    powers = np.array([dissipation(model, s) for s in states])
    dissipated = np.trapezoid(powers, dx=dt)
    drop = energies[0] - energies[-1]
    assert drop > 0.05 * energies[0], (drop, energies[0])    # the damping matters
    # energy never rises (dE/dt = -dq^T C dq <= 0), up to the integrator's error
    assert np.all(np.diff(energies) < 1e-9 * energies[0])
    # measured: 9e-6 (kirchhoff, 26 % of the energy dissipated), -8e-5 (reissner-tip, 36 %)
    assert dissipated / drop - 1.0 == pytest.approx(0.0, abs=1e-3), (dissipated, drop)
