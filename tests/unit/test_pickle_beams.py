"""Models holding beams pickle (studies send them to worker processes) and, unpickled, compute
the same dynamics: constant and tabulated section sizes, constant rest strains and stiffness
fields are picklable values, not closures.

Reference: the dynamics of the model before pickling, to the last bit.
"""

import pickle

import numpy as np

import softloco
from softloco.bodies import Beam, CantileverModes, EllipticSection, FloatingFrame, GeometricallyExact
from tests.consistency.test_point_layer import random_state


def beams_model():
    """A free head carrying a geometrically exact tail (tabulated section, curved at rest,
    constant stiffness) and a floating-frame fin (constant section, 3 modes)."""
    b = softloco.ModelBuilder()
    b.add_base("head", softloco.RigidInertia(0.5, rotational_inertia=np.diag([1e-3, 2e-3, 2e-3])))
    tapered = EllipticSection(half_width=([0.0, 0.3], [0.02, 0.005]), half_height=0.01)
    tail = Beam(0.3, tapered, 1000.0, young_modulus=1e6, shear_modulus=4e5,
                rest_strain=[1.0, 0.0, 0.0, 0.0, 0.0, 2.0], stiffness=[1, 1, 1, 0.1, 0.1, 0.1])
    b.add_beam("tail", tail, parent="head", discretization=GeometricallyExact(segments=4))
    fin = Beam(0.1, EllipticSection(0.01, 0.002), 1000.0, young_modulus=1e6, shear_modulus=4e5)
    b.add_beam("fin", fin, parent="head",
               discretization=FloatingFrame(CantileverModes(0.1, torsion=1, bending_n=2)))
    return b.build()


def test_a_model_with_beams_pickles_and_computes_the_same_dynamics():
    model = beams_model()
    state = random_state(np.random.default_rng(5), model)
    copy = pickle.loads(pickle.dumps(model))
    ours = softloco.forward_dynamics(model, state)
    theirs = softloco.forward_dynamics(copy, state)
    for name, value in ours._asdict().items():
        np.testing.assert_array_equal(getattr(theirs, name), value, err_msg=name)
