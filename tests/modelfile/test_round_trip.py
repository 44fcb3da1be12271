"""A model, its environment and its run written as a model file give, read back, the very
system built in Python: identical dynamics (1e-14) and an identical simulation.

The file uses every part of the format: rigid bodies with each joint kind and their springs
and dampers, material points, frames and a body on a frame, a geometrically exact beam with a
profiled section and a body at its tip, a floating-frame beam, flows, loads of each kind,
motion and torque laws, the initial state and the integrator settings. The URDF arm with its
beams (tests/consistency/test_urdf_composition.py) comes in through [model] urdf.
"""

import numpy as np

import softloco
from softloco.bodies import (
    Beam,
    CircularSection,
    EllipticProfile,
    EllipticSection,
    FloatingFrame,
    GeometricallyExact,
    RitzPolynomials,
)
from softloco.integrate.laws import PD, Harmonic, Spring, Tabulated, TorqueProfile
from softloco.io.modelfile import load_model_file, loads_model_file
from softloco.io.urdf import rpy_to_matrix
from softloco.loads import (
    ElongatedBodyHydrodynamics,
    QuasiSteadyAerodynamics,
    ResistiveDrag,
    TipLoad,
    UniformFlow,
)
from tests.consistency import test_urdf_composition as urdf_case
from tests.consistency.same_dynamics import assert_same_dynamics
from tests.modelfile.test_shipped_scenarios import assert_same_run

TEXT = """
format = "softloco-model 1"

[model]
gravity = [0.1, -0.2, -9.81]

[bodies.torso]
mass = 2.0
com = [0.01, 0.0, 0.02]
inertia = [[0.02, 0.001, 0.0], [0.001, 0.03, 0.0], [0.0, 0.0, 0.04]]
points.kind = "ElongatedBody"
points.length = 0.3
points.frame = { translation = [-0.15, 0.0, 0.0] }
points.section = { kind = "EllipticSection", half_width = 0.03, half_height = 0.05 }

[bodies.arm]
parent = "torso"
joint = { kind = "RevoluteJoint", axis = [0.0, 0.0, 1.0], stiffness = 2.0, damping = 0.1 }
joint_name = "shoulder"
placement = { translation = [0.1, 0.2, 0.0], rpy = [0.1, 0.2, 0.3] }
mass = 0.5
com = [0.1, 0.0, 0.0]
inertia = [1e-4, 2e-3, 2e-3]

[bodies.slider]
parent = "arm"
joint = { kind = "PrismaticJoint", axis = [1.0, 0.0, 0.0], stiffness = 50.0, damping = 0.5 }
placement = { translation = [0.2, 0.0, 0.0] }
mass = 0.2
inertia = [1e-4, 1e-4, 1e-4]

[bodies.wrist]
parent = "slider"
joint.kind = "ExponentialJoint"
joint.basis = [[0, 0], [0, 0], [0, 0], [1, 0], [0, 1], [0, 0]]
joint.offset = [0.0, 0.0, 0.0, 0.0, 0.0, 0.1]
joint.stiffness = [[1.0, 0.1], [0.1, 2.0]]
joint.damping = 0.05
mass = 0.1
com = [0.02, 0.0, 0.0]
inertia = [1e-5, 2e-5, 2e-5]
points = { kind = "LiftingSurface", span = 0.1, chord = 0.03 }

[bodies.weight]
parent = "sensor"
joint = { kind = "FixedJoint" }
placement = { translation = [0.0, 0.0, 0.01] }
mass = 0.05
inertia = [1e-6, 1e-6, 1e-6]

[bodies.tip_mass]
parent = "tail"
joint = { kind = "FixedJoint" }
mass = 0.01
inertia = [1e-7, 1e-7, 1e-7]

[beams.fin]
parent = "wrist"
placement = { translation = [0.1, 0.0, 0.0] }
length = 0.08
section = { kind = "CircularSection", radius = 0.003 }
density = 1200.0
stiffness = [1e3, 1e3, 1e3, 2e-3, 3e-3, 3e-3]
strains = "kirchhoff"
discretization.kind = "FloatingFrame"
discretization.basis = { kind = "RitzPolynomials", torsion = 1, bending_n = 2 }
discretization.inertia_points = 8

[beams.tail]
parent = "torso"
placement = { translation = [-0.15, 0.0, 0.0], rpy = [0.0, 0.0, 3.0] }
length = 0.3
density = 1050.0
young_modulus = 1e6
shear_modulus = 3e5
damping = [0.0, 0.0, 0.0, 1e-4, 1e-4, 1e-4]
strains = "inextensible-kirchhoff"
discretization = { kind = "GeometricallyExact", segments = 5, gauss_points = 4 }
section.kind = "EllipticSection"
section.half_width = 0.02
section.half_height = { kind = "EllipticProfile", peak = 0.04, length = 0.31 }

[frames.sensor]
body = "torso"
placement = { translation = [0.0, -0.1, 0.05], rotation = [[0, -1, 0], [1, 0, 0], [0, 0, 1]] }

[flows.current]
kind = "UniformFlow"
velocity = [0.1, 0.0, 0.0]

[[loads]]
kind = "TipLoad"
beam = "tail"
wrench = [0.0, 0.0, 0.1, 0.0, 0.0, 0.0]
frame = "local"

[[loads]]
kind = "ResistiveDrag"
body = "torso"
flow = "current"

[[loads]]
kind = "ElongatedBodyHydrodynamics"
body = "tail"
flow = "current"

[[loads]]
kind = "QuasiSteadyAerodynamics"
wing = "wrist"

[motions]
shoulder = { kind = "Harmonic", amplitude = 0.3, frequency = 2.0, ramp = 0.1 }

[torques]
slider = [{ kind = "Spring", stiffness = 10.0, rest = 0.01 }, 0.2]
"wrist[0]" = { kind = "TorqueProfile", law = { kind = "Harmonic", amplitude = 0.01, frequency = 3 } }
"wrist[1]".kind = "PD"
"wrist[1]".kp = 1.0
"wrist[1]".kd = 0.1
"wrist[1]".target = { kind = "Tabulated", times = [0.0, 0.5, 1.0], values = [0.0, 0.1, 0.0] }

[initial_state]
position = [0.1, 0.2, 0.3]
rpy = [0.1, 0.0, 0.2]
twist = [0.01, 0.0, 0.0, 0.0, 0.1, 0.0]
q = { slider = 0.01, wrist = [0.1, -0.1], "tail.strain[1]" = [0.1, 0.0, 0.2] }
dq = { wrist = [0.0, 0.2], "fin.modes" = [0.0, 0.01, 0.0] }

[simulation]
duration = 0.002
method = "rk4"
dt = 1e-5
samples = 11

[outputs]
name = "robot"
"""


def pose(xyz, rpy=(0.0, 0.0, 0.0)):
    g = np.eye(4)
    g[:3, :3] = rpy_to_matrix(rpy)
    g[:3, 3] = xyz
    return g


def inertia(mass, diagonal, com=(0.0, 0.0, 0.0)):
    return softloco.RigidInertia(mass, com=com, rotational_inertia=np.diag(diagonal))


def python_model():
    """The file's model, call by call, in the file's depth-first order."""
    b = softloco.ModelBuilder(gravity=(0.1, -0.2, -9.81))
    b.add_base("torso", softloco.RigidInertia(2.0, com=(0.01, 0.0, 0.02), rotational_inertia=[
        [0.02, 0.001, 0.0], [0.001, 0.03, 0.0], [0.0, 0.0, 0.04]]),
        points=softloco.ElongatedBody(0.3, section=EllipticSection(0.03, 0.05),
                                      frame=pose((-0.15, 0.0, 0.0))))
    b.add_body("arm", "torso", softloco.RevoluteJoint((0, 0, 1), stiffness=2.0, damping=0.1),
               inertia(0.5, (1e-4, 2e-3, 2e-3), com=(0.1, 0, 0)),
               placement=pose((0.1, 0.2, 0.0), (0.1, 0.2, 0.3)), joint_name="shoulder")
    b.add_body("slider", "arm", softloco.PrismaticJoint((1, 0, 0), stiffness=50.0, damping=0.5),
               inertia(0.2, (1e-4, 1e-4, 1e-4)), placement=pose((0.2, 0.0, 0.0)))
    basis = np.zeros((6, 2))
    basis[3, 0] = basis[4, 1] = 1.0
    b.add_body("wrist", "slider", softloco.ExponentialJoint(
        basis, offset=(0, 0, 0, 0, 0, 0.1), stiffness=[[1.0, 0.1], [0.1, 2.0]], damping=0.05),
        inertia(0.1, (1e-5, 2e-5, 2e-5), com=(0.02, 0, 0)),
        points=softloco.LiftingSurface(0.1, 0.03))
    b.add_beam("fin", Beam(0.08, CircularSection(0.003), density=1200.0,
                           stiffness=(1e3, 1e3, 1e3, 2e-3, 3e-3, 3e-3), strains="kirchhoff"),
               parent="wrist", placement=pose((0.1, 0.0, 0.0)),
               discretization=FloatingFrame(RitzPolynomials(0.08, torsion=1, bending_n=2),
                                            inertia_points=8))
    b.add_beam("tail", Beam(0.3, EllipticSection(0.02, EllipticProfile(0.04, 0.31)),
                            density=1050.0, young_modulus=1e6, shear_modulus=3e5,
                            damping=(0, 0, 0, 1e-4, 1e-4, 1e-4),
                            strains="inextensible-kirchhoff"),
               parent="torso", placement=pose((-0.15, 0.0, 0.0), (0.0, 0.0, 3.0)),
               discretization=GeometricallyExact(segments=5, gauss_points=4))
    b.add_body("tip_mass", "tail", softloco.FixedJoint(), inertia(0.01, (1e-7, 1e-7, 1e-7)))
    sensor = np.eye(4)
    sensor[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    sensor[:3, 3] = (0.0, -0.1, 0.05)
    b.add_frame("sensor", "torso", sensor)
    b.add_body("weight", "sensor", softloco.FixedJoint(), inertia(0.05, (1e-6, 1e-6, 1e-6)),
               placement=pose((0.0, 0.0, 0.01)))
    return b.build()


def python_run(model):
    """The file's run: loads, laws, initial state and settings."""
    current = UniformFlow((0.1, 0.0, 0.0))
    loads = [TipLoad("tail", (0, 0, 0.1, 0, 0, 0), frame="local"),
             ResistiveDrag("torso", flow=current), ElongatedBodyHydrodynamics("tail", flow=current),
             QuasiSteadyAerodynamics("wrist")]
    q, dq = np.zeros(model.nq), np.zeros(model.nv)
    q[model.joint_slice("slider")] = 0.01
    q[model.joint_slice("wrist")] = (0.1, -0.1)
    q[model.joint_slice("tail.strain[1]")] = (0.1, 0.0, 0.2)
    dq[model.joint_slice("wrist")] = (0.0, 0.2)
    dq[model.joint_slice("fin.modes")] = (0.0, 0.01, 0.0)
    state = softloco.State(pose((0.1, 0.2, 0.3), (0.1, 0.0, 0.2)), (0.01, 0, 0, 0, 0.1, 0), q, dq)
    torques = {"slider": [Spring(10.0, rest=0.01), 0.2], "wrist[0]": TorqueProfile(Harmonic(0.01, 3.0)),
               "wrist[1]": PD(1.0, 0.1, Tabulated([0.0, 0.5, 1.0], [0.0, 0.1, 0.0]))}
    return softloco.simulate(model, state, 0.002, method="rk4", dt=1e-5, samples=11,
                             motions={"shoulder": Harmonic(0.3, 2.0, ramp=0.1)}, torques=torques,
                             loads=loads, progress=False)


def test_file_and_python_give_the_same_model():
    assert_same_dynamics(loads_model_file(TEXT).model, python_model())


def test_file_and_python_give_the_same_run():
    spec = loads_model_file(TEXT)
    assert spec.name == "robot" and spec.duration == 0.002
    assert_same_run(spec.simulate(progress=False), python_run(python_model()), rtol=1e-14)


URDF_TEXT = f"""
[model]
urdf = "{urdf_case.ARM.name}"
gravity = {list(urdf_case.GRAVITY)}

[bodies.hub]
parent = "mount"
joint = {{ kind = "RevoluteJoint", axis = [0, 1, 0], stiffness = 0.5 }}
placement = {{ translation = [0, 0.05, 0] }}
mass = 0.05
inertia = [1e-4, 1e-4, 1e-4]

[beams.fin]
parent = "hub"
length = 0.05
section = {{ kind = "CircularSection", radius = 0.006 }}
density = 1400
young_modulus = 9e7
shear_modulus = 3e7
strains = "torsion"
discretization = {{ kind = "FloatingFrame", basis = {{ kind = "CantileverModes", torsion = 1 }} }}

[beams.tail]
parent = "tool"
placement = {{ translation = [0.01, 0, 0], rpy = [0, 0.2, 0] }}
length = 0.2
section = {{ kind = "CircularSection", radius = 0.02 }}
density = 1100
young_modulus = 2e6
shear_modulus = 7e5
damping = [0, 0, 0, 1e-4, 1e-4, 1e-4]
strains = "inextensible-kirchhoff"
discretization = {{ kind = "GeometricallyExact", segments = 4 }}

[simulation]
duration = 1.0
"""


def test_a_urdf_with_beams_in_a_file_is_the_robot_built_by_hand(tmp_path):
    path = tmp_path / "arm.toml"
    path.write_text(URDF_TEXT)
    (tmp_path / urdf_case.ARM.name).write_text(urdf_case.ARM.read_text())
    assert_same_dynamics(load_model_file(path).model, urdf_case.arm_by_hand())
