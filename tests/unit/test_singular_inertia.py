"""A singular or indefinite joint-space inertia is a SingularInertiaError naming the joint.

Reference: mechanics. A joint whose subtree has no inertia along one of its degrees of freedom
(``D = S^T M^A S`` singular), or a negative one (``D`` indefinite), has no forward dynamics:
the equations ``D ddq = u`` have no solution or not a physical one. Before the kernels checked,
this was a ZeroDivisionError from the compiled kernel (a zero pivot) or, indefinite, silently
wrong accelerations.

What is reachable through the public API: ``RigidInertia`` refuses a mass <= 0 and a rotational
inertia that is not positive definite, ``ExponentialJoint`` refuses a basis with dependent (or
zero) columns, ``Beam`` a density <= 0, so every body's inertia is positive definite and so is
every D built from it. The one way to a singular or indefinite D is the ``added_inertia`` load
(``-A eta_dot``, not checked for positive definiteness): ``A = -M`` cancels a body's inertia
exactly (at identity poses every entry cancels to the bit), ``A = -2 M`` makes it negative
definite, and a negative entry on one rotation makes a ball joint's D indefinite.
"""

import numpy as np
import pytest

import softloco
from softloco.errors import DynamicsError, SingularInertiaError
from tests.unit.expect import expect

BALL = np.vstack([np.zeros((3, 3)), np.eye(3)])
JOINTS = {
    "prismatic": lambda: softloco.PrismaticJoint((0.0, 0.0, 1.0)),
    "revolute": lambda: softloco.RevoluteJoint((0.0, 1.0, 0.0)),
    "ball": lambda: softloco.ExponentialJoint(BALL),
    "free6": lambda: softloco.ExponentialJoint(np.eye(6)),
}
LEAF = softloco.RigidInertia(0.3, rotational_inertia=np.diag([2e-3, 3e-3, 4e-3]))


def model_with_leaf(kind, placement=None):
    """Base - arm (revolute) - leaf on a joint of ``kind`` called "wrist" (body "hand")."""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, -9.81))
    b.add_base("torso", softloco.RigidInertia(2.0, (0.01, 0.0, 0.02), np.diag([0.1, 0.2, 0.3])))
    b.add_body("arm", "torso", softloco.RevoluteJoint((1.0, 0.0, 0.0)),
               softloco.RigidInertia(1.0, (0.1, 0.0, 0.0), np.diag([1e-3, 1e-2, 1e-2])),
               placement=placement)
    b.add_body("hand", "arm", JOINTS[kind](), LEAF, placement=placement, joint_name="wrist")
    return b.build()


def at_rest(model, q=None):
    return softloco.State(np.eye(4), np.zeros(6), np.zeros(model.nq) if q is None else q,
                          np.zeros(model.nv))


def cancelling(model, factor, body=-1):
    """added_inertia: ``factor`` times body ``body``'s own spatial inertia, zero elsewhere."""
    added = np.zeros((model.nb, 6, 6))
    added[body] = factor * model.body_inertia[body]
    return added


def forward(model, state, added, base=None):
    kwargs = {} if base is None else {"base_acceleration": base}
    return lambda: softloco.forward_dynamics(model, state, added_inertia=added, **kwargs)


@pytest.mark.parametrize("base", ["free", "clamped"])
@pytest.mark.parametrize("kind", list(JOINTS))
def test_zero_inertia_leaf_names_its_joint(kind, base):
    """The hand's inertia cancelled exactly (identity poses: every entry cancels to zero): its
    joint-space inertia is exactly zero. An error naming the joint and its body, not a
    ZeroDivisionError."""
    model = model_with_leaf(kind)
    message = expect(SingularInertiaError, forward(model, at_rest(model), cancelling(model, -1.0),
                                                   None if base == "free" else np.zeros(6)),
                     "'wrist'", "'hand'")
    assert "singular or indefinite" in message


@pytest.mark.parametrize("kind", list(JOINTS))
def test_negative_inertia_leaf_names_its_joint(kind):
    """A negative definite inertia on the hand (at a general pose): D is negative definite."""
    rng = np.random.default_rng(1)
    placement = np.eye(4)
    placement[:3, 3] = (0.2, 0.05, -0.1)
    model = model_with_leaf(kind, placement)
    state = softloco.State(np.eye(4), rng.normal(size=6), rng.normal(0.0, 0.5, model.nq),
                           rng.normal(size=model.nv))
    with pytest.raises(SingularInertiaError) as info:
        forward(model, state, cancelling(model, -2.0))()
    error = info.value
    assert isinstance(error, DynamicsError) and isinstance(error, softloco.SoftlocoError)
    assert "'wrist'" in str(error)
    assert error.body == model.body_names.index("hand")
    assert error.pivot_ratio <= 0.0


def test_indefinite_ball_joint():
    """The hand keeps its mass and two of its rotational inertias, the third becomes negative:
    a ball joint's D at the hand's centre of mass has one negative eigenvalue."""
    model = model_with_leaf("ball")
    added = np.zeros((model.nb, 6, 6))
    added[-1, 5, 5] = -2.0 * LEAF.rotational_inertia[2, 2]
    expect(SingularInertiaError, forward(model, at_rest(model), added), "'wrist'")


def test_singular_reference_body():
    """Free-floating, the reference body's articulated inertia is inverted (eq. 22): made
    negative definite there, both the forward and the free-floating inverse dynamics report the
    reference body by name."""
    model = model_with_leaf("revolute")
    added = np.zeros((model.nb, 6, 6))
    added[0] = -10.0 * sum(model.body_inertia)     # beyond the whole tree's inertia
    state = at_rest(model)
    expect(SingularInertiaError, forward(model, state, added), "reference body", "'torso'")
    expect(SingularInertiaError,
           lambda: softloco.inverse_dynamics(model, state, added_inertia=added),
           "reference body", "'torso'")


@pytest.mark.parametrize("kind", list(JOINTS))
def test_imposed_singular_joint_is_no_error(kind):
    """Inverse dynamics with a clamped base never forms D: the zero-inertia hand just needs the
    torques of its remaining (gravity) load, finite."""
    model = model_with_leaf(kind)
    result = softloco.inverse_dynamics(model, at_rest(model), added_inertia=cancelling(model, -1.0),
                                       base_acceleration=np.zeros(6))
    assert np.all(np.isfinite(result.joint_torque))


def test_light_and_slender_bodies_are_not_singular():
    """Physically small but positive inertias are no error, and the dynamics stays exact: a
    1e-9 kg bead at the end of a 1 kg arm, and a needle (axial inertia 5e-7 of its transverse
    one about the joint, a 0.1 mm thick, 20 cm long rod) on a ball joint at its end.

    (The articulated-body reduction loses about ``eps / ratio`` in the round trip for a joint
    whose D has eigenvalue ratio ``ratio``: 1e-8 of the torques at a ratio of 5e-10.)"""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, -9.81))
    b.add_base("torso", softloco.RigidInertia(2.0, (0.01, 0.0, 0.02), np.diag([0.1, 0.2, 0.3])))
    step = np.eye(4)
    step[0, 3] = 0.3
    b.add_body("arm", "torso", softloco.ExponentialJoint(BALL),
               softloco.RigidInertia(1.0, (0.15, 0.0, 0.0), np.diag([1e-3, 1e-2, 1e-2])),
               placement=step)
    b.add_body("bead", "arm", softloco.ExponentialJoint(BALL),
               softloco.RigidInertia(1e-9, (0.01, 0.0, 0.0), 1e-15 * np.eye(3)), placement=step)
    b.add_body("needle", "arm", softloco.ExponentialJoint(BALL),
               softloco.RigidInertia(0.1, (0.1, 0.0, 0.0), np.diag([1e-9, 1e-3, 1e-3])),
               placement=step)
    model = b.build()
    rng = np.random.default_rng(4)
    state = softloco.State(np.eye(4), rng.normal(size=6), rng.normal(0.0, 0.5, model.nq),
                           rng.normal(size=model.nv))
    # the torques of moderate accelerations (a torque of the arm's size would spin the needle
    # at 1e9 rad/s^2)
    tau = softloco.inverse_dynamics(model, state,
                                    joint_acceleration=rng.normal(size=model.nv)).joint_torque
    result = softloco.forward_dynamics(model, state, joint_torque=tau)
    back = softloco.inverse_dynamics(model, state, joint_acceleration=result.joint_acceleration)
    bias = softloco.inverse_dynamics(model, state).joint_torque
    scale = np.abs(np.concatenate([tau, bias])).max()
    assert np.abs(back.joint_torque - tau).max() < 1e-11 * scale


class _CancelAfter:
    """A load that cancels the hand's inertia from time ``t_off`` on (added inertia -M)."""

    def __init__(self, model, t_off):
        self.added, self.t_off = cancelling(model, -2.0), t_off

    def wrenches(self, t, model, poses, twists, q, dq):
        return None, (self.added if t >= self.t_off else np.zeros_like(self.added))


def test_a_run_that_meets_a_singular_inertia_names_the_joint_and_keeps_its_samples(tmp_path):
    """In ``simulate`` the error names the joint, and the samples computed before are kept in
    the error's trajectory and in the output file: with RK4 steps of 5 ms the step from 0.095 s
    meets the singular inertia at its last stage, so the samples 0, 0.01, ..., 0.09 s are kept."""
    model = model_with_leaf("ball")
    rng = np.random.default_rng(3)
    state = softloco.State(np.eye(4), np.zeros(6), rng.normal(0, 0.2, model.nq),
                           rng.normal(0, 0.2, model.nv))
    output = tmp_path / "run.h5"
    with pytest.raises(SingularInertiaError, match="'wrist'") as caught:
        softloco.simulate(model, state, 0.2, method="rk4", dt=0.005, samples=21,
                          loads=[_CancelAfter(model, 0.1)], output=str(output), progress=False)
    kept = caught.value.trajectory
    np.testing.assert_allclose(kept.time, np.linspace(0.0, 0.09, 10), atol=1e-15)
    assert np.all(np.isfinite(kept.q))
    assert len(softloco.load_result(str(output))) == len(kept)
