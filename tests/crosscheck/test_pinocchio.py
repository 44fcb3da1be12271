"""Cross-check softloco's mixed Newton-Euler algorithm against Pinocchio on random trees.

The same random free-floating tree is built in both libraries by ``random_trees.build_pair``
(see its docstring for the frame, quaternion and coordinate conventions). Pinocchio is the
reference: ``pin.aba`` for forward dynamics, ``pin.rnea`` for inverse dynamics and joint
wrenches, and its energy, centre-of-mass and centroidal-momentum routines for the invariants.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

sys.path.insert(0, str(Path(__file__).resolve().parent))

from random_trees import (  # noqa: E402
    BodySpec,
    TreeSpec,
    build_pair,
    from_pin_torque,
    random_inertia,
    random_pair,
    random_state,
    random_transform,
    random_tree_spec,
    random_unit,
    rel_err,
    right_tangent_so3,
    right_tangent_so3_dot,
    se3,
    to_pin_acceleration,
    to_pin_fext,
    to_pin_state,
    to_pin_torque,
)

import softloco  # noqa: E402

TOL = 1e-10

# 24 random trees: (seed, bodies beyond the base, topology). Sizes up to 30, pure chains and
# branching trees (parent uniform among earlier bodies), revolute/prismatic joints with ~10 %
# welded (fixed) bodies, gravity (0, 0, -9.81).
TREES = [
    (100 + i, n, topology)
    for i, (n, topology) in enumerate(
        [(1, "chain"), (2, "branching"), (3, "chain"), (4, "branching"), (5, "branching"),
         (6, "chain"), (8, "branching"), (10, "chain"), (12, "branching"), (14, "branching"),
         (16, "chain"), (18, "branching"), (20, "chain"), (22, "branching"), (24, "branching"),
         (25, "chain"), (26, "branching"), (27, "chain"), (28, "branching"), (29, "chain"),
         (30, "branching"), (30, "chain"), (30, "branching"), (30, "chain")]
    )
]
TREE_IDS = [f"{topology}{n}-seed{seed}" for seed, n, topology in TREES]


def _draw(seed, n, topology, **kwargs):
    pair, rng = random_pair(seed, n, topology, **kwargs)
    state = random_state(pair, rng)
    return pair, rng, state


def _pin_forward(pair, state, tau, fext=None):
    ps = to_pin_state(pair, state)
    tau_pin = to_pin_torque(pair, state, tau)
    if fext is None:
        return pin.aba(pair.pin_model, pair.pin_data, ps.q, ps.v, tau_pin).copy()
    return pin.aba(pair.pin_model, pair.pin_data, ps.q, ps.v, tau_pin, fext).copy()


def _pin_inverse(pair, state, a_pin, fext=None):
    ps = to_pin_state(pair, state)
    if fext is None:
        return pin.rnea(pair.pin_model, pair.pin_data, ps.q, ps.v, a_pin).copy()
    return pin.rnea(pair.pin_model, pair.pin_data, ps.q, ps.v, a_pin, fext).copy()


def test_random_trees_cover_the_brief():
    """The tree set has >= 20 trees, sizes up to 30, chains and branching trees with branches,
    and all three joint kinds."""
    assert len(TREES) >= 20
    assert max(n for _, n, _ in TREES) == 30
    kinds = set()
    branched = 0
    for seed, n, topology in TREES:
        pair, _ = random_pair(seed, n, topology)
        kinds.update(pair.kinds)
        children = np.bincount(pair.model.parent[1:], minlength=pair.nb)
        branched += topology == "branching" and children.max() > 1
        if topology == "chain":
            assert np.array_equal(pair.model.parent[1:], np.arange(n))
    assert {"revolute", "prismatic", "fixed"} <= kinds
    assert branched >= 8


# --------------------------------------------------------------------------------------------
# Forward and inverse dynamics
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize(("seed", "n", "topology"), TREES, ids=TREE_IDS)
def test_forward_dynamics_matches_aba(seed, n, topology):
    pair, rng, state = _draw(seed, n, topology)
    tau = rng.normal(size=pair.model.nv)
    result = softloco.forward_dynamics(pair.model, state, joint_torque=tau)
    ddq_pin = _pin_forward(pair, state, tau)
    assert rel_err(result.base_acceleration, ddq_pin[:6]) < TOL
    assert rel_err(result.joint_acceleration, ddq_pin[6:]) < TOL
    # forward dynamics returns the imposed torques unchanged
    np.testing.assert_array_equal(result.joint_torque, tau)


@pytest.mark.parametrize(("seed", "n", "topology"), TREES, ids=TREE_IDS)
def test_inverse_dynamics_matches_rnea(seed, n, topology):
    """softloco's free-floating inverse dynamics imposes the joint accelerations and returns the
    base acceleration and the joint torques, the base wrench being zero. Pinocchio's RNEA takes
    the full acceleration; fed softloco's base acceleration it must return a zero base wrench
    and the same joint torques."""
    pair, rng, state = _draw(seed, n, topology)
    ddq = rng.normal(size=pair.model.nv)
    result = softloco.inverse_dynamics(pair.model, state, joint_acceleration=ddq)
    np.testing.assert_array_equal(result.joint_acceleration, ddq)
    a_pin = to_pin_acceleration(pair, state, result.base_acceleration, ddq)
    tau_pin = _pin_inverse(pair, state, a_pin)
    scale = np.linalg.norm(tau_pin) + np.linalg.norm(pair.pin_data.f[1].vector)
    assert np.linalg.norm(tau_pin[:6]) < TOL * scale
    assert rel_err(result.joint_torque, tau_pin[6:]) < TOL
    # and the two directions are inverse of each other: aba(rnea torques) = imposed ddq
    back = softloco.forward_dynamics(pair.model, state, joint_torque=result.joint_torque)
    assert rel_err(back.joint_acceleration, ddq) < TOL
    assert rel_err(back.base_acceleration, result.base_acceleration) < TOL


@pytest.mark.parametrize(("seed", "n", "topology"), TREES[::3], ids=TREE_IDS[::3])
def test_forward_dynamics_at_rest_is_free_fall(seed, n, topology):
    """At rest with zero torque the whole tree falls: every body's acceleration, expressed in
    the world, is the pure translation g, and Pinocchio agrees."""
    pair, _, state = _draw(seed, n, topology)
    state = softloco.State(state.base_pose, np.zeros(6), state.q, np.zeros(pair.model.nv))
    result = softloco.forward_dynamics(pair.model, state)
    ddq_pin = _pin_forward(pair, state, np.zeros(pair.model.nv))
    assert rel_err(result.base_acceleration, ddq_pin[:6]) < TOL
    R = state.base_pose[:3, :3]
    np.testing.assert_allclose(R @ result.base_acceleration[:3], pair.spec.gravity, atol=1e-10)
    np.testing.assert_allclose(result.base_acceleration[3:], 0.0, atol=1e-10)
    np.testing.assert_allclose(result.joint_acceleration, 0.0, atol=1e-10)


# --------------------------------------------------------------------------------------------
# External wrenches
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize(("seed", "n", "topology"), TREES[::2], ids=TREE_IDS[::2])
def test_external_wrench_matches_aba_and_rnea_fext(seed, n, topology):
    """softloco ``external_wrench[j]``: body frame, about body j's origin, [force; moment].
    Pinocchio ``fext[i]``: joint i's local frame about its origin. Welded bodies' wrenches are
    moved to the frame of the joint that carries them (``to_pin_fext``)."""
    pair, rng, state = _draw(seed, n, topology)
    tau = rng.normal(size=pair.model.nv)
    wrench = rng.normal(scale=3.0, size=(pair.nb, 6))
    fext = to_pin_fext(pair, wrench)

    result = softloco.forward_dynamics(pair.model, state, joint_torque=tau, external_wrench=wrench)
    ddq_pin = _pin_forward(pair, state, tau, fext)
    assert rel_err(result.base_acceleration, ddq_pin[:6]) < TOL
    assert rel_err(result.joint_acceleration, ddq_pin[6:]) < TOL
    # the wrenches matter: without them the answer differs by far more than the tolerance
    assert rel_err(_pin_forward(pair, state, tau), ddq_pin) > 1e-3

    ddq = rng.normal(size=pair.model.nv)
    inverse = softloco.inverse_dynamics(pair.model, state, joint_acceleration=ddq,
                                        external_wrench=wrench)
    tau_pin = _pin_inverse(pair, state,
                           to_pin_acceleration(pair, state, inverse.base_acceleration, ddq), fext)
    assert np.linalg.norm(tau_pin[:6]) < TOL * np.linalg.norm(tau_pin)
    assert rel_err(inverse.joint_torque, tau_pin[6:]) < TOL


def test_external_wrench_on_welded_leaf():
    """A single wrench on a welded body only: exercises the frame change of ``to_pin_fext``."""
    rng = np.random.default_rng(7)
    spec = random_tree_spec(rng, 6, "chain", fixed_fraction=0.0)
    spec.bodies.append(BodySpec(3, "fixed", random_unit(rng), random_transform(rng),
                                random_inertia(rng)))
    pair = build_pair(spec)
    state = random_state(pair, rng)
    wrench = np.zeros((pair.nb, 6))
    wrench[-1] = rng.normal(scale=5.0, size=6)
    result = softloco.forward_dynamics(pair.model, state, external_wrench=wrench)
    ddq_pin = _pin_forward(pair, state, np.zeros(pair.model.nv), to_pin_fext(pair, wrench))
    assert rel_err(result.base_acceleration, ddq_pin[:6]) < TOL
    assert rel_err(result.joint_acceleration, ddq_pin[6:]) < TOL


# --------------------------------------------------------------------------------------------
# Joint wrenches, body poses and accelerations
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize(("seed", "n", "topology"), TREES[1::2], ids=TREE_IDS[1::2])
def test_body_wrench_pose_and_acceleration_match_rnea(seed, n, topology):
    """Pinocchio's ``data.f[i]`` after ``rnea`` is the spatial force transmitted through joint i
    from its parent to the subtree it carries, in joint i's local frame about its origin,
    ``[linear; angular]``: ``f_i = I_i a_i + v_i x* I_i v_i - I_i g_i - fext_i + sum f_child``
    (``rnea`` starts from ``a_0 = -gravity``). It is the wrench that the parent exerts on the
    child, the same sign and frame as softloco's ``body_wrench[j]`` (joint frame = body frame).
    ``data.f[1]`` (the free flyer) is the base wrench: zero for consistent accelerations, as is
    softloco's ``body_wrench[0]``.

    ``data.a[i]`` (without gravity) and ``data.oMi[i]`` after ``forwardKinematics(q, v, a)``
    are the body acceleration (body-frame derivative of the body twist) and pose; a welded body
    sits at ``X`` in the joint frame, so its pose is ``oMi * X`` and its acceleration
    ``Ad(X)^-1 a_i``.
    """
    pair, rng, state = _draw(seed, n, topology)
    tau = rng.normal(size=pair.model.nv)
    wrench = rng.normal(size=(pair.nb, 6))
    result = softloco.forward_dynamics(pair.model, state, joint_torque=tau, external_wrench=wrench)
    a_pin = to_pin_acceleration(pair, state, result.base_acceleration, result.joint_acceleration)
    tau_pin = _pin_inverse(pair, state, a_pin, to_pin_fext(pair, wrench))
    data = pair.pin_data
    assert rel_err(tau_pin[6:], tau) < TOL
    scale = max(np.linalg.norm(data.f[int(jid)].vector) for jid in pair.body_joint)
    assert np.linalg.norm(data.f[1].vector) < TOL * scale
    np.testing.assert_array_equal(result.body_wrench[0], 0.0)
    for j in pair.moving_bodies()[1:]:
        f_pin = data.f[int(pair.body_joint[j])].vector
        assert np.linalg.norm(result.body_wrench[j] - f_pin) < TOL * scale, j
    # rnea fills only data.a_gf (acceleration minus gravity) and data.liMi; the second-order
    # forward kinematics gives data.a (without gravity) and data.oMi
    ps = to_pin_state(pair, state)
    pin.forwardKinematics(pair.pin_model, data, ps.q, ps.v, a_pin)
    for j in range(pair.nb):
        jid, X = int(pair.body_joint[j]), se3(pair.body_in_joint[j])
        assert rel_err(result.body_acceleration[j], X.actInv(data.a[jid]).vector) < TOL, j
        pose = (data.oMi[jid] * X).homogeneous
        np.testing.assert_allclose(result.body_pose[j], pose, rtol=0, atol=1e-12)


@pytest.mark.parametrize("seed", [11, 12, 13, 14])
def test_body_wrench_of_inverse_dynamics(seed):
    """Same comparison for ``inverse_dynamics``'s wrenches and their projection on the joint
    axes (the torques)."""
    pair, rng, state = _draw(seed, 20, "branching")
    ddq = rng.normal(size=pair.model.nv)
    result = softloco.inverse_dynamics(pair.model, state, joint_acceleration=ddq)
    _pin_inverse(pair, state, to_pin_acceleration(pair, state, result.base_acceleration, ddq))
    data = pair.pin_data
    scale = max(np.linalg.norm(data.f[int(jid)].vector) for jid in pair.body_joint)
    for j in pair.moving_bodies()[1:]:
        f = result.body_wrench[j]
        assert np.linalg.norm(f - data.f[int(pair.body_joint[j])].vector) < TOL * scale
        s = pair.model.v_start[j]
        basis = pair.model.joint_basis[j, :, 0]
        assert abs(basis @ f - result.joint_torque[s]) < TOL * scale


# --------------------------------------------------------------------------------------------
# Invariants
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize(("seed", "n", "topology"), TREES[::2], ids=TREE_IDS[::2])
def test_invariants_match_pinocchio(seed, n, topology):
    """Kinetic energy, potential energy, centre of mass and spatial momentum.

    * ``pin.computePotentialEnergy`` is ``-sum_i m_i g . c_i`` with ``c_i`` the world position of
      body i's centre of mass: zero at the world origin, the same reference and sign as
      softloco's ``potential_energy``.
    * ``pin.computeCentroidalMomentum`` returns ``data.hg``: the momentum about the centre of
      mass, world axes, ``[linear; angular]``. softloco's spatial momentum is about the world
      origin: ``h_O = [l; k_G + c x l]``.
    """
    pair, _, state = _draw(seed, n, topology)
    pm, data = pair.pin_model, pair.pin_data
    ps = to_pin_state(pair, state)
    inv = softloco.invariants(pair.model, state)

    kinetic = pin.computeKineticEnergy(pm, data, ps.q, ps.v)
    assert abs(inv.kinetic_energy - kinetic) < TOL * abs(kinetic)
    potential = pin.computePotentialEnergy(pm, data, ps.q)
    mgc = pair.model.total_mass * 9.81 * np.linalg.norm(inv.center_of_mass)
    assert abs(inv.potential_energy - potential) < TOL * max(abs(potential), mgc)
    com = pin.centerOfMass(pm, data, ps.q)
    assert rel_err(inv.center_of_mass, com) < TOL
    hg = pin.computeCentroidalMomentum(pm, data, ps.q, ps.v)
    linear, angular_com = hg.linear, hg.angular
    momentum = np.concatenate([linear, angular_com + np.cross(data.com[0], linear)])
    assert rel_err(inv.spatial_momentum, momentum) < TOL
    # the module-level helpers return the same numbers
    assert softloco.kinetic_energy(pair.model, state) == inv.kinetic_energy
    np.testing.assert_array_equal(softloco.center_of_mass(pair.model, state), inv.center_of_mass)


def test_potential_energy_sign_convention():
    """Raising the whole tree by dz raises the potential energy by m |g| dz in both."""
    pair, _, state = _draw(3, 10, "branching")
    lifted_pose = state.base_pose.copy()
    lifted_pose[2, 3] += 0.5
    lifted = softloco.State(lifted_pose, state.base_twist, state.q, state.dq)
    dz = 0.5 * pair.model.total_mass * 9.81
    soft = (softloco.potential_energy(pair.model, lifted)
            - softloco.potential_energy(pair.model, state))
    pins = [pin.computePotentialEnergy(pair.pin_model, pair.pin_data, to_pin_state(pair, s).q)
            for s in (state, lifted)]
    assert soft == pytest.approx(dz, rel=1e-12)
    assert pins[1] - pins[0] == pytest.approx(dz, rel=1e-12)


# --------------------------------------------------------------------------------------------
# Exponential joints
# --------------------------------------------------------------------------------------------

def _replace_kinds(spec, mapping):
    return TreeSpec(spec.base_inertia, [
        BodySpec(b.parent, mapping.get(b.kind, b.kind), b.axis, b.placement, b.inertia)
        for b in spec.bodies
    ], spec.gravity)


@pytest.mark.parametrize(("seed", "n", "topology"), [(21, 8, "chain"), (22, 15, "branching"),
                                                     (23, 30, "branching")])
def test_exponential_revolute_equals_revolute(seed, n, topology):
    """A 1-DoF ExponentialJoint with basis a rotation axis and zero offset is a RevoluteJoint:
    same forward and inverse dynamics in softloco, and both match Pinocchio's revolute joint."""
    rng = np.random.default_rng(seed)
    spec = random_tree_spec(rng, n, topology, kinds=("revolute", "prismatic"))
    revolute = build_pair(spec)
    exponential = build_pair(_replace_kinds(spec, {"revolute": "exp_revolute"}))
    assert "exp_revolute" in exponential.kinds
    state = random_state(revolute, rng)
    tau = rng.normal(size=revolute.model.nv)

    fd_rev = softloco.forward_dynamics(revolute.model, state, joint_torque=tau)
    fd_exp = softloco.forward_dynamics(exponential.model, state, joint_torque=tau)
    assert rel_err(fd_exp.base_acceleration, fd_rev.base_acceleration) < TOL
    assert rel_err(fd_exp.joint_acceleration, fd_rev.joint_acceleration) < TOL
    assert rel_err(fd_exp.body_wrench, fd_rev.body_wrench) < TOL
    ddq_pin = _pin_forward(exponential, state, tau)
    assert rel_err(fd_exp.base_acceleration, ddq_pin[:6]) < TOL
    assert rel_err(fd_exp.joint_acceleration, ddq_pin[6:]) < TOL

    ddq = rng.normal(size=revolute.model.nv)
    id_rev = softloco.inverse_dynamics(revolute.model, state, joint_acceleration=ddq)
    id_exp = softloco.inverse_dynamics(exponential.model, state, joint_acceleration=ddq)
    assert rel_err(id_exp.joint_torque, id_rev.joint_torque) < TOL
    assert rel_err(id_exp.base_acceleration, id_rev.base_acceleration) < TOL


def test_right_tangent_so3_helper():
    """The test helper's T(q) and dT/dt are right: R^T dR/dt = (T dq)^ by central differences
    of scipy's exponential, and dT/dt against a finite difference of T."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(5)
    for _ in range(5):
        q, dq = rng.normal(size=3), rng.normal(size=3)
        h = 1e-6
        R = Rotation.from_rotvec
        dR = (R(q + h * dq).as_matrix() - R(q - h * dq).as_matrix()) / (2 * h)
        W = R(q).as_matrix().T @ dR
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        np.testing.assert_allclose(right_tangent_so3(q) @ dq, w, atol=1e-8)
        dT = (right_tangent_so3(q + h * dq) - right_tangent_so3(q - h * dq)) / (2 * h)
        np.testing.assert_allclose(right_tangent_so3_dot(q, dq), dT, atol=1e-8)


def _spherical_spec(rng, n, topology):
    """A random tree whose moving joints are revolute, prismatic and spherical (at least 2)."""
    if n == 1:
        return TreeSpec(random_inertia(rng), [BodySpec(0, "spherical", random_unit(rng),
                                                       random_transform(rng), random_inertia(rng))])
    while True:
        spec = random_tree_spec(rng, n, topology, kinds=("revolute", "prismatic", "spherical"))
        if sum(b.kind == "spherical" for b in spec.bodies) >= 2:
            return spec


SPHERICAL_TREES = [(31, 1, "chain"), (32, 6, "chain"), (33, 12, "branching"),
                   (34, 20, "branching"), (35, 30, "chain")]


@pytest.mark.parametrize(("seed", "n", "topology"), SPHERICAL_TREES)
def test_spherical_exponential_joint_forward_dynamics(seed, n, topology):
    """A 3-DoF ExponentialJoint with basis the three rotations is a spherical joint in
    exponential coordinates q (R = exp_so3(q)); Pinocchio's JointModelSpherical uses a
    quaternion and the body-frame angular velocity w = T(q) dq. softloco's ddq must satisfy
    Pinocchio's w_dot = T(q) ddq + dT/dt dq; base and other joints agree directly."""
    rng = np.random.default_rng(seed)
    spec = _spherical_spec(rng, n, topology)
    pair = build_pair(spec)
    state = random_state(pair, rng)
    tau = rng.normal(size=pair.model.nv)
    result = softloco.forward_dynamics(pair.model, state, joint_torque=tau)
    ddq_pin = _pin_forward(pair, state, tau)

    model = pair.model
    assert rel_err(result.base_acceleration, ddq_pin[:6]) < 1e-9
    spherical = [j for j in range(1, pair.nb) if pair.kinds[j] == "spherical"]
    assert len(spherical) >= 1
    other = np.ones(model.nv, dtype=bool)
    other_pin = np.ones(pair.pin_model.nv, dtype=bool)
    other_pin[:6] = False
    for j in spherical:
        sl = slice(model.v_start[j], model.v_start[j] + 3)
        iv = pair.pin_model.idx_vs[int(pair.body_joint[j])]
        q, dq, ddq = state.q[sl], state.dq[sl], result.joint_acceleration[sl]
        w_dot = right_tangent_so3(q) @ ddq + right_tangent_so3_dot(q, dq) @ dq
        assert rel_err(w_dot, ddq_pin[iv:iv + 3]) < 1e-9, j
        other[sl] = False
        other_pin[iv:iv + 3] = False
    if other.any():
        assert rel_err(result.joint_acceleration[other], ddq_pin[other_pin]) < 1e-9


@pytest.mark.parametrize(("seed", "n", "topology"), SPHERICAL_TREES[1:])
def test_spherical_exponential_joint_inverse_dynamics(seed, n, topology):
    """Inverse dynamics with spherical exponential joints: Pinocchio's torque at a spherical
    joint is the joint moment m; softloco's is S^T f = T(q)^T m."""
    rng = np.random.default_rng(seed)
    pair = build_pair(_spherical_spec(rng, n, topology))
    state = random_state(pair, rng)
    ddq = rng.normal(size=pair.model.nv)
    result = softloco.inverse_dynamics(pair.model, state, joint_acceleration=ddq)
    tau_pin = _pin_inverse(pair, state,
                           to_pin_acceleration(pair, state, result.base_acceleration, ddq))
    assert np.linalg.norm(tau_pin[:6]) < 1e-9 * np.linalg.norm(tau_pin)
    assert rel_err(result.joint_torque, from_pin_torque(pair, state, tau_pin)) < 1e-9
