"""One readout of section poses for both beam discretizations (``softloco.bodies.beam_shape``):
a floating-frame beam's sections against the closed form of its analytic torsion mode, and the
same beam as a geometrically exact chain agreeing with it at rest and under a uniform twist."""

import math

import numpy as np
import pytest

import softloco
from softloco.bodies import (
    Beam,
    CantileverModes,
    CircularSection,
    FloatingFrame,
    GeometricallyExact,
    beam_root_frame,
    beam_shape,
)
from softloco.errors import ModelError
from softloco.spatial.lie import exp_so3

LENGTH = 0.2
PLACEMENT = softloco.translation((0.01, 0.02, 0.03)) @ np.block(
    [[exp_so3(np.array([0.3, -0.2, 0.5])), np.zeros((3, 1))], [np.zeros((1, 3)), np.ones((1, 1))]])


def model_with(discretization):
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("hub", softloco.RigidInertia(0.1, rotational_inertia=1e-4 * np.eye(3)))
    beam = Beam(LENGTH, CircularSection(0.004), 1100.0, young_modulus=3e6, shear_modulus=1e6,
                strains="torsion")
    b.add_beam("edge", beam, parent="hub", placement=PLACEMENT, discretization=discretization)
    return b.build()


def test_modal_sections_follow_the_torsion_mode():
    """theta(X) = r sin(pi X / 2l) about the span; the centre line stays straight."""
    model = model_with(FloatingFrame(CantileverModes(LENGTH, torsion=1)))
    r = 0.4
    state = softloco.State(np.eye(4), np.zeros(6), np.array([r]), np.zeros(1))
    X = np.linspace(0.0, LENGTH, 7)
    shape = beam_shape(model, state, "edge", X)
    root = beam_root_frame(model, state, "edge")
    np.testing.assert_allclose(root, PLACEMENT, atol=1e-15)
    for x, frame in zip(X, shape.frames, strict=True):
        relative = np.linalg.inv(root) @ frame
        np.testing.assert_allclose(relative[:3, 3], [x, 0.0, 0.0], atol=1e-15)
        angle = r * math.sin(math.pi * x / (2 * LENGTH))
        np.testing.assert_allclose(relative[:3, :3], exp_so3(np.array([angle, 0.0, 0.0])),
                                   atol=1e-15)
    assert beam_shape(model, state, "edge").X[-1] == pytest.approx(LENGTH)


def test_both_discretizations_agree_at_rest_and_under_a_uniform_twist():
    """A uniform torsion strain k on the 8-segment chain twists its free tip by k (l - h/2) (the
    root node stands for [0, h/2], a free tip's last half segment carries no joint); the modal
    beam's single sine mode with r = k (l - h/2) has the same tip section."""
    segments = 8
    gea = model_with(GeometricallyExact(segments=segments))
    ffa = model_with(FloatingFrame(CantileverModes(LENGTH, torsion=1)))
    k = 1.5
    twist = k * LENGTH * (1 - 0.5 / segments)
    states = (softloco.State(np.eye(4), np.zeros(6), np.full(gea.nq, k), np.zeros(gea.nv)),
              softloco.State(np.eye(4), np.zeros(6), np.array([twist]), np.zeros(1)))
    tips = []
    for model, state in zip((gea, ffa), states, strict=True):
        rest = softloco.State(np.eye(4), np.zeros(6), np.zeros(model.nq), np.zeros(model.nv))
        np.testing.assert_allclose(beam_shape(model, rest, "edge", [LENGTH]).frames[0],
                                   PLACEMENT @ softloco.translation((LENGTH, 0, 0)), atol=1e-15)
        tip = beam_shape(model, state, "edge", [LENGTH]).frames[0]
        tips.append(np.linalg.inv(beam_root_frame(model, state, "edge")) @ tip)
    np.testing.assert_allclose(tips[0], tips[1], atol=1e-12)
    np.testing.assert_allclose(tips[0][:3, :3], exp_so3(np.array([twist, 0, 0])), atol=1e-12)


def test_bad_abscissae_and_names_are_refused():
    model = model_with(FloatingFrame(CantileverModes(LENGTH, torsion=1)))
    state = softloco.State(np.eye(4), np.zeros(6), np.zeros(1), np.zeros(1))
    with pytest.raises(ModelError, match="X"):
        beam_shape(model, state, "edge", [LENGTH * 1.5])
    with pytest.raises(ModelError, match="X"):
        beam_shape(model, state, "edge", [math.nan])
    with pytest.raises(ModelError, match="beam"):
        beam_shape(model, state, "hub")


def test_series_equal_the_single_state_readout():
    """beam_shape_series gives, sample by sample, beam_shape's frames (world) and those frames
    in the root clamp frame (relative), for both discretizations; beam_length is the rest
    length of either."""
    rng = np.random.default_rng(5)
    for discretization in (GeometricallyExact(segments=6), FloatingFrame(CantileverModes(LENGTH, torsion=1))):
        model = model_with(discretization)
        assert softloco.bodies.beam_length(model, "edge") == LENGTH
        base = PLACEMENT.copy()
        trajectory = softloco.simulate(
            model, softloco.State(base, rng.normal(0, 0.3, 6), rng.normal(0, 0.5, model.nq),
                                  rng.normal(0, 0.5, model.nv)), 0.002, samples=3, progress=False)
        X = np.array([0.0, 0.07, LENGTH])
        X_out, world = softloco.bodies.beam_shape_series(model, trajectory, "edge", X)
        _, relative = softloco.bodies.beam_shape_series(model, trajectory, "edge", X, relative=True)
        np.testing.assert_array_equal(X_out, X)
        for i in range(len(trajectory)):
            state = trajectory.state(i)
            np.testing.assert_allclose(world[i], beam_shape(model, state, "edge", X).frames, atol=1e-14)
            np.testing.assert_allclose(beam_root_frame(model, state, "edge") @ relative[i], world[i],
                                       atol=1e-14)
