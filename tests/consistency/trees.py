"""Random free-floating trees built with softloco only (no peer), for consistency tests."""

import numpy as np
from scipy.spatial.transform import Rotation

import softloco


def random_pose(rng, scale=0.3):
    g = np.eye(4)
    g[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    g[:3, 3] = rng.normal(0.0, scale, 3)
    return g


def random_inertia(rng):
    """A physical random inertia: ``tr(S) I - S`` of a random second moment S of the mass."""
    a = rng.normal(size=(3, 3))
    second_moment = a @ a.T * 0.01 + np.eye(3) * 1e-3
    return softloco.RigidInertia(
        rng.uniform(0.1, 2.0), rng.normal(0.0, 0.1, 3),
        np.trace(second_moment) * np.eye(3) - second_moment
    )


def random_joint(rng, kind):
    axis = rng.normal(size=3)
    if kind == "revolute":
        return softloco.RevoluteJoint(axis)
    if kind == "prismatic":
        return softloco.PrismaticJoint(axis)
    if kind == "fixed":
        return softloco.FixedJoint()
    dof = int(rng.integers(1, 7))
    # orthonormal columns: a random basis can be nearly rank-deficient, which makes the joint
    # (and every round-trip test through it) ill-conditioned for reasons unrelated to the code
    basis, _ = np.linalg.qr(rng.normal(size=(6, dof)))
    return softloco.ExponentialJoint(basis, rng.normal(0.0, 0.3, 6))


def random_tree(rng, n_bodies, kinds=("revolute", "prismatic", "fixed", "exponential"),
                gravity=(0.0, 0.0, -9.81)):
    """A base and ``n_bodies`` bodies with random parents, joints, placements and inertias."""
    b = softloco.ModelBuilder(gravity=gravity)
    b.add_base("b0", random_inertia(rng))
    for j in range(1, n_bodies + 1):
        parent = f"b{int(rng.integers(0, j))}"
        kind = kinds[int(rng.integers(0, len(kinds)))]
        b.add_body(f"b{j}", parent, random_joint(rng, kind), random_inertia(rng),
                   placement=random_pose(rng))
    return b.build()


def random_state(rng, model):
    return softloco.State(random_pose(rng, 1.0), rng.normal(size=6),
                          rng.normal(0.0, 0.5, model.nq), rng.normal(size=model.nv))
