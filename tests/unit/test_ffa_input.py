"""Bad input to the Floating Frame Approach raises a softloco ModelError naming the field, and a
failed call leaves the builder usable."""

import numpy as np
import pytest

import softloco
from softloco import ModelBuilder, ModelError, RigidInertia, StateError
from softloco.bodies import (
    Beam,
    CantileverModes,
    CircularSection,
    NumericalModes,
    RitzPolynomials,
    TabulatedModes,
)
from softloco.bodies.ffa import FloatingFrame
from tests.unit.expect import expect

LENGTH = 1.0
BEAM = Beam(LENGTH, CircularSection(1e-2), 1000.0, young_modulus=1e7, shear_modulus=4e6)
X = np.linspace(0.0, LENGTH, 11)


def builder():
    b = ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("base", RigidInertia(1.0, rotational_inertia=np.eye(3)))
    return b


def add_wing(b, basis, **options):
    return b.add_beam("wing", BEAM, parent="base", discretization=FloatingFrame(basis, **options))


def tabulated(root_offset=0.0, rotation_offset=0.0):
    """Two bending modes (along n and along a) tabulated at X; the second one is moved off the
    clamp by ``root_offset`` (displacement) or ``rotation_offset`` (rotation)."""
    d, r = np.zeros((X.size, 3, 2)), np.zeros((X.size, 3, 2))
    d[:, 1, 0], r[:, 2, 0] = X**2, 2.0 * X
    d[:, 2, 1], r[:, 1, 1] = X**2 + root_offset, -2.0 * X - rotation_offset
    return TabulatedModes(X, d, r, names=("clean", "offset"))


@pytest.mark.parametrize("basis", [CantileverModes(LENGTH), RitzPolynomials(LENGTH),
                                   TabulatedModes(X, np.zeros((X.size, 3, 0)),
                                                  np.zeros((X.size, 3, 0)))],
                         ids=["cantilever", "ritz", "tabulated"])
def test_empty_basis(basis):
    expect(ModelError, lambda: add_wing(builder(), basis), "basis", "at least one mode")


@pytest.mark.parametrize("offsets", [(0.01, 0.0), (0.0, 0.05)], ids=["displacement", "rotation"])
def test_mode_not_clamped_at_the_root(offsets):
    """Phi_d(0) != 0 or Phi_r(0) != 0: the error names the basis and the offending mode."""
    expect(ModelError, lambda: add_wing(builder(), tabulated(*offsets)), "basis", "'offset'",
           "clamped")


def test_clamped_tabulated_modes_are_accepted():
    """The same table without the offsets builds (so the checks above are not spurious)."""
    b = builder()
    add_wing(b, tabulated())
    model = b.build()
    assert model.joint_slice("wing.modes") == slice(0, 2)


@pytest.mark.parametrize("field", ["inertia_points", "load_points"])
@pytest.mark.parametrize("value", [0, -1, 2.5, "4"])
def test_quadrature_orders(field, value):
    expect(ModelError, lambda: FloatingFrame(CantileverModes(LENGTH, torsion=1), **{field: value}),
           field, "integer >= 1")


def test_basis_must_be_a_modal_basis():
    expect(ModelError, lambda: FloatingFrame("torsion"), "basis", "modal basis")


def test_floating_frame_beam_needs_a_rigid_parent():
    """parent=None would make the beam the reference body, which must be rigid in the FFA."""
    expect(ModelError, lambda: builder().add_beam(
        "wing", BEAM, discretization=FloatingFrame(CantileverModes(LENGTH, torsion=1))),
        "parent", "rigid parent")
    expect(ModelError, lambda: ModelBuilder().add_beam(
        "wing", BEAM, discretization=FloatingFrame(CantileverModes(LENGTH, torsion=1))),
        "parent")
    expect(ModelError, lambda: builder().add_beam(
        "wing", BEAM, parent="thorax", discretization=FloatingFrame(CantileverModes(LENGTH, torsion=1))),
        "parent", "thorax")


def test_failed_modal_beam_leaves_the_builder_usable():
    b = builder()
    expect(ModelError, lambda: add_wing(b, CantileverModes(LENGTH)), "basis")
    add_wing(b, CantileverModes(LENGTH, torsion=1, bending_n=1))
    model = b.build()
    assert model.nv == 2 and model.joint_names == ("wing.modes",)
    assert not model.joint_coordinates.any()


@pytest.mark.parametrize("counts, field", [({"torsion": -1}, "torsion"), ({"axial": 1.5}, "axial"),
                                           ({"bending_n": 7}, "bending_n")])
def test_cantilever_mode_counts(counts, field):
    expect(ModelError, lambda: CantileverModes(LENGTH, **counts), field)


def test_numerical_modes_count():
    expect(ModelError, lambda: NumericalModes(BEAM, 0), "count")


def test_tabulated_shapes_must_match():
    expect(ModelError, lambda: TabulatedModes(X, np.zeros((X.size, 3, 2)), np.zeros((X.size, 3, 1))),
           "Phi_d")


def test_modal_coordinates_cannot_be_imposed():
    b = builder()
    add_wing(b, CantileverModes(LENGTH, torsion=1))
    model = b.build()
    state = softloco.State.at_rest(model)
    expect(StateError, lambda: softloco.mixed_dynamics(model, state, imposed=np.ones(1, dtype=bool)),
           "imposed", "modal coordinates", "'wing'")


@pytest.mark.parametrize("case", ["decreasing", "nan"])
def test_tabulated_table_must_be_increasing_and_finite(case):
    d, r = np.zeros((X.size, 3, 1)), np.zeros((X.size, 3, 1))
    d[:, 1, 0], r[:, 2, 0] = X**2, 2.0 * X
    if case == "decreasing":
        expect(ModelError, lambda: TabulatedModes(X[::-1], d, r), "X")
    else:
        d[3, 1, 0] = np.nan
        expect(ModelError, lambda: TabulatedModes(X, d, r), "Phi_d")


def test_tabulated_table_must_cover_the_span():
    half = np.linspace(0.0, 0.5 * LENGTH, 11)
    d, r = np.zeros((half.size, 3, 1)), np.zeros((half.size, 3, 1))
    d[:, 1, 0], r[:, 2, 0] = half**2, 2.0 * half
    expect(ModelError, lambda: add_wing(builder(), TabulatedModes(half, d, r)), "basis")


def test_mode_deforming_a_constrained_strain():
    planar = Beam(LENGTH, CircularSection(1e-2), 1000.0, young_modulus=1e7, shear_modulus=4e6,
                  strains="planar-bending")
    expect(ModelError, lambda: builder().add_beam(
        "wing", planar, parent="base",
        discretization=FloatingFrame(CantileverModes(LENGTH, torsion=1, bending_n=1))),
        "torsion1")
