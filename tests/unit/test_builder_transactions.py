"""A failed ModelBuilder.add_* call leaves the builder as it was: the same call with the
mistake fixed then builds the model a clean builder builds."""

import numpy as np
import pytest

import softloco
from softloco import ModelError, RevoluteJoint, RigidInertia
from softloco.bodies import Beam, CircularSection, GeometricallyExact
from softloco.model.joints import FixedJoint
from tests.unit.expect import expect

ROD = Beam(length=1.0, section=CircularSection(0.01), density=1000.0, young_modulus=1e6,
           shear_modulus=4e5)
BODY = RigidInertia(0.1, rotational_inertia=np.eye(3) * 1e-3)


def builder():
    b = softloco.ModelBuilder(gravity=(0, 0, 0))
    b.add_base("hub", RigidInertia(1.0, rotational_inertia=np.eye(3) * 1e-2))
    b.add_beam("rod", ROD, parent="hub", discretization=GeometricallyExact(segments=3))
    return b


def snapshot(b):
    model = b.build()
    return (model.body_names, model.joint_names, tuple(model.frames), tuple(model.beams),
            {name: layout.joint_names for name, layout in model.beams.items()}, model.nv)


def nothing(b):
    return b


def frame_in_the_way(b):
    b.add_frame("arm[2]", "hub")


def four_segments(name):
    return lambda b: b.add_beam(name, ROD, parent="hub",
                                discretization=GeometricallyExact(segments=4))


# each case: a setup, a call that fails, and the same call fixed
CASES = {
    "body at a beam tip, bad inertia": (
        nothing, lambda b: b.add_body("tip", "rod", FixedJoint(), "heavy"),
        lambda b: b.add_body("tip", "rod", FixedJoint(), BODY)),
    "body, bad placement": (
        nothing,
        lambda b: b.add_body("arm", "hub", RevoluteJoint((0, 0, 1)), BODY, placement=np.ones(3)),
        lambda b: b.add_body("arm", "hub", RevoluteJoint((0, 0, 1)), BODY)),
    "beam whose third segment clashes with a frame": (
        frame_in_the_way, four_segments("arm"), four_segments("limb")),
    "frame on no body": (nothing, lambda b: b.add_frame("sensor", "nobody"),
                         lambda b: b.add_frame("sensor", "hub")),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_failed_add_leaves_the_builder_as_it_was(case):
    setup, failing, fixed = CASES[case]
    b, clean = builder(), builder()
    setup(b)
    setup(clean)
    before = snapshot(b)
    with pytest.raises(ModelError):
        failing(b)
    assert snapshot(b) == before
    fixed(b)
    fixed(clean)
    assert snapshot(b) == snapshot(clean)


def test_rest_strain_needs_a_positive_stretch():
    expect(ModelError, lambda: Beam(length=1.0, section=CircularSection(0.01), density=1000.0,
                                    young_modulus=1e6, shear_modulus=4e5,
                                    rest_strain=(0.0, 0, 0, 0, 0, 0)), "rest_strain = ", "stretch")
    expect(ModelError, lambda: Beam(length=1.0, section=CircularSection(0.01), density=1000.0,
                                    young_modulus=1e6, shear_modulus=4e5,
                                    rest_strain=lambda X: np.full((np.size(X), 6), np.nan)),
           "rest_strain = ")
