"""A short stored run for the viewer tests: the first model file of docs/model-files.md (a rigid
head, a hub on a revolute joint, a geometrically exact tail in a uniform stream), 0.1 s."""

import pytest

from softloco.io.modelfile import loads_model_file


def in_a_stream(body, speed):
    """The model-file tables of a uniform stream ``speed`` (m/s) along -x and of the
    elongated-body hydrodynamics of ``body`` in it."""
    return (f'[flows.stream]\nkind = "UniformFlow"\nvelocity = [{-speed}, 0.0, 0.0]\n\n'
            f'[[loads]]\nkind = "ElongatedBodyHydrodynamics"\nbody = "{body}"\nflow = "stream"\n')


MODEL = """
format = "softloco-model 1"

[model]
gravity = [0.0, 0.0, 0.0]

[bodies.head]
mass = 0.02
inertia = [2e-6, 4e-6, 4e-6]

[bodies.hub]
parent = "head"
joint = { kind = "RevoluteJoint", axis = [0.0, 0.0, 1.0] }
placement = { translation = [0.03, 0.0, 0.0] }
mass = 1e-4
inertia = [1e-9, 1e-9, 1e-9]

[beams.tail]
parent = "hub"
length = 0.1
section = { kind = "EllipticSection", half_width = 0.004, half_height = 0.01 }
density = 1000.0
stiffness = [1.0, 1.0, 1.0, 1.0, 1.0, 5e-4]
damping = [0.0, 0.0, 0.0, 0.0, 0.0, 1e-6]
strains = "planar-bending"
discretization = { kind = "GeometricallyExact", segments = 6 }

""" + in_a_stream("tail", 0.1) + """

[motions]
hub = { kind = "Harmonic", amplitude = 0.6, frequency = 5.0 }

[simulation]
duration = 0.1
method = "dopri5"
samples = 11
"""


@pytest.fixture(scope="session")
def short_result(tmp_path_factory):
    """Path of the result file of the short run (written once per session)."""
    folder = tmp_path_factory.mktemp("viewer")
    spec = loads_model_file(MODEL, str(folder / "swimmer.toml"), folder)
    path = folder / "swimmer.h5"
    spec.simulate(output=path)
    return path
