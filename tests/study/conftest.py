"""Shared material of the study tests: a pendulum model file (one revolute arm on a clamped
base, a case of a tenth of a second), study files around it, and one real LocalCluster of two
single-threaded worker processes for the whole session."""

import textwrap

import pytest

PENDULUM = textwrap.dedent("""\
    format = "softloco-model 1"

    [model]
    gravity = [0.0, 0.0, -9.81]

    [bodies.base]
    mass = 1.0
    inertia = [0.01, 0.01, 0.01]

    [bodies.arm]
    parent = "base"
    joint = { kind = "RevoluteJoint", axis = [0.0, 1.0, 0.0] }
    mass = 0.1
    com = [0.1, 0.0, 0.0]
    inertia = [1e-5, 1e-4, 1e-4]

    [initial_state]
    q = { arm = 0.3 }

    [simulation]
    duration = 0.5
    method = "dop853"
    rtol = 1e-10
    atol = 1e-12
    fixed_base = true
    samples = 51
    """)

#: a study of 8 cases: the arm's initial angle and mass on a 4 x 2 grid
GRID = textwrap.dedent("""\
    format = "softloco-study 1"
    name = "pendulum"

    [target]
    model = "pendulum.toml"
    options = {{ "simulation.duration" = {duration} }}

    [parameters.angle]
    path = "initial_state.q.arm"
    values = [0.1, 0.2, 0.3, 0.4]

    [parameters.mass]
    path = "bodies.arm.mass"
    values = [0.1, 0.2]

    [design]
    kind = "grid"

    [metrics]
    collect = ["max_kinetic_energy_J", "final_kinetic_energy_J", "steps"]
    """)


def write_study(folder, text, name="study.toml"):
    """The study file ``name`` in ``folder`` with the pendulum model file next to it."""
    (folder / "pendulum.toml").write_text(PENDULUM)
    path = folder / name
    path.write_text(text)
    return path


@pytest.fixture(scope="session")
def cluster():
    """A LocalCluster of 2 single-threaded worker processes (the engine's own default kind)."""
    from softloco.study.engine import Cluster

    with Cluster(workers=2) as started:
        yield started
