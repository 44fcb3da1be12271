"""Small systems with known motions, built with softloco only, for the integrator tests."""

import numpy as np

import softloco
from softloco.spatial.lie import exp_so3

TOP_INERTIA = (0.02, 0.02, 0.035)   # axisymmetric: I1 = I2, kg m^2
TOP_MASS = 1.5


def symmetric_top():
    """A free axisymmetric rigid body, centre of mass at its frame origin, no gravity."""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("top", softloco.RigidInertia(TOP_MASS, rotational_inertia=np.diag(TOP_INERTIA)))
    return b.build()


def top_state(pose=None):
    """Initial state of the top: spinning about a tilted axis and drifting."""
    g = np.eye(4) if pose is None else pose
    return softloco.State(g, np.array([0.3, -0.2, 0.1, 1.2, -0.7, 6.0]), np.zeros(0),
                          np.zeros(0))


def top_exact(state, t):
    """Exact pose (4, 4) and body twist (6,) of the torque-free symmetric top at time t.

    With I = diag(I1, I1, I3) and lambda = (I3 - I1) / I1 w3: w(t) = exp(lambda t e3^) w0 and
    R(t) = R0 exp(t (I w0 / I1)^) exp(-lambda t e3^); the centre of mass moves uniformly.
    """
    I1, _, I3 = TOP_INERTIA
    v0, w0 = state.base_twist[:3], state.base_twist[3:]
    lam = (I3 - I1) / I1 * w0[2]
    e3 = np.array([0.0, 0.0, 1.0])
    R0, p0 = state.base_pose[:3, :3], state.base_pose[:3, 3]
    R = R0 @ exp_so3(t * np.array(TOP_INERTIA) * w0 / I1) @ exp_so3(-lam * t * e3)
    g = np.eye(4)
    g[:3, :3] = R
    g[:3, 3] = p0 + t * R0 @ v0
    twist = np.concatenate((R.T @ R0 @ v0, exp_so3(lam * t * e3) @ w0))
    return g, twist


OSC_MASSES = (2.0, 0.5)
OSC_STIFFNESS = 40.0
OSC_AMPLITUDE = 0.05


def two_mass_oscillator():
    """A free base and a point-like mass on a prismatic spring along x (no gravity)."""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    small = np.eye(3) * 1e-3
    b.add_base("base", softloco.RigidInertia(OSC_MASSES[0], rotational_inertia=small))
    b.add_body("mass", "base", softloco.PrismaticJoint((1.0, 0.0, 0.0), stiffness=OSC_STIFFNESS),
               softloco.RigidInertia(OSC_MASSES[1], rotational_inertia=small),
               placement=softloco.translation((0.3, 0.0, 0.0)))
    return b.build()


def oscillator_exact(t):
    """q(t), dq(t) and the base's x position of the oscillator released at q = A, at rest."""
    m1, m2 = OSC_MASSES
    omega = np.sqrt(OSC_STIFFNESS * (m1 + m2) / (m1 * m2))
    q = OSC_AMPLITUDE * np.cos(omega * t)
    return q, -OSC_AMPLITUDE * omega * np.sin(omega * t), -m2 / (m1 + m2) * (q - OSC_AMPLITUDE)


def cantilever(segments=20, length=0.5, youngs_modulus=1e8, radius=0.01, density=1000.0,
               damping=0.0, planar_axis=(0.0, 0.0, 1.0)):
    """A planar geometrically exact beam: rigid segments joined by revolute joints (bending K3).

    Segment j spans [j h, (j + 1) h] with its joint at its start; stiffness EI / h, the root
    joint (at the clamp) 2 EI / h (second-order frequency convergence,
    docs/physics.md#geometrically-exact-discretization).
    The base is the clamp: simulate with ``fixed_base=True``. Returns (model, EI, mass/length).
    """
    h = length / segments
    area, second_moment = np.pi * radius**2, np.pi * radius**4 / 4.0
    EI, mu = youngs_modulus * second_moment, density * area
    m = mu * h
    # a slender segment: rotary inertia of the section about s, a and n
    inertia = np.diag([density * 2 * second_moment * h, m * h**2 / 12 + density * second_moment * h,
                       m * h**2 / 12 + density * second_moment * h])
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("clamp", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    parent = "clamp"
    for j in range(segments):
        stiffness = (2.0 if j == 0 else 1.0) * EI / h
        joint = softloco.RevoluteJoint(planar_axis, stiffness=stiffness, damping=damping / h)
        name = f"s{j}"
        b.add_body(name, parent, joint,
                   softloco.RigidInertia(m, com=(h / 2, 0.0, 0.0), rotational_inertia=inertia),
                   placement=softloco.translation((0.0 if j == 0 else h, 0.0, 0.0)))
        parent = name
    return b.build(), EI, mu
