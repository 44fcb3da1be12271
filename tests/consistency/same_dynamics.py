"""Two models are the same system: their mixed and forward dynamics agree at random states."""

import numpy as np
from scipy.spatial.transform import Rotation

import softloco


def random_state(model, rng):
    """A random state of ``model``: pose, twist, coordinates and velocities of order one."""
    pose = np.eye(4)
    pose[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    pose[:3, 3] = rng.normal(size=3)
    return softloco.State(pose, rng.normal(size=6), rng.uniform(-0.5, 0.5, model.nq),
                          rng.normal(size=model.nv))


def assert_same_dynamics(model, reference, seed=0, rtol=1e-14):
    """Assert that ``model`` and ``reference`` have the same bodies, joints and coordinates and
    that their forward and mixed dynamics (every other joint imposed) agree to ``rtol`` of each
    output's largest entry, at three random states."""
    assert model.body_names == reference.body_names
    assert model.joint_names == reference.joint_names
    assert (model.nq, model.nv) == (reference.nq, reference.nv)
    assert sorted(model.frames) == sorted(reference.frames)
    rng = np.random.default_rng(seed)
    imposed = np.zeros(model.nv, dtype=bool)
    for name in model.joint_names[::2]:
        coordinates = model.joint_slice(name)
        imposed[coordinates] = model.joint_coordinates[coordinates].all()
    for _ in range(3):
        state = random_state(model, rng)
        torque, acceleration = rng.normal(size=model.nv), rng.normal(size=model.nv)
        results = [(softloco.forward_dynamics(m, state, joint_torque=torque),
                    softloco.mixed_dynamics(m, state, imposed=imposed,
                                            joint_acceleration=acceleration,
                                            joint_torque=torque))
                   for m in (model, reference)]
        for got, expected in zip(*results, strict=True):
            for name in ("base_acceleration", "joint_acceleration", "joint_torque",
                         "body_wrench"):
                a, b = getattr(got, name), getattr(expected, name)
                scale = max(np.abs(b).max(initial=0.0), 1e-300)
                assert np.abs(a - b).max(initial=0.0) <= rtol * scale, (name, a, b)
