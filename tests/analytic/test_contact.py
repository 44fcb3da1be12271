"""Ground contact (softloco.loads.contact) against closed forms.

References: a block on an inclined plane sticks below the friction angle (it creeps at the
regularized law's closed-form velocity, ~1e-5 of a slipping speed) and slides above it with
the acceleration g (sin a - mu cos a); a beam resting on a plane carries its weight (total
normal force = m g to 1e-6) and sinks by (weight per length) / k; a cylinder on a slope rolls
with (2/3) g sin a when mu_s >= tan(a) / 3 and slides with g (sin a - mu cos a) otherwise; a
rod sliding down a slope across its axis with anisotropic friction drifts in the direction of
the closed form of its steady sliding. Bad input names its field.
"""

import math
import re

import numpy as np
import pytest

import softloco
from softloco.bodies import Beam, CircularSection, GeometricallyExact
from softloco.errors import ModelError
from softloco.loads import DistributedLoad, GroundContact
from softloco.loads.contact import contact_parameters
from softloco.model import RigidInertia
from softloco.model.points import ElongatedBody, PointCloud

G = 9.81


def incline(alpha):
    """(normal, downhill, uphill rotation) of a plane through the origin tilted by alpha about
    world y: N = (-sin a, 0, cos a), downhill d = (-cos a, 0, -sin a); the rotation whose x is
    uphill, y is world y and z is N."""
    N = np.array([-math.sin(alpha), 0.0, math.cos(alpha)])
    uphill = np.array([math.cos(alpha), 0.0, math.sin(alpha)])
    return N, -uphill, np.column_stack([uphill, [0.0, 1.0, 0.0], N])


def run(model, pose, loads, duration, samples=11, twist=None, **options):
    state = softloco.State(base_pose=pose, base_twist=np.zeros(6) if twist is None else twist,
                           q=np.zeros(model.nq), dq=np.zeros(model.nv))
    settings = {"method": "radau", "rtol": 1e-8, "atol": 1e-11, **options}
    trajectory = softloco.simulate(model, state, duration, loads=loads, samples=samples,
                                   **settings)
    assert trajectory.status == "completed", trajectory.message
    return trajectory


MASS, K_POINT = 1.0, 1e5          # block: 1 kg on four corner points, N/m each


def block_run(alpha, mu, static, duration):
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, -G))
    corners = [(x, y, 0.0) for x in (-0.05, 0.05) for y in (-0.05, 0.05)]
    builder.add_base("block", RigidInertia(MASS, rotational_inertia=1e-3 * np.eye(3)),
                     points=PointCloud(corners, np.ones(4)))
    model = builder.build()
    N, downhill, rotation = incline(alpha)
    pose = np.eye(4)
    pose[:3, :3] = rotation
    pose[:3, 3] = -MASS * G * math.cos(alpha) / (4 * K_POINT) * N    # resting penetration
    contact = GroundContact("block", stiffness=K_POINT, damping=2.0 * math.sqrt(K_POINT * 0.25),
                            friction=mu, static_friction=static, normal=N, slip_velocity=1e-5,
                            stribeck_velocity=1e-3)
    trajectory = run(model, pose, [contact], duration)
    travel = (trajectory.base_pose[:, :3, 3] - pose[:3, 3]) @ downhill
    return trajectory, travel


def test_block_slides_above_the_friction_angle_with_g_sin_minus_mu_cos():
    alpha, mu = math.radians(30.0), 0.3
    trajectory, travel = block_run(alpha, mu, mu, 1.0)
    t = trajectory.time
    expected = 0.5 * G * (math.sin(alpha) - mu * math.cos(alpha)) * t**2
    # after the first instants (the contact settles within ~10 ms) the travel is the parabola
    acceleration = np.polyfit(t[2:], travel[2:], 2)[0] * 2.0
    assert acceleration == pytest.approx(G * (math.sin(alpha) - mu * math.cos(alpha)), rel=1e-3)
    assert travel[-1] == pytest.approx(expected[-1], rel=1e-3)


def test_block_sticks_below_the_friction_angle():
    alpha, mu_k, mu_s = math.radians(20.0), 0.3, 0.5       # tan 20 deg = 0.36 in (0.3, 0.5)
    trajectory, travel = block_run(alpha, mu_k, mu_s, 1.0)
    x = math.tan(alpha) / mu_s
    creep = 1e-5 * x / math.sqrt(1.0 - x * x)              # the regularized law's creep, m/s
    sliding = 0.5 * G * (math.sin(alpha) - mu_k * math.cos(alpha))   # a kinetic slide's travel
    assert abs(travel[-1]) < 2.0 * creep * 1.0
    assert abs(travel[-1]) < 1e-4 * sliding


def resting_beam(segments=8, gauss_points=3):
    """A free 3-D Kirchhoff beam (0.5 m, radius 0.01 m, steel-like stiffness) on the ground
    z = 0, released at rest at its resting penetration; its contact."""
    beam = Beam(0.5, CircularSection(0.01), density=1000.0, young_modulus=1e7,
                shear_modulus=5e6, strains="kirchhoff")
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, -G))
    builder.add_beam("rod", beam, discretization=GeometricallyExact(
        segments=segments, gauss_points=gauss_points))
    model = builder.build()
    weight_density = 1000.0 * math.pi * 0.01**2 * G               # N/m
    stiffness, damping = contact_parameters(
        weight_density, 1e-4, 1.0, 1000.0 * math.pi * 0.01**2)
    contact = GroundContact("rod", stiffness=stiffness, damping=damping, friction=0.5)
    pose = np.eye(4)
    pose[2, 3] = 0.01 - 1e-4
    return model, pose, contact, weight_density


def test_beam_resting_on_the_ground_carries_its_weight_and_sinks_by_w_over_k():
    model, pose, contact, weight_density = resting_beam()
    pose[2, 3] += 2e-5                             # released slightly above its rest
    trajectory = run(model, pose, [contact], 0.3, samples=4, rtol=1e-8, atol=1e-12)
    report = contact.report(trajectory.time[-1], model,
                            *_body_motion(model, trajectory.state(len(trajectory) - 1)))
    weight = model.total_mass * G
    assert report["rod.normal_force"] == pytest.approx(weight, rel=1e-6)
    np.testing.assert_allclose(report["rod.penetration"], weight_density / contact.stiffness,
                               rtol=1e-6)
    np.testing.assert_allclose(report["rod.contact_force"][:2], 0.0, atol=1e-9 * weight)


def _body_motion(model, state):
    """(poses, body twists, q, dq) of ``state``: what a load's report reads."""
    from softloco.dynamics.kinematics import forward_kinematics

    kinematics = forward_kinematics(model, state)
    return kinematics.body_pose, kinematics.body_twist, state.q, state.dq


CYLINDER_R, CYLINDER_L, CYLINDER_RHO = 0.05, 0.2, 1000.0


def cylinder_run(alpha, mu, duration=0.5):
    """A solid cylinder on a slope, its axis horizontal (world y); travel down the slope."""
    mass = CYLINDER_RHO * math.pi * CYLINDER_R**2 * CYLINDER_L
    axial = 0.5 * mass * CYLINDER_R**2
    transverse = mass * (3.0 * CYLINDER_R**2 + CYLINDER_L**2) / 12.0
    frame = np.eye(4)
    frame[0, 3] = -0.5 * CYLINDER_L
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, -G))
    builder.add_base("cylinder", RigidInertia(mass, rotational_inertia=np.diag(
        [axial, transverse, transverse])), points=ElongatedBody(
            CYLINDER_L, CircularSection(CYLINDER_R), frame=frame, points=4))
    model = builder.build()
    N, downhill, _ = incline(alpha)
    weight_density = mass * G * math.cos(alpha) / CYLINDER_L
    stiffness, damping = contact_parameters(
        weight_density, 1e-5, 1.0, mass / CYLINDER_L)
    contact = GroundContact("cylinder", stiffness=stiffness, damping=damping, friction=mu,
                            normal=N, slip_velocity=1e-5)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([[0.0, 1.0, 0.0], downhill, N])
    pose[:3, 3] = (CYLINDER_R - weight_density / stiffness) * N
    trajectory = run(model, pose, [contact], duration)
    return trajectory, (trajectory.base_pose[:, :3, 3] - pose[:3, 3]) @ downhill


@pytest.mark.parametrize("mu, factor", [(0.5, None), (0.1, 0.1)])
def test_cylinder_rolls_with_two_thirds_g_sin_or_slides(mu, factor):
    """mu >= tan(a) / 3: rolling, a = (2/3) g sin a; below: sliding, g (sin a - mu cos a)."""
    alpha = math.radians(30.0)
    trajectory, travel = cylinder_run(alpha, mu)
    expected = (2.0 / 3.0 * G * math.sin(alpha) if factor is None
                else G * (math.sin(alpha) - mu * math.cos(alpha)))
    acceleration = np.polyfit(trajectory.time[2:], travel[2:], 2)[0] * 2.0
    assert acceleration == pytest.approx(expected, rel=1e-3)


def drift_angle(theta, mu_axial, mu_lateral):
    """Angle phi from the axis of the steady sliding of a rod pushed at theta from its axis
    (its weight W balanced by the push's magnitude W sqrt((mu_t cos phi)^2 + (mu_l sin phi)^2)):
    ``tan phi = (mu_t / mu_l) tan theta``."""
    return math.atan(mu_axial / mu_lateral * math.tan(theta))


def test_pushed_rod_drifts_in_the_direction_of_its_anisotropic_friction():
    """A rod on flat ground touching it along its lowest line (points of a cloud there: no
    lever arm, so it slides and does not roll), axial and lateral kinetic coefficients mu_t,
    mu_l, pushed at theta from its axis by the force that sliding balances: launched along
    the push, it turns to the steady drift direction of the closed form and keeps it."""
    mu_t, mu_l, theta = 0.2, 0.6, math.radians(50.0)
    phi = drift_angle(theta, mu_t, mu_l)
    length, radius, count = 0.5, 0.01, 8
    mass = 1000.0 * math.pi * radius**2 * length
    X = (np.arange(count) + 0.5) / count * length - 0.5 * length
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, -G))
    builder.add_base("rod", RigidInertia(mass, rotational_inertia=np.diag(
        [0.5 * mass * radius**2, mass * length**2 / 12.0, mass * length**2 / 12.0])),
        points=PointCloud(np.stack([X, 0.0 * X, 0.0 * X], axis=1),
                          np.full(count, length / count)))
    model = builder.build()
    weight = mass * G
    stiffness, damping = contact_parameters(weight / length, 1e-5, 1.0, mass / length)
    contact = GroundContact("rod", stiffness=stiffness, damping=damping,
                            friction=(mu_t, mu_t, mu_l), slip_velocity=1e-6)
    push = weight * math.hypot(mu_t * math.cos(phi), mu_l * math.sin(phi))
    density = np.zeros(6)
    density[:2] = push / length * np.array([math.cos(theta), math.sin(theta)])
    pose = np.eye(4)
    pose[2, 3] = -weight / length / stiffness
    twist = np.zeros(6)
    twist[:2] = 0.2 * np.array([math.cos(theta), math.sin(theta)])   # launched along the push
    trajectory = run(model, pose, [contact, DistributedLoad("rod", density)], 1.0, twist=twist)
    velocity = np.einsum("nij,nj->ni", trajectory.base_pose[:, :3, :3],
                         trajectory.base_twist[:, :3])
    angle = np.arctan2(velocity[:, 1], velocity[:, 0])
    assert angle[-1] == pytest.approx(phi, abs=1e-4)
    assert np.linalg.norm(velocity[-1]) > 0.01                      # still sliding
    np.testing.assert_allclose(trajectory.base_twist[-1, 3:], 0.0, atol=1e-9)


@pytest.mark.parametrize("options, field", [
    ({"friction": -0.1}, "friction"),
    ({"friction": (0.1, -0.2, 0.3)}, "friction[1]"),
    ({"static_friction": -1.0}, "static_friction"),
    ({"normal": (0.0, 0.0, 0.0)}, "normal"),
    ({"stiffness": "stiff"}, "stiffness"),
    ({"stiffness": math.nan}, "stiffness"),
    ({"damping": -1.0}, "damping"),
    ({"slip_velocity": 0.0}, "slip_velocity"),
])
def test_bad_contact_input_names_the_field(options, field):
    arguments = {"body": "rod", "stiffness": 1e4, **options}
    with pytest.raises(ModelError, match=rf"^{re.escape(field)} = "):
        GroundContact(**arguments)


def _tilted(model, tilt, height):
    """The state of ``model`` at rest, its base rotated by ``tilt`` about world y (the line
    going down along +x) at ``height``."""
    pose = np.eye(4)
    c, s = math.cos(tilt), math.sin(tilt)
    pose[:3, :3] = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
    pose[2, 3] = height
    return softloco.State(pose, np.zeros(6), np.zeros(model.nq), np.zeros(model.nv))


def test_every_kind_of_body_feels_the_closed_form_normal_force():
    """A straight line of circular sections (radius r, length L) tilted by beta and pressed
    into the ground: the penetration is linear, delta(X) = r cos(beta) - z0 + X sin(beta), so
    the normal force is k L (r cos(beta) - z0 + L sin(beta) / 2) exactly (Gauss points): on a
    rigid body, a geometrically exact beam and a floating-frame beam (modes at rest)."""
    from softloco.bodies import CantileverModes, FloatingFrame

    length, radius, k, beta, z0 = 0.4, 0.02, 1e5, 0.02, 0.015
    section = CircularSection(radius)
    beam = Beam(length, section, density=1000.0, young_modulus=1e6, shear_modulus=4e5,
                strains="kirchhoff")
    hub = RigidInertia(0.01, rotational_inertia=1e-5 * np.eye(3))
    builders = {
        "rigid": lambda b: b.add_base("rod", hub, points=ElongatedBody(length, section,
                                                                       points=3, intervals=4)),
        "gea": lambda b: b.add_beam("rod", beam, discretization=GeometricallyExact(segments=4)),
        "ffa": lambda b: (b.add_base("hub", hub), b.add_beam(
            "rod", beam, parent="hub", discretization=FloatingFrame(
                CantileverModes(length, bending_n=2), load_points=6))),
    }
    expected = k * length * (radius * math.cos(beta) - z0 + 0.5 * length * math.sin(beta))
    for kind, add in builders.items():
        builder = softloco.ModelBuilder(gravity=(0.0, 0.0, -G))
        add(builder)
        model = builder.build()
        contact = GroundContact("rod", stiffness=k, friction=0.3)
        report = contact.report(0.0, model, *_body_motion(model, _tilted(model, beta, z0)))
        assert report["rod.normal_force"] == pytest.approx(expected, rel=1e-12), kind


def test_model_file_contact_errors_name_the_key():
    from softloco.io.modelfile import loads_model_file
    from softloco.scenarios.files import scenario_file

    text = scenario_file("continuum-snake").read_text()
    bad = text.replace("friction = [0.25492905324448206,", "friction = [-0.25,")
    with pytest.raises(ModelError, match=r"friction\[0\] = -0.25: must be a finite number >= 0"):
        loads_model_file(bad)
    with pytest.raises(ModelError, match=r"stiffness"):
        loads_model_file(text.replace("stiffness = 2e5", 'stiffness = "stiff"'))
    with pytest.raises(ModelError, match=r"normal = \[0\.0, 0\.0, 0\.0\]"):
        loads_model_file(text.replace("normal = [0.0, 1.0, 0.0]", "normal = [0.0, 0.0, 0.0]"))
