"""Demonstration: a branching chain of rigid links released in space, joints free.

With no gravity and no external load the spatial momentum is conserved exactly and the kinetic
energy too (no damping); what the integrator loses is printed as drift.
"""

import numpy as np

from softloco.integrate import simulate
from softloco.model import ModelBuilder, RevoluteJoint, RigidInertia, translation
from softloco.state import State


def floating_chain_model(links=8, link_length=0.2, link_mass=0.3):
    """A torso with two arms of ``links // 2`` revolute links each, alternating axes, no gravity."""
    b = ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("torso", RigidInertia(2.0, rotational_inertia=np.diag([0.02, 0.03, 0.04])))
    rod = np.diag([1e-4, link_mass * link_length**2 / 12, link_mass * link_length**2 / 12])
    axes = [(0.0, 0.0, 1.0), (0.0, 1.0, 0.0)]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        parent, offset = "torso", translation((0.0, sign * 0.15, 0.0))
        for k in range(links // 2):
            name = f"{side}{k}"
            b.add_body(
                name, parent, RevoluteJoint(axes[k % 2]),
                RigidInertia(link_mass, com=(0.0, sign * link_length / 2, 0.0), rotational_inertia=rod),
                placement=offset,
            )
            parent, offset = name, translation((0.0, sign * link_length, 0.0))
    return b.build()


def run(duration=2.0, dt=1e-3, seed=0, method="rk4", samples=201):
    """Release the chain with random joint velocities; returns the model and the Trajectory.

    ``method`` is any of :func:`softloco.simulate`'s; ``dt`` is RK4's step (for the adaptive
    methods, the tolerances are rtol = 1e-8, atol = 1e-10).
    """
    model = floating_chain_model()
    rng = np.random.default_rng(seed)
    state = State(np.eye(4), rng.normal(0.0, 0.5, 6), rng.normal(0.0, 0.5, model.nq),
                  rng.normal(0.0, 2.0, model.nv))
    trajectory = simulate(model, state, duration, method=method, dt=dt if method == "rk4" else None,
                          rtol=1e-8, atol=1e-10, samples=samples)
    return model, trajectory
