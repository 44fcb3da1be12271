"""Loads on every kind of body: the same load on a rigid body, a geometrically exact beam and a
floating-frame beam, and the bad inputs of the material-point layer.

References: a rigid elongated body and a straight geometrically exact beam whose segments move
as one carry the same material points with the same kinematics, so the same hydrodynamic wrench
and added inertia (to round-off); a stiffer and stiffer beam swims more and more like the rigid
body (the difference shrinks with the stiffness); a floating-frame wing with flat-plate added
mass flies like the geometrically exact wing with added mass, within the difference of the two
discretizations without it, and the added mass changes both alike.
"""

import numpy as np
import pytest

import softloco
from softloco.bodies import Beam, EllipticSection, GeometricallyExact
from softloco.bodies.gea import segment_inertia
from softloco.errors import ModelError
from softloco.loads import (
    ElongatedBodyHydrodynamics,
    GriddedFlow,
    QuasiSteadyAerodynamics,
    ResistiveDrag,
    UniformFlow,
)
from softloco.model import RigidInertia
from softloco.model.points import ElongatedBody, LiftingSurface, PointCloud
from softloco.scenarios import mav_hovering as mav

RHO = 1000.0
LENGTH = 0.2
SEGMENTS = 6
SECTION = EllipticSection(lambda X: 0.004 + 0.03 * X, 0.012)
FIN = RigidInertia(0.1, rotational_inertia=1e-4 * np.eye(3))


def beam(stiffness=1.0):
    return Beam(LENGTH, SECTION, density=RHO, stiffness=(1.0, 1.0, 1.0, 1.0, 1.0, stiffness),
                damping=(0.0, 0.0, 0.0, 0.0, 0.0, 0.01 * stiffness), strains="planar-bending")


def gea_model(stiffness=1.0):
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    builder.add_beam("fish", beam(stiffness), discretization=GeometricallyExact(
        segments=SEGMENTS, gauss_points=6))
    return builder.build()


def rigid_model():
    """The beam as one rigid body: its inertia integrated exactly (8 Gauss points integrate the
    cubic section integrands), and its sections as the body's material points (the same Gauss
    points as the beam's segments)."""
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    builder.add_base("head", segment_inertia(beam(), 0.0, LENGTH, 8),
                     points=ElongatedBody(LENGTH, SECTION, points=6, intervals=SEGMENTS))
    return builder.build()


def _Ad(g):
    """6x6 adjoint of the pose g (body to world), [v; w] twists."""
    R, p = g[:3, :3], g[:3, 3]
    hat = np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])
    out = np.zeros((6, 6))
    out[:3, :3], out[:3, 3:], out[3:, 3:] = R, hat @ R, R
    return out


def world_wrench(model, state, wrench):
    """Sum of body wrenches (body frames, about body origins), world axes about the origin."""
    poses = softloco.forward_kinematics(model, state).body_pose
    return sum(np.linalg.inv(_Ad(poses[j])).T @ wrench[j] for j in range(model.nb))


def world_inertia(model, state, added):
    poses = softloco.forward_kinematics(model, state).body_pose
    return sum(np.linalg.inv(_Ad(poses[j])).T @ added[j] @ np.linalg.inv(_Ad(poses[j]))
               for j in range(model.nb))


def moving(model, rng):
    """The base moving with a random twist, every joint at rest and straight."""
    pose = np.eye(4)
    pose[:3, :3] = np.linalg.qr(rng.normal(size=(3, 3)))[0] * np.array([1.0, 1.0, 1.0])
    if np.linalg.det(pose[:3, :3]) < 0:
        pose[:3, 0] *= -1.0
    pose[:3, 3] = rng.normal(0.0, 0.1, 3)
    return softloco.State(pose, rng.normal(0.0, 0.5, 6), np.zeros(model.nq), np.zeros(model.nv))


@pytest.mark.parametrize("make_load", [
    lambda: ElongatedBodyHydrodynamics("X", flow=UniformFlow((0.4, 0.1, -0.05)), fluid_density=RHO),
    lambda: ElongatedBodyHydrodynamics("X", flow=softloco.loads.KarmanVortexStreet(), wake=False),
    lambda: ResistiveDrag("X", flow=UniformFlow((0.4, 0.1, -0.05))),
])
def test_rigid_body_and_straight_beam_feel_the_same_load(make_load):
    """Same points, same kinematics: the same wrench and added inertia (measured ~1e-16
    relative), for the flow terms, the derived couple and the wake alike."""
    rng = np.random.default_rng(3)
    gea, rigid = gea_model(), rigid_model()
    for _ in range(3):
        state = moving(gea, rng)
        rigid_state = softloco.State(state.base_pose, state.base_twist, np.zeros(rigid.nq),
                                     np.zeros(rigid.nv))
        results = []
        for model, st, name in ((gea, state, "fish"), (rigid, rigid_state, "head")):
            load = make_load()
            load.body = name
            k = softloco.forward_kinematics(model, st)
            wrench, added, _, _ = load.wrenches(0.3, model, k.body_pose, k.body_twist, st.q, st.dq)
            results.append((world_wrench(model, st, wrench),
                            None if added is None else world_inertia(model, st, added)))
        (w_gea, a_gea), (w_rigid, a_rigid) = results
        assert np.abs(w_gea - w_rigid).max() <= 1e-13 * np.abs(w_gea).max()
        if a_gea is not None:
            assert np.abs(a_gea - a_rigid).max() <= 1e-13 * np.abs(a_gea).max()


def _total(model, state, load):
    """World wrench (6,) and added inertia (6, 6) of ``load`` on all bodies, about the origin."""
    k = softloco.forward_kinematics(model, state)
    wrench, added, _, _ = load.wrenches(0.2, model, k.body_pose, k.body_twist, state.q, state.dq)
    return (world_wrench(model, state, wrench),
            None if added is None else world_inertia(model, state, added))


def _hub_with(add):
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    builder.add_base("hub", RigidInertia(0.01, rotational_inertia=1e-5 * np.eye(3)))
    add(builder)
    return builder.build()


def test_floating_frame_beam_at_rest_shape_feels_what_the_rigid_body_feels():
    """A floating-frame beam with its modes at rest (r = dr = 0) and a rigid body with the same
    sections (6 Gauss points over the length): the same hydrodynamic wrench and body added
    inertia (the modal blocks come on top), measured ~1e-16 relative."""
    from softloco.bodies import CantileverModes, FloatingFrame

    modal = _hub_with(lambda b: b.add_beam("fish", beam(), parent="hub", discretization=
                      FloatingFrame(CantileverModes(LENGTH, bending_n=2), load_points=6)))
    rigid = _hub_with(lambda b: b.add_body(
        "head", "hub", softloco.FixedJoint(), FIN,
        points=ElongatedBody(LENGTH, SECTION, points=6)))
    rng = np.random.default_rng(11)
    for _ in range(3):
        state = moving(modal, rng)
        rigid_state = softloco.State(state.base_pose, state.base_twist, np.zeros(rigid.nq),
                                     np.zeros(rigid.nv))
        flow = UniformFlow((0.3, -0.1, 0.05))
        w_modal, a_modal = _total(modal, state, ElongatedBodyHydrodynamics("fish", flow))
        w_rigid, a_rigid = _total(rigid, rigid_state, ElongatedBodyHydrodynamics("head", flow))
        assert np.abs(w_modal - w_rigid).max() <= 1e-13 * np.abs(w_rigid).max()
        assert np.abs(a_modal - a_rigid).max() <= 1e-13 * np.abs(a_rigid).max()


def test_rigid_plate_and_straight_wing_feel_the_same_aerodynamics():
    """A rigid LiftingSurface (its chord declared with it) and a straight geometrically exact
    wing of the same chord, with rotational lift, added mass and a wind: the same wrench and
    added inertia (measured ~1e-16 relative)."""
    span, chord, segments = 0.05, 0.02, 4
    wing = Beam(span, EllipticSection(0.004, 0.0005), density=500.0,
                stiffness=(1.0,) * 6, strains="torsion")
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    builder.add_beam("wing", wing, discretization=GeometricallyExact(segments=segments))
    gea = builder.build()
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    builder.add_base("plate", segment_inertia(wing, 0.0, span, 8),
                     points=LiftingSurface(span, chord, points=6, intervals=segments))
    plate = builder.build()
    options = dict(added_mass=True, rotational=True, wind=(0.5, -0.3, 0.2))
    rng = np.random.default_rng(12)
    for _ in range(3):
        state = moving(gea, rng)
        state = softloco.State(state.base_pose, 20.0 * state.base_twist, state.q, state.dq)
        plate_state = softloco.State(state.base_pose, state.base_twist, np.zeros(0), np.zeros(0))
        w_gea, a_gea = _total(gea, state, QuasiSteadyAerodynamics("wing", chord, **options))
        w_plate, a_plate = _total(plate, plate_state, QuasiSteadyAerodynamics("plate", **options))
        assert np.abs(w_gea - w_plate).max() <= 1e-13 * np.abs(w_gea).max()
        assert np.abs(a_gea - a_plate).max() <= 1e-13 * np.abs(a_gea).max()


def test_stiffer_beams_swim_like_the_rigid_body():
    """A body thrown sideways and spinning across a stream (the Munk moment and the wake turn
    it, the spin bends a beam): the nose's pose after 0.1 s approaches the rigid body's as the
    bending stiffness grows as 1/stiffness (measured 6.0e-6, 6.0e-8, 6.0e-10 for EI = 0.1, 10,
    1000 N m^2, the rigid body moving by 3.7 cm), and the rigid body does move."""
    flow = UniformFlow((0.3, 0.2, 0.0))
    rigid = rigid_model()
    pose = np.eye(4)
    pose[:3, :3] = softloco.spatial.lie.exp_so3(np.array([0.0, 0.0, 0.6]))

    def nose(model, body):
        state = softloco.State(pose, np.array([0.3, 0.2, 0.0, 0.0, 0.0, 2.0]),
                               np.zeros(model.nq), np.zeros(model.nv))
        trajectory = softloco.simulate(model, state, 0.1, method="radau", rtol=1e-8, atol=1e-11,
                                       samples=2, loads=[ElongatedBodyHydrodynamics(body, flow)])
        return trajectory.base_pose[-1]

    reference = nose(rigid, "head")
    assert np.linalg.norm(reference[:3, 3]) > 1e-2
    gaps = [np.abs(nose(gea_model(k), "fish") - reference).max() for k in (1e-1, 1e1, 1e3)]
    assert gaps[1] < gaps[0] / 50.0 and gaps[2] < gaps[1] / 50.0


def test_floating_frame_wing_with_added_mass_converges_to_the_geometrically_exact_one():
    """The calibrated MAV, 2 cycles, with flat-plate added mass (on the modes of the
    floating-frame wings, on the segments of the geometrically exact ones). The added mass
    changes the flight a lot (twist lag 78 -> 31 deg, the mean lift of 5.3 mN changes sign), so
    one torsion mode no longer suffices: with 1, 2 and 3 modes the floating-frame wing's mean
    lift goes -1.46, -1.68, -1.90 mN, towards the geometrically exact wing's -1.94 (20
    segments; -1.93 with 40), and its twist lag to within 0.1 deg. Asserted: 3 modes agree with
    20 segments to 5 % in lift and 0.5 deg in lag, and closer than 1 mode does."""
    runs = {name: mav.run("calibrated", cycles=2, added_mass=True, **options).metrics
            for name, options in (("ffa1", dict(torsion_modes=1)), ("ffa3", dict(torsion_modes=3)),
                                  ("gea", dict(wing_model="gea", segments=20)))}
    lift = {name: run["mean_lift_N"] for name, run in runs.items()}
    lag = {name: run["twist_phase_lag_deg"] for name, run in runs.items()}
    assert abs(lift["ffa3"] - lift["gea"]) < 0.05 * abs(lift["gea"])
    assert abs(lift["ffa3"] - lift["gea"]) < abs(lift["ffa1"] - lift["gea"])
    assert abs(lag["ffa3"] - lag["gea"]) < 0.5
    plain = mav.run("calibrated", cycles=2, wing_model="gea", segments=20).metrics
    assert abs(plain["twist_phase_lag_deg"] - lag["gea"]) > 20.0     # the added mass matters


# --------------------------------------------------------------------------------------------
# Bad input
# --------------------------------------------------------------------------------------------

def test_load_on_a_body_without_points_names_it():
    builder = softloco.ModelBuilder()
    builder.add_base("hull", RigidInertia(1.0, rotational_inertia=np.eye(3) * 1e-2))
    model = builder.build()
    with pytest.raises(ModelError, match=r"^body = 'hull': has no material points"):
        softloco.simulate(model, softloco.State.at_rest(model), 0.01,
                          loads=[ElongatedBodyHydrodynamics("hull")])


@pytest.mark.parametrize("weights", [[1.0, 0.0], [1.0, -2.0], [np.nan, 1.0]])
def test_point_cloud_with_bad_weights_is_refused(weights):
    builder = softloco.ModelBuilder()
    builder.add_base("hull", RigidInertia(1.0, rotational_inertia=np.eye(3) * 1e-2))
    with pytest.raises(ModelError, match=r"^weights of the points of (body )?'fin'"):
        builder.add_body("fin", "hull", softloco.FixedJoint(), FIN,
                         points=PointCloud([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]], weights))
    assert "fin" not in builder.build().body_names       # the failed call left nothing behind


def test_elongated_body_with_bad_length_is_refused():
    builder = softloco.ModelBuilder()
    builder.add_base("hull", RigidInertia(1.0, rotational_inertia=np.eye(3) * 1e-2))
    with pytest.raises(ModelError, match=r"^length of the points of body 'fin'"):
        builder.add_body("fin", "hull", softloco.FixedJoint(), FIN,
                         points=ElongatedBody(-0.1, SECTION))


def test_flow_left_behind_names_the_body_and_keeps_the_samples():
    """A gridded flow without a fill: the beam swims out of the grid; the run stops with a
    ModelError naming the flow of the load on the beam, and keeps what it computed."""
    x = np.linspace(-0.05, 0.3, 8)
    y = np.linspace(-0.1, 0.1, 6)
    velocity = np.zeros((x.size, y.size, 2))
    velocity[..., 0] = 1.0
    flow = GriddedFlow(x, y, velocity)
    model = gea_model()
    state = softloco.State(np.eye(4), np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
                           np.zeros(model.nq), np.zeros(model.nv))
    with pytest.raises(ModelError, match=r"^flow of the load on 'fish' = 'GriddedFlow': "
                                         r"material point \d+ of 'fish' is outside") as caught:
        softloco.simulate(model, state, 0.2, samples=21,
                          loads=[ElongatedBodyHydrodynamics("fish", flow)])
    assert caught.value.trajectory.time.size > 1
