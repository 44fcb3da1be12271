"""Inverse dynamics with nothing free (the base acceleration and every joint's imposed): the
recursive Newton-Euler path, against Pinocchio's ``rnea`` and against softloco's mixed path.

With every acceleration imposed, softloco skips the articulated inertias and runs two passes of
wrenches (``softloco.dynamics.kernels.inverse_pass``). References, independent of that code:

* ``pin.rnea(q, v, a, fext)`` (joint frames, Featherstone's recursion): the wrench that drives
  the base (``data.f`` of the free flyer, ``rnea``'s first six entries), the joint torques and
  the wrench each joint transmits (``data.f[i]``), on random chains and branching trees of
  revolute, prismatic and spherical joints with welded bodies and external wrenches;
* softloco's mixed path (articulated inertias): the free-floating inverse dynamics gives a base
  acceleration; imposing it must give the same torques and wrenches and a zero base wrench,
  with added inertias and passive spring-dampers on 3-DoF joints, which Pinocchio lacks;
* the forward dynamics (the free three-DoF step of the articulated recursion) and this path
  are inverse of each other.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

sys.path.insert(0, str(Path(__file__).resolve().parent))

import random_trees as rt  # noqa: E402

import softloco  # noqa: E402

TOL = 1e-12
KINDS = ("revolute", "prismatic", "spherical")
# (seed, bodies beyond the base, topology)
TREES = [(61, 3, "chain"), (62, 12, "branching"), (63, 25, "chain"), (64, 40, "branching"),
         (65, 60, "chain")]


def _draw(seed, n, topology):
    pair, rng = rt.random_pair(seed, n, topology, kinds=KINDS)
    return pair, rng, rt.random_state(pair, rng)


def _scale(values):
    """The largest magnitude among the compared wrenches and torques (the scale of errors)."""
    return max(np.abs(np.asarray(v)).max() for v in values)


@pytest.mark.parametrize(("seed", "n", "topology"), TREES)
def test_imposed_base_inverse_dynamics_matches_rnea(seed, n, topology):
    pair, rng, state = _draw(seed, n, topology)
    base_acceleration = rng.normal(size=6)
    ddq = rng.normal(size=pair.model.nv)
    wrench = rng.normal(size=(pair.nb, 6))
    result = softloco.inverse_dynamics(pair.model, state, joint_acceleration=ddq,
                                       base_acceleration=base_acceleration,
                                       external_wrench=wrench)
    ps = rt.to_pin_state(pair, state)
    a_pin = rt.to_pin_acceleration(pair, state, base_acceleration, ddq)
    tau_pin = pin.rnea(pair.pin_model, pair.pin_data, ps.q, ps.v, a_pin,
                       rt.to_pin_fext(pair, wrench)).copy()
    forces = [pair.pin_data.f[int(pair.body_joint[j])].vector.copy()
              for j in pair.moving_bodies()]
    scale = _scale([tau_pin, *forces])
    np.testing.assert_array_equal(result.joint_acceleration, ddq)
    np.testing.assert_array_equal(result.base_acceleration, base_acceleration)
    assert np.abs(result.body_wrench[0] - tau_pin[:6]).max() < TOL * scale
    torque = rt.from_pin_torque(pair, state, tau_pin)
    assert np.abs(result.joint_torque - torque).max() < TOL * scale
    for j, force in zip(pair.moving_bodies(), forces, strict=True):
        assert np.abs(result.body_wrench[j] - force).max() < TOL * scale, j


def _passive_model(rng, n):
    """A branching tree of ball joints (with passive K and C), revolute joints and a welded
    body, for checks Pinocchio cannot make."""
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, -9.81))
    builder.add_base("b0", rt.random_inertia(rng))
    ball = np.vstack([np.zeros((3, 3)), np.eye(3)])
    for k in range(1, n + 1):
        parent = f"b{int(rng.integers(0, k))}"
        if k % 3 == 1:
            stiffness = rng.normal(size=(3, 3))
            joint = softloco.ExponentialJoint(ball, stiffness=stiffness @ stiffness.T,
                                              damping=np.diag(rng.uniform(0.1, 1.0, size=3)))
        elif k % 3 == 2:
            joint = softloco.RevoluteJoint(rt.random_unit(rng), stiffness=2.0, damping=0.3)
        else:
            joint = softloco.FixedJoint() if k == 3 else softloco.RevoluteJoint(rt.random_unit(rng))
        builder.add_body(f"b{k}", parent, joint, rt.random_inertia(rng),
                         placement=rt.random_transform(rng))
    return builder.build()


def _added_inertia(rng, nb):
    blocks = rng.normal(size=(nb, 6, 6))
    return 0.1 * np.einsum("jab,jcb->jac", blocks, blocks)


@pytest.mark.parametrize("seed", [71, 72, 73])
def test_rnea_path_equals_mixed_path(seed):
    """The free-floating inverse dynamics (mixed path) gives the base acceleration; imposed, the
    RNEA path must give the same torques and joint wrenches and a zero base wrench."""
    rng = np.random.default_rng(seed)
    model = _passive_model(rng, 14)
    state = softloco.State(rt.random_transform(rng, 1.0), rng.normal(size=6),
                           rng.uniform(-1.0, 1.0, size=model.nv), rng.normal(size=model.nv))
    ddq = rng.normal(size=model.nv)
    inputs = dict(joint_acceleration=ddq, external_wrench=rng.normal(size=(model.nb, 6)),
                  added_inertia=_added_inertia(rng, model.nb))
    mixed = softloco.inverse_dynamics(model, state, **inputs)
    rnea = softloco.inverse_dynamics(model, state, base_acceleration=mixed.base_acceleration,
                                     **inputs)
    scale = _scale([mixed.joint_torque, mixed.body_wrench])
    assert np.abs(rnea.body_wrench[0]).max() < TOL * scale
    assert np.abs(rnea.joint_torque - mixed.joint_torque).max() < TOL * scale
    assert np.abs(rnea.body_wrench - mixed.body_wrench).max() < TOL * scale
    assert np.abs(rnea.body_acceleration - mixed.body_acceleration).max() < TOL * _scale(
        [mixed.body_acceleration])
    # forward dynamics (free three-DoF steps) at those torques gives the accelerations back
    forward = softloco.forward_dynamics(model, state, joint_torque=rnea.joint_torque,
                                        external_wrench=inputs["external_wrench"],
                                        added_inertia=inputs["added_inertia"])
    assert rt.rel_err(forward.joint_acceleration, ddq) < 1e-11
    assert rt.rel_err(forward.base_acceleration, mixed.base_acceleration) < 1e-11


def test_one_free_joint_takes_the_mixed_path():
    """All joints imposed but one, whose torque is the RNEA path's: its acceleration is the one
    the RNEA path was given (the mixed path runs when anything is free)."""
    rng = np.random.default_rng(74)
    model = _passive_model(rng, 9)
    state = softloco.State(rt.random_transform(rng, 1.0), rng.normal(size=6),
                           rng.uniform(-1.0, 1.0, size=model.nv), rng.normal(size=model.nv))
    ddq, base = rng.normal(size=model.nv), rng.normal(size=6)
    rnea = softloco.inverse_dynamics(model, state, joint_acceleration=ddq, base_acceleration=base)
    ball = slice(model.v_start[1], model.v_start[1] + 3)
    imposed = np.ones(model.nv, dtype=bool)
    imposed[ball] = False
    mixed = softloco.mixed_dynamics(model, state, imposed, joint_acceleration=ddq,
                                    joint_torque=rnea.joint_torque, base_acceleration=base)
    assert rt.rel_err(mixed.joint_acceleration, ddq) < 1e-11
    assert rt.rel_err(mixed.joint_torque, rnea.joint_torque) < 1e-11
    assert rt.rel_err(mixed.body_wrench, rnea.body_wrench) < 1e-11
