"""The mixed algorithm against itself at its two extremes, and against mechanics' invariants.

These checks hold for any tree, including exponential (multi-DoF, pre-offset) joints that no
peer library offers: round trips between forward, inverse and mixed dynamics; conservation of
spatial momentum; the power balance; body accelerations against finite differences of the
kinematics.
"""

import numpy as np
import pytest

import softloco
from softloco.spatial.lie import Ad_inv, coad, exp_se3

from .trees import random_state, random_tree

SEEDS = range(12)


def _relative(a, b):
    return np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-300)


@pytest.mark.parametrize("seed", SEEDS)
def test_inverse_of_forward_returns_torques(seed):
    rng = np.random.default_rng(seed)
    model = random_tree(rng, int(rng.integers(1, 25)))
    state = random_state(rng, model)
    tau = rng.normal(size=model.nv)
    wrench = rng.normal(size=(model.nb, 6))
    forward = softloco.forward_dynamics(model, state, joint_torque=tau, external_wrench=wrench)
    inverse = softloco.inverse_dynamics(
        model, state, joint_acceleration=forward.joint_acceleration, external_wrench=wrench
    )
    assert _relative(inverse.joint_torque, tau) < 1e-10
    assert _relative(inverse.base_acceleration, forward.base_acceleration) < 1e-10
    assert _relative(inverse.body_wrench, forward.body_wrench) < 1e-10


def _joint_mask(model, rng):
    mask = np.zeros(model.nv, dtype=bool)
    for j in range(1, model.nb):
        s, d = model.v_start[j], model.joint_dof[j]
        mask[s:s + d] = rng.random() < 0.5
    return mask


@pytest.mark.parametrize("seed", SEEDS)
def test_mixed_agrees_with_forward_and_inverse(seed):
    rng = np.random.default_rng(100 + seed)
    model = random_tree(rng, int(rng.integers(2, 25)))
    state = random_state(rng, model)
    tau = rng.normal(size=model.nv)
    forward = softloco.forward_dynamics(model, state, joint_torque=tau)
    mask = _joint_mask(model, rng)
    # imposed accelerations from the forward run, imposed torques elsewhere: same motion; the
    # entries a joint's mode does not read are filled with noise
    mixed = softloco.mixed_dynamics(
        model, state, imposed=mask,
        joint_acceleration=np.where(mask, forward.joint_acceleration, rng.normal(size=model.nv)),
        joint_torque=np.where(mask, rng.normal(size=model.nv), tau),
    )
    assert _relative(mixed.joint_acceleration, forward.joint_acceleration) < 1e-10
    assert _relative(mixed.joint_torque, tau) < 1e-10
    assert _relative(mixed.base_acceleration, forward.base_acceleration) < 1e-10


def _momentum_rate_and_power(model, state, result):
    """dh/dt (world) and dT/dt from the body-frame Newton-Euler terms of each body."""
    kin = softloco.forward_kinematics(model, state)
    rate = np.zeros(6)
    power = 0.0
    for j in range(model.nb):
        M = model.body_inertia[j]
        eta, eta_dot = kin.body_twist[j], result.body_acceleration[j]
        body_rate = M @ eta_dot - coad(eta) @ (M @ eta)
        rate += Ad_inv(kin.body_pose[j]).T @ body_rate
        power += eta @ M @ eta_dot
    return rate, power


@pytest.mark.parametrize("seed", SEEDS)
def test_free_floating_momentum_rate_is_zero_and_power_balances(seed):
    rng = np.random.default_rng(200 + seed)
    model = random_tree(rng, int(rng.integers(1, 20)), gravity=(0.0, 0.0, 0.0))
    state = random_state(rng, model)
    tau = rng.normal(size=model.nv)
    result = softloco.forward_dynamics(model, state, joint_torque=tau)
    rate, power = _momentum_rate_and_power(model, state, result)
    scale = max(np.abs(model.body_inertia).max() * np.abs(result.body_acceleration).max(), 1.0)
    assert np.abs(rate).max() < 1e-11 * scale
    # internal torques do work only through the joint velocities: sum tau dq = dT/dt
    assert power == pytest.approx(tau @ state.dq, rel=1e-10, abs=1e-12 * scale)


@pytest.mark.parametrize("seed", SEEDS)
def test_power_balance_with_gravity(seed):
    rng = np.random.default_rng(300 + seed)
    model = random_tree(rng, int(rng.integers(1, 20)))
    state = random_state(rng, model)
    tau = rng.normal(size=model.nv)
    result = softloco.forward_dynamics(model, state, joint_torque=tau)
    _, power = _momentum_rate_and_power(model, state, result)
    kin = softloco.forward_kinematics(model, state)
    gravity_power = 0.0
    for j in range(model.nb):
        R, v, w = kin.body_pose[j][:3, :3], kin.body_twist[j][:3], kin.body_twist[j][3:]
        com_velocity = R @ (v + np.cross(w, model.body_com[j]))
        gravity_power += model.body_mass[j] * model.gravity @ com_velocity
    assert power == pytest.approx(tau @ state.dq + gravity_power, rel=1e-10)


@pytest.mark.parametrize("seed", SEEDS)
def test_body_accelerations_match_finite_differences(seed):
    """Along the motion the dynamics predicts, the body twists change at the computed rate."""
    rng = np.random.default_rng(400 + seed)
    model = random_tree(rng, int(rng.integers(1, 15)))
    state = random_state(rng, model)
    result = softloco.forward_dynamics(model, state, joint_torque=rng.normal(size=model.nv))

    def advanced(t):
        return softloco.State(
            state.base_pose @ exp_se3(t * state.base_twist + 0.5 * t**2 * result.base_acceleration),
            state.base_twist + t * result.base_acceleration,
            state.q + t * state.dq + 0.5 * t**2 * result.joint_acceleration,
            state.dq + t * result.joint_acceleration,
        )

    eps = 1e-5
    plus = softloco.forward_kinematics(model, advanced(eps)).body_twist
    minus = softloco.forward_kinematics(model, advanced(-eps)).body_twist
    numerical = (plus - minus) / (2 * eps)
    assert _relative(numerical, result.body_acceleration) < 1e-7


def test_added_inertia_equals_moving_the_load_to_the_left():
    """A load -A eta_dot given as added inertia matches the same load applied as a wrench
    computed from the resulting accelerations (the fixed point the added-inertia path solves)."""
    rng = np.random.default_rng(7)
    model = random_tree(rng, 8)
    state = random_state(rng, model)
    added = np.zeros((model.nb, 6, 6))
    for j in range(model.nb):
        a = rng.normal(size=(6, 6))
        added[j] = 0.1 * a @ a.T
    tau = rng.normal(size=model.nv)
    result = softloco.forward_dynamics(model, state, joint_torque=tau, added_inertia=added)
    load = -np.einsum("jab,jb->ja", added, result.body_acceleration)
    check = softloco.forward_dynamics(model, state, joint_torque=tau, external_wrench=load)
    assert _relative(check.joint_acceleration, result.joint_acceleration) < 1e-9
    assert _relative(check.base_acceleration, result.base_acceleration) < 1e-9


@pytest.mark.parametrize("seed", SEEDS[:6])
def test_passive_spring_damper_is_a_state_dependent_torque(seed):
    """A joint's passive spring-damper acts exactly as the torque -K q - C dq would."""
    rng = np.random.default_rng(500 + seed)
    plain = random_tree(rng, 10, kinds=("revolute", "prismatic", "exponential"))
    b = softloco.ModelBuilder(gravity=plain.gravity)
    stiffness, damping = {}, {}
    for j, body in enumerate(plain.descriptions):
        if j == 0:
            b.add_base(body.name, body.inertia)
            continue
        d = body.joint.dof
        a, c = rng.normal(size=(d, d)), rng.normal(size=(d, d))
        stiffness[j], damping[j] = a @ a.T, c @ c.T
        joint = softloco.Joint(body.joint.kind, body.joint.basis, body.joint.offset,
                               stiffness=stiffness[j], damping=damping[j])
        b.add_body(body.name, body.parent, joint, body.inertia, body.placement)
    sprung = b.build()
    state = random_state(rng, plain)
    tau = rng.normal(size=plain.nv)
    passive = np.zeros(plain.nv)
    for j in range(1, plain.nb):
        sl = slice(plain.v_start[j], plain.v_start[j] + plain.joint_dof[j])
        passive[sl] = -stiffness[j] @ state.q[sl] - damping[j] @ state.dq[sl]
    with_spring = softloco.forward_dynamics(sprung, state, joint_torque=tau)
    as_torque = softloco.forward_dynamics(plain, state, joint_torque=tau + passive)
    assert _relative(with_spring.joint_acceleration, as_torque.joint_acceleration) < 1e-12
    # imposed motion: the actuator supplies what the spring-damper does not
    inverse = softloco.inverse_dynamics(sprung, state,
                                        joint_acceleration=with_spring.joint_acceleration)
    assert _relative(inverse.joint_torque, tau) < 1e-10


@pytest.mark.parametrize("seed", SEEDS[:6])
def test_imposed_base_acceleration_is_consistent_with_free_floating(seed):
    """Imposing the base acceleration the free-floating run produced needs no driving wrench,
    and imposing another one needs the wrench that, applied to the free base, produces it."""
    rng = np.random.default_rng(600 + seed)
    model = random_tree(rng, int(rng.integers(1, 15)))
    state = random_state(rng, model)
    tau = rng.normal(size=model.nv)
    free = softloco.forward_dynamics(model, state, joint_torque=tau)
    clamped = softloco.forward_dynamics(model, state, joint_torque=tau,
                                        base_acceleration=free.base_acceleration)
    assert np.abs(clamped.body_wrench[0]).max() < 1e-9 * np.abs(free.body_wrench).max()
    assert _relative(clamped.joint_acceleration, free.joint_acceleration) < 1e-10
    imposed = rng.normal(size=6)
    driven = softloco.forward_dynamics(model, state, joint_torque=tau, base_acceleration=imposed)
    wrench = np.zeros((model.nb, 6))
    wrench[0] = driven.body_wrench[0]
    pushed = softloco.forward_dynamics(model, state, joint_torque=tau, external_wrench=wrench)
    assert _relative(pushed.base_acceleration, imposed) < 1e-10
    assert _relative(pushed.joint_acceleration, driven.joint_acceleration) < 1e-10


@pytest.mark.parametrize("seed", SEEDS[:4])
def test_dynamics_does_not_depend_on_the_distance_to_the_world_origin(seed):
    """Uniform gravity and body-frame loads make the dynamics translation invariant; far from
    the origin the results must not lose digits (a world-origin formulation loses ~|p|^2)."""
    rng = np.random.default_rng(700 + seed)
    model = random_tree(rng, 12)
    state = random_state(rng, model)
    tau = rng.normal(size=model.nv)
    wrench = rng.normal(size=(model.nb, 6))
    near = softloco.forward_dynamics(model, state, joint_torque=tau, external_wrench=wrench)
    far_pose = state.base_pose.copy()
    far_pose[:3, 3] += (1000.0, -2000.0, 500.0)
    far_state = softloco.State(far_pose, state.base_twist, state.q, state.dq)
    far = softloco.forward_dynamics(model, far_state, joint_torque=tau, external_wrench=wrench)
    assert _relative(far.joint_acceleration, near.joint_acceleration) < 1e-12
    assert _relative(far.base_acceleration, near.base_acceleration) < 1e-12
    assert _relative(far.body_wrench, near.body_wrench) < 1e-12
    assert np.abs(far.body_pose[:, :3, 3] - near.body_pose[:, :3, 3]
                  - np.array([1000.0, -2000.0, 500.0])).max() < 1e-9
