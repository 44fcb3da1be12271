"""A URDF robot with beams attached to its links (``urdf_builder``) is the same system as the
robot built body by body with ``ModelBuilder``: the URDF's merged links, frames, placements and
inertias composed here by hand from the file's numbers.

The rotations are the loader's ``rpy_to_matrix`` (its convention is checked against scipy and
Pinocchio in tests/unit/test_urdf.py), so that both models get the same bits: the arm with its
soft tail amplifies a 1-ulp difference in an inertia or a placement into 2e-14 to 1e-13 of
the largest output (measured with scipy's rotations), which would hide what is tested here,
the composition."""

from pathlib import Path

import numpy as np

import softloco
from softloco.bodies import Beam, CantileverModes, CircularSection, FloatingFrame, GeometricallyExact
from softloco.io.urdf import rpy_to_matrix
from tests.consistency.same_dynamics import assert_same_dynamics

ARM = Path(__file__).resolve().parents[1] / "data" / "arm3.urdf"
GRAVITY = (0.3, -0.5, -9.81)
TAIL = Beam(0.2, CircularSection(0.02), density=1100, young_modulus=2e6, shear_modulus=7e5,
            damping=(0, 0, 0, 1e-4, 1e-4, 1e-4), strains="inextensible-kirchhoff")
FIN = Beam(0.05, CircularSection(0.006), density=1400, young_modulus=9e7, shear_modulus=3e7,
           strains="torsion")


def pose(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)):
    """(4, 4) pose of a URDF origin: fixed-axis roll, pitch, yaw."""
    g = np.eye(4)
    g[:3, :3] = rpy_to_matrix(rpy)
    g[:3, 3] = xyz
    return g


def link_inertia(mass, xyz, rpy, tensor):
    """A URDF ``<inertial>`` as a RigidInertia in the link frame."""
    R = pose(rpy=rpy)[:3, :3]
    return softloco.RigidInertia(mass, com=xyz, rotational_inertia=R @ np.array(tensor) @ R.T)


def appendages(builder):
    """The additions on the arm's links: a hub on the merged link ``mount`` with a
    floating-frame fin, a geometrically exact tail on the merged link ``tool``."""
    builder.add_body("hub", "mount", softloco.RevoluteJoint((0, 1, 0), stiffness=0.5),
                     softloco.RigidInertia(0.05, rotational_inertia=np.eye(3) * 1e-4),
                     placement=pose((0, 0.05, 0)))
    builder.add_beam("fin", FIN, parent="hub",
                     discretization=FloatingFrame(CantileverModes(0.05, torsion=1)))
    builder.add_beam("tail", TAIL, parent="tool", placement=pose((0.01, 0, 0), (0, 0.2, 0)),
                     discretization=GeometricallyExact(segments=4))


def arm_by_hand():
    """arm3.urdf with its fixed links merged, body by body, plus :func:`appendages`."""
    b = softloco.ModelBuilder(gravity=GRAVITY)
    base = link_inertia(2.5, (0.01, -0.02, 0.05), (0.1, -0.2, 0.3),
                        [[0.03, 0.001, -0.002], [0.001, 0.04, 0.0005], [-0.002, 0.0005, 0.05]])
    mount_pose = pose((0.05, 0, 0.08), (0, 0, np.pi / 4))
    mount = link_inertia(0.4, (0, 0, 0.02), (0, 0, 0), np.diag([0.001, 0.001, 0.0015]))
    b.add_base("base", base.combined(mount, mount_pose))
    upper = link_inertia(1.2, (0.15, 0, 0), (0, np.pi / 2, 0), np.diag([0.0002, 0.009, 0.009]))
    b.add_body("upper_arm", "base", softloco.RevoluteJoint((0, 0, 1)), upper,
               placement=mount_pose @ pose((0, 0, 0.04), (0.2, 0.1, -0.3)), joint_name="shoulder")
    forearm = link_inertia(0.8, (0.12, 0.01, -0.01), (0.3, 0.2, -0.1),
                           [[0.0003, 0.00001, 0.00002], [0.00001, 0.004, -0.00001],
                            [0.00002, -0.00001, 0.0042]])
    b.add_body("forearm", "upper_arm", softloco.RevoluteJoint((0, 0.6, 0.8)), forearm,
               placement=pose((0.3, 0, 0)), joint_name="elbow")
    slider = link_inertia(0.3, (0.02, 0, 0), (0, 0, 0), np.diag([0.0001, 0.0002, 0.0002]))
    sensor_pose = pose((0.04, 0.01, 0), (0, 0.3, 0))
    sensor = link_inertia(0.1, (0.005, 0.003, 0.01), (0.5, 0, 0), np.diag([2e-5, 3e-5, 4e-5]))
    b.add_body("slider", "forearm", softloco.PrismaticJoint((1, 0, 0)),
               slider.combined(sensor, sensor_pose),
               placement=pose((0.25, 0, 0), (-0.4, 0.3, 0.2)), joint_name="wrist_slide")
    b.add_frame("mount", "base", mount_pose)
    b.add_frame("sensor", "slider", sensor_pose)
    b.add_frame("tool", "slider", sensor_pose @ pose((0.02, 0, 0.01), (0.1, 0.2, 0.3)))
    appendages(b)
    return b.build()


def test_urdf_with_beams_equals_the_robot_built_by_hand():
    builder = softloco.urdf_builder(ARM, gravity=GRAVITY)
    appendages(builder)
    model = builder.build()
    assert model.nb == 3 + 1 + 4 + 2 and "tail.strain[0]" in model.joint_names
    assert_same_dynamics(model, arm_by_hand())


def test_load_urdf_is_the_builder_built():
    assert_same_dynamics(softloco.load_urdf(ARM, gravity=GRAVITY),
                         softloco.urdf_builder(ARM, gravity=GRAVITY).build(), rtol=0.0)
    assert softloco.ModelBuilder.from_urdf is softloco.urdf_builder


def test_a_body_on_a_frame_sits_at_the_frame():
    """add_body(parent=frame, placement=P) is add_body(parent=the frame's body, placement=F P)."""
    frame, relative = pose((0.1, 0.2, 0.3), (0.3, -0.2, 0.1)), pose((0, 0, 0.05), (0, 0, 0.4))
    models = []
    for via_frame in (True, False):
        b = softloco.ModelBuilder()
        b.add_base("base", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3) * 0.01))
        b.add_frame("mark", "base", frame)
        b.add_body("arm", "mark" if via_frame else "base", softloco.RevoluteJoint((1, 0, 0)),
                   softloco.RigidInertia(0.2, com=(0.1, 0, 0), rotational_inertia=np.eye(3) * 1e-3),
                   placement=relative if via_frame else frame @ relative)
        models.append(b.build())
    assert_same_dynamics(*models, rtol=0.0)
