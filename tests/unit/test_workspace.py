"""A Workspace: calls that allocate nothing, results as views with a documented lifetime.

References: the same call without a workspace (which returns the caller's own copy), and the
round trip of mechanics: the torques inverse dynamics computes for some accelerations, given
to forward dynamics, give those accelerations back. Bad input is refused naming the field, and
a refused call leaves the previous results in the workspace as they were.
"""

import pickle

import numpy as np
import pytest

import softloco
from softloco.bodies import Beam, CantileverModes, CircularSection, FloatingFrame
from softloco.errors import StateError
from tests.consistency.trees import random_state, random_tree
from tests.unit.expect import expect


def tree(seed=3, n=7):
    rng = np.random.default_rng(seed)
    model = random_tree(rng, n, kinds=("revolute", "prismatic", "exponential", "fixed"))
    return model, rng


def modal_model():
    """A free base carrying a floating-frame beam (4 modes) and a rigid tip body on it."""
    b = softloco.ModelBuilder()
    b.add_base("head", softloco.RigidInertia(0.5, rotational_inertia=np.diag([1e-3, 2e-3, 2e-3])))
    beam = Beam(0.3, CircularSection(0.01), 1000.0, young_modulus=1e6, shear_modulus=4e5)
    b.add_beam("tail", beam, parent="head",
               discretization=FloatingFrame(CantileverModes(0.3, torsion=1, bending_n=2,
                                                            bending_a=1)))
    return b.build()


def test_results_are_views_that_the_next_call_rewrites():
    model, rng = tree()
    ws = softloco.Workspace(model)
    first_state, second_state = random_state(rng, model), random_state(rng, model)
    tau = rng.normal(size=model.nv)
    first = softloco.forward_dynamics(model, first_state, joint_torque=tau, workspace=ws)
    kept = first.joint_acceleration.copy()
    second = softloco.forward_dynamics(model, second_state, joint_torque=tau, workspace=ws)
    assert second is first is ws.result
    alone = softloco.forward_dynamics(model, second_state, joint_torque=tau)
    for name, value in alone._asdict().items():
        np.testing.assert_array_equal(getattr(second, name), value, err_msg=name)
    assert not np.array_equal(kept, second.joint_acceleration)
    # a call without a workspace returns the caller's own arrays
    assert not np.shares_memory(alone.joint_acceleration, ws.result.joint_acceleration)


@pytest.mark.parametrize("make", [lambda: tree()[0], modal_model], ids=["tree", "modal"])
def test_inverse_then_forward_gives_the_accelerations_back(make):
    model = make()
    rng = np.random.default_rng(11)
    state = random_state(rng, model)
    ws = softloco.Workspace(model)
    wanted = rng.normal(size=model.nv)
    inverse = softloco.inverse_dynamics(model, state, joint_acceleration=wanted, workspace=ws)
    torque = inverse.joint_torque.copy()
    free = ~model.joint_coordinates        # modal coordinates: computed by inverse dynamics too
    wanted[free] = inverse.joint_acceleration[free]
    base = inverse.base_acceleration.copy()
    forward = softloco.forward_dynamics(model, state, joint_torque=torque, workspace=ws)
    scale = np.abs(wanted).max()
    np.testing.assert_allclose(forward.joint_acceleration, wanted, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(forward.base_acceleration, base, rtol=0, atol=1e-9 * scale)
    mixed = softloco.mixed_dynamics(model, state, imposed=model.joint_coordinates,
                                    joint_acceleration=wanted, workspace=ws)
    np.testing.assert_allclose(mixed.joint_torque, torque, rtol=0, atol=1e-12 * np.abs(torque).max())


def test_a_workspace_of_another_model_is_refused():
    model, rng = tree()
    other, _ = tree(seed=4)
    expect(StateError, lambda: softloco.forward_dynamics(
        model, random_state(rng, model), workspace=softloco.Workspace(other)), "workspace")
    expect(StateError, lambda: softloco.Workspace("model"), "model")


def test_bad_values_are_named_and_the_previous_results_kept():
    model, rng = tree()
    ws = softloco.Workspace(model)
    state = random_state(rng, model)
    result = softloco.forward_dynamics(model, state, workspace=ws)
    kept = {name: value.copy() for name, value in result._asdict().items()}
    tau = np.zeros(model.nv)
    tau[1] = np.nan
    expect(StateError, lambda: softloco.forward_dynamics(model, state, joint_torque=tau,
                                                         workspace=ws), "joint_torque")
    wrench = np.zeros((model.nb, 6))
    wrench[2, 4] = np.inf
    expect(StateError, lambda: softloco.forward_dynamics(model, state, external_wrench=wrench,
                                                         workspace=ws), "external_wrench")
    broken = random_state(rng, model)
    broken.dq[0] = np.nan                  # written after the State was built
    expect(StateError, lambda: softloco.forward_dynamics(model, broken, workspace=ws), "dq")
    ball = next(j for j in model.multi_dof_bodies)
    part = np.zeros(model.nv, dtype=bool)
    part[model.v_start[ball]] = True
    expect(StateError, lambda: softloco.mixed_dynamics(model, state, imposed=part, workspace=ws),
           "imposed", model.joint_name_of_body(ball))
    for name, value in kept.items():
        np.testing.assert_array_equal(getattr(ws.result, name), value, err_msg=name)


def test_a_pickled_model_computes_the_same_dynamics():
    model, rng = tree()                   # (its compiled structure is rebuilt, not pickled)
    softloco.forward_dynamics(model, random_state(rng, model))
    state = random_state(rng, model)
    copy = pickle.loads(pickle.dumps(model))
    ours = softloco.forward_dynamics(model, state)
    theirs = softloco.forward_dynamics(copy, state)
    for name, value in ours._asdict().items():
        np.testing.assert_array_equal(getattr(theirs, name), value, err_msg=name)


def test_inverse_dynamics_names_its_bad_inputs():
    """Inverse dynamics without loads takes the call that passes fewer arrays (the workspace
    supplies the rest): its refusals still name the field."""
    model, rng = tree()
    ws = softloco.Workspace(model)
    state = random_state(rng, model)
    ddq = rng.normal(size=model.nv)
    ddq[2] = np.inf
    expect(StateError, lambda: softloco.inverse_dynamics(model, state, joint_acceleration=ddq,
                                                         workspace=ws), "joint_acceleration")
    base = np.zeros(6)
    base[3] = np.nan
    expect(StateError, lambda: softloco.inverse_dynamics(model, state, base_acceleration=base,
                                                         workspace=ws), "base_acceleration")


def test_large_finite_inputs_are_accepted():
    """Finiteness is judged entry by entry: 1e200 is a number (its square overflows)."""
    model, rng = tree()
    state = random_state(rng, model)
    tau = np.zeros(model.nv)
    tau[0] = 1e200
    result = softloco.forward_dynamics(model, state, joint_torque=tau,
                                       workspace=softloco.Workspace(model))
    assert np.isfinite(result.joint_acceleration).all()
    assert np.abs(result.joint_acceleration).max() > 1e150
