"""Three-dimensional large deflections with bending and twist coupled, against an independent
Kirchhoff-rod solution (``beams.kirchhoff_rod``: scipy's solve_bvp on the rod equations written
from scratch), and the Reissner beam tending to the Kirchhoff beam as the shear stiffness grows.

Stiffnesses ``(GJ, EI_n, EI_a) = (0.7, 1.0, 1.5) N m^2`` (all different, so that twist and the
two bendings couple non-trivially); inextensible, unshearable in softloco through the preset
``inextensible-kirchhoff`` (the axial and shear stiffness entries are then unused).
"""

import numpy as np
import pytest

from softloco.bodies import Beam, CircularSection, beam_shape
from softloco.dynamics.statics import solve_statics
from softloco.loads import TipLoad

from .beams import cantilever, convergence_order, kirchhoff_rod

LENGTH = 1.0
RADIUS = 1e-3
TWIST_BENDING = (0.7, 1.0, 1.5)
SIZES = (12, 25, 50)
QUARTER = np.pi / (2.0 * LENGTH)          # rest curvature K3 of a quarter-circle cantilever


def beam(rest, strains="inextensible-kirchhoff", axial=1e4, shear=1e4):
    return Beam(LENGTH, CircularSection(RADIUS), 1.0 / (np.pi * RADIUS**2),
                stiffness=(axial, shear, shear) + TWIST_BENDING, strains=strains,
                rest_strain=rest)


def _tip_errors(make_model, loads, reference):
    errors = []
    for N in SIZES:
        model = make_model(N)
        result = solve_statics(model, loads)
        tip = beam_shape(model, result.state, "rod").positions[-1]
        errors.append(np.linalg.norm(tip - reference))
    return np.array(errors)


def test_quarter_circle_under_an_out_of_plane_tip_load():
    """Quarter circle in the plane (s, n) = world (x, y), dead tip load along -z: the load bends
    it out of plane (K2) and twists it (K1); the tip moves ~0.4 l out of plane."""
    force = (0.0, 0.0, -1.5)
    sol = kirchhoff_rod(LENGTH, TWIST_BENDING, tip_force=force, rest_curvature=(0, 0, QUARTER))
    reference = sol.y[:3, -1]
    assert reference[2] < -0.3 * LENGTH
    errors = _tip_errors(lambda N: cantilever(beam((1, 0, 0, 0, 0, QUARTER)), N),
                         [TipLoad("rod", force + (0.0, 0.0, 0.0))], reference)
    # measured: 9.8e-4, 2.2e-4, 5.5e-5 l; order 2.01
    assert errors[-1] < 5e-3 * LENGTH, errors
    order = convergence_order(SIZES, errors)
    assert order > 1.7, (order, errors)


def test_helix_under_gravity():
    """A pre-twisted, pre-curved beam (rest K1 = pi, K3 = 2 pi: about a helical turn) sagging
    under its own weight (q l^3 / EI_n = 2), gravity in the model."""
    weight = 2.0
    rest = (np.pi, 0.0, 2.0 * np.pi)
    sol = kirchhoff_rod(LENGTH, TWIST_BENDING, distributed_force=(0.0, 0.0, -weight),
                        rest_curvature=rest)
    unloaded = kirchhoff_rod(LENGTH, TWIST_BENDING, rest_curvature=rest)
    reference = sol.y[:3, -1]
    assert np.linalg.norm(reference - unloaded.y[:3, -1]) > 0.01 * LENGTH
    errors = _tip_errors(
        lambda N: cantilever(beam((1.0, 0.0, 0.0) + rest), N, gravity=(0.0, 0.0, -weight)),
        [], reference)
    # measured: 1.9e-3, 4.1e-4, 1.0e-4 l; order 2.04
    assert errors[-1] < 5e-3 * LENGTH, errors
    order = convergence_order(SIZES, errors)
    assert order > 1.7, (order, errors)


def test_reissner_tends_to_kirchhoff_as_shear_stiffness_grows():
    """Same extensible beam, shear free (Reissner) or not (Kirchhoff): the tip difference is the
    shear deflection, of order F l / (GA), and shrinks like 1 / GA."""
    force = (0.0, 0.0, -1.5)
    loads = [TipLoad("rod", force + (0.0, 0.0, 0.0))]
    shears = np.array([1e2, 1e3, 1e4])
    rest = (1, 0, 0, 0, 0, QUARTER)
    differences = []
    for GA in shears:
        tips = []
        for strains in ("kirchhoff", "reissner"):
            model = cantilever(beam(rest, strains=strains, axial=1e3, shear=GA), 20)
            result = solve_statics(model, loads)
            tips.append(beam_shape(model, result.state, "rod").positions[-1])
        differences.append(np.linalg.norm(tips[1] - tips[0]))
    differences = np.array(differences)
    slope = np.polyfit(np.log(shears), np.log(differences), 1)[0]
    assert slope == pytest.approx(-1.0, abs=0.05), (slope, differences)   # measured -1.000
    # magnitude: the shear strain ~ |F| / GA over the length l
    scale = np.linalg.norm(force) * LENGTH / shears
    assert np.all((differences > 0.2 * scale) & (differences < 2.0 * scale)), differences / scale


def test_tip_frame_of_a_precurved_beam_at_rest():
    errors = []
    for N in (10, 20, 40):
        model = cantilever(beam((1, 0, 0, 0, 0, QUARTER)), N)
        result = solve_statics(model)
        frame = beam_shape(model, result.state, "rod").frames[-1][:3, :3]
        # exact rest tip frame: rotated by kappa l = pi / 2 about a (world z)
        tangent_angle = np.arctan2(frame[1, 0], frame[0, 0])
        errors.append(abs(tangent_angle - QUARTER * LENGTH))
    # every joint carries the exact integral of the rest curvature over its interval and the
    # free tip its last half segment's, so the rest tip frame is exact at any N
    assert max(errors) < 1e-12, errors
