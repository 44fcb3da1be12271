"""Forward and inverse dynamics with ball joints against Pinocchio on trees of 50 and 100 bodies.

Pinocchio (its own ``JointModelSpherical`` on a quaternion, a free-flyer base, gravity) is the
reference; softloco's ball joint is an ``ExponentialJoint`` on the three rotations (exponential
coordinates q, ``R = exp(q^)``), whose multi-DoF branch of the articulated-body reduction lost
every digit in long chains (docs/design.md). The existing spherical cross-checks stop at 30 bodies.

Trees from ``random_trees`` (same conventions as ``test_pinocchio.py``): chains and branching
trees mixing spherical, revolute and prismatic joints (~10 % welded bodies), and all-spherical
ones, 50 and 100 bodies beyond the base. A spherical joint is compared through Pinocchio's
body-frame angular acceleration ``w_dot = T(q) ddq + dT/dt dq`` (velocity ``w = T(q) dq``,
torque the joint moment m, softloco's ``T(q)^T m``); the base and the other joints directly.

Three references, each independent of softloco's code:

* ``pin.rnea`` (recursive Newton-Euler in joint frames): softloco's forward accelerations, in
  Pinocchio's coordinates, must give back the applied torques and a zero base wrench: the
  equations of motion hold, at every tree. This is the backward error of the forward
  dynamics, free of the conditioning of the mass matrix.
* ``pin.aba`` (Featherstone's articulated-body algorithm): the accelerations themselves, on the
  branching trees. Not on the long chains: Pinocchio 4.1's own ABA loses digits there with
  spherical joints (``rnea(aba(tau))`` misses ``tau`` by 1e-9 relative on the 50-body mixed
  chain, by O(1) on the 100-body spherical chain, in both of its conventions), so the test
  first checks that Pinocchio's ABA satisfies its own RNEA at this tree.
* ``pin.rnea`` for softloco's inverse dynamics: the same torques, a zero base wrench.

Agreement is relative: the base acceleration to its norm, each spherical joint's ``w_dot`` to
the norm of all joint accelerations of the tree (one joint's own acceleration may happen to be
small), all joint accelerations together to their norm; torques and the base wrench to the
larger of the applied torques and the bias torques ``rnea(q, v, 0)``.
"""

import sys
from functools import cache
from pathlib import Path

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

sys.path.insert(0, str(Path(__file__).resolve().parent))

import random_trees as rt  # noqa: E402

import softloco  # noqa: E402

TOL = 1e-10
MIXED = ("revolute", "prismatic", "spherical")
SPHERICAL = ("spherical",)
# (seed, bodies beyond the base, topology, joint kinds)
CHAINS = [(41, 50, "chain", MIXED), (43, 100, "chain", MIXED), (45, 50, "chain", SPHERICAL),
          (46, 100, "chain", SPHERICAL)]
BRANCHING = [(42, 50, "branching", MIXED), (44, 100, "branching", MIXED),
             (47, 50, "branching", SPHERICAL), (48, 100, "branching", SPHERICAL)]


def tree_id(tree):
    _, n, topology, kinds = tree
    return f"{topology}{n}-{'spherical' if kinds == SPHERICAL else 'mixed'}"


def trees(selection):
    return pytest.mark.parametrize(("seed", "n", "topology", "kinds"), selection,
                                   ids=[tree_id(t) for t in selection])


def _spec(seed, n, topology, kinds):
    rng = np.random.default_rng(seed)
    fixed = 0.0 if kinds == SPHERICAL else 0.1
    return rt.random_tree_spec(rng, n, topology, kinds=kinds, fixed_fraction=fixed), rng


@cache
def _pair(seed, n, topology, kinds):
    """Built once per tree (building 100 bodies twice takes a while)."""
    return rt.build_pair(_spec(seed, n, topology, kinds)[0])


def draw(seed, n, topology, kinds, moving=True):
    """The tree's pair, the generator (after drawing the tree) and a random state."""
    pair = _pair(seed, n, topology, kinds)
    rng = _spec(seed, n, topology, kinds)[1]
    assert sum(kind == "spherical" for kind in pair.kinds) >= n // 6
    state = rt.random_state(pair, rng)
    if not moving:
        state = softloco.State(state.base_pose, np.zeros(6), state.q, np.zeros(pair.model.nv))
    return pair, rng, state


def pin_rnea(pair, state, a_pin):
    ps = rt.to_pin_state(pair, state)
    return pin.rnea(pair.pin_model, pair.pin_data, ps.q, ps.v, a_pin).copy()


def torque_scale(pair, state, tau_pin):
    """The larger of the applied torques and the bias torques (gravity, velocity products)."""
    return max(np.linalg.norm(tau_pin),
               np.linalg.norm(pin_rnea(pair, state, np.zeros(pair.pin_model.nv))))


def spherical_blocks(pair):
    """Pinocchio v slices of the spherical joints."""
    pm = pair.pin_model
    for j in range(1, pair.nb):
        if pair.kinds[j] == "spherical":
            iv = pm.idx_vs[int(pair.body_joint[j])]
            yield slice(iv, iv + 3)


def forward(pair, state, rng):
    tau = rng.normal(size=pair.model.nv)
    result = softloco.forward_dynamics(pair.model, state, joint_torque=tau)
    mapped = rt.to_pin_acceleration(pair, state, result.base_acceleration, result.joint_acceleration)
    return rt.to_pin_torque(pair, state, tau), mapped


@trees(CHAINS + BRANCHING)
@pytest.mark.parametrize("moving", [True, False], ids=["moving", "at-rest"])
def test_forward_dynamics_satisfies_rnea(seed, n, topology, kinds, moving):
    """Pinocchio's inverse dynamics of softloco's forward accelerations: the applied torques,
    and no wrench on the free-flying base. At rest, gravity alone drives the tree."""
    pair, rng, state = draw(seed, n, topology, kinds, moving)
    tau_pin, mapped = forward(pair, state, rng)
    residual = pin_rnea(pair, state, mapped) - tau_pin
    scale = torque_scale(pair, state, tau_pin)
    assert np.linalg.norm(residual[:6]) < TOL * scale, np.linalg.norm(residual[:6]) / scale
    assert np.linalg.norm(residual[6:]) < TOL * scale, np.linalg.norm(residual[6:]) / scale


@trees(BRANCHING)
@pytest.mark.parametrize("moving", [True, False], ids=["moving", "at-rest"])
def test_forward_dynamics_matches_aba(seed, n, topology, kinds, moving):
    pair, rng, state = draw(seed, n, topology, kinds, moving)
    tau_pin, mapped = forward(pair, state, rng)
    ps = rt.to_pin_state(pair, state)
    a_pin = pin.aba(pair.pin_model, pair.pin_data, ps.q, ps.v, tau_pin).copy()
    # the reference is sound here: Pinocchio's ABA satisfies Pinocchio's RNEA
    reference_error = np.linalg.norm(pin_rnea(pair, state, a_pin) - tau_pin)
    assert reference_error < 1e-12 * torque_scale(pair, state, tau_pin)

    assert rt.rel_err(mapped[:6], a_pin[:6]) < TOL
    joints = np.linalg.norm(a_pin[6:])
    blocks = list(spherical_blocks(pair))
    assert len(blocks) >= n // 6
    for sl in blocks:
        assert np.linalg.norm(mapped[sl] - a_pin[sl]) < TOL * joints, sl
    assert rt.rel_err(mapped[6:], a_pin[6:]) < TOL


@trees(CHAINS + BRANCHING)
def test_inverse_dynamics_matches_rnea(seed, n, topology, kinds):
    """softloco's free-floating inverse dynamics (the base acceleration an output) against rnea
    at that base acceleration: Pinocchio's base wrench vanishes, the joint torques agree."""
    pair, rng, state = draw(seed, n, topology, kinds)
    ddq = rng.normal(size=pair.model.nv)
    result = softloco.inverse_dynamics(pair.model, state, joint_acceleration=ddq)
    tau_pin = pin_rnea(pair, state, rt.to_pin_acceleration(pair, state, result.base_acceleration, ddq))
    scale = torque_scale(pair, state, tau_pin)
    assert np.linalg.norm(tau_pin[:6]) < TOL * scale
    assert rt.rel_err(result.joint_torque, rt.from_pin_torque(pair, state, tau_pin)) < TOL
