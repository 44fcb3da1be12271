"""Models with multi-DoF joints at realistic sizes, built with softloco only (no peer library).

Shared by the round-trip (``test_multidof_round_trip.py``) and dense-solve
(``test_dense_solve.py``) tests:

* :func:`beam_model`: a rigid hub (the reference body) with a geometrically exact Cosserat
  beam clamped to it, every strain preset or a custom mask; geometrically similar at any
  length (section, hub size and inertia scale with the length, the material does not).
* :func:`ball_chain`: a rigid reference body carrying a chain of rigid links on ball joints
  (``ExponentialJoint`` on the three rotations, exponential coordinates); link size ``link``
  with masses ~ link^3 and rotational inertias ~ link^5 (constant density).
* states for both with realistic magnitudes at that scale (:func:`beam_state`,
  :func:`ball_state`), and :func:`torque_groups` to compare generalised forces of the same
  physical kind only.
"""

from functools import cache

import numpy as np
from scipy.spatial.transform import Rotation

import softloco
from softloco.bodies import Beam, EllipticSection, GeometricallyExact

#: the free strain components tested: the 3-D presets and a custom mask (bending in both
#: planes, no twist, stretch or shear: a 2-DoF joint)
BEAM_STRAINS = {
    "kirchhoff": "kirchhoff",
    "inextensible-kirchhoff": "inextensible-kirchhoff",
    "reissner": "reissner",
    "inextensible-reissner": "inextensible-reissner",
    "bending-3d": (False, False, False, False, True, True),
}
#: strain components that are curvatures (1/m); the first three are stretch and shears
#: (dimensionless)
CURVATURES = np.array([False, False, False, True, True, True])
BALL = np.vstack([np.zeros((3, 3)), np.eye(3)])
GRAVITY = (0.0, 0.0, -9.81)
NO_GRAVITY = (0.0, 0.0, 0.0)


def _rotation(rng):
    return Rotation.random(random_state=rng).as_matrix()


def _box_inertia(mass, sides, rotation):
    a, b, c = sides
    principal = mass / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    J = rotation @ np.diag(principal) @ rotation.T
    return 0.5 * (J + J.T)


def free_mask(strains):
    """The (6,) bool mask of free strain components of a :data:`BEAM_STRAINS` entry."""
    if isinstance(strains, str):
        return np.array(softloco.bodies.STRAIN_PRESETS[strains])
    return np.array(strains)


@cache
def beam_model(strains, segments, length=0.4, gravity=True):
    """Hub + beam of ``length`` m in ``segments`` strain joints, strains a key of
    :data:`BEAM_STRAINS`.

    At length 0.4 m: elliptic section 4 x 2 mm, 1200 kg/m^3, E = 50 MPa, G = 2 MPa (a soft
    silicone rod) with viscous damping 1 % of the stiffness (s); other
    lengths scale the section and the hub geometrically. The hub weighs as much as the beam,
    with a rotational inertia of a 5-10 cm (times the scale) box, its frame off its centre of
    mass, and the beam clamped at an oblique placement.
    """
    s = length / 0.4
    mask = strains if isinstance(strains, tuple) else BEAM_STRAINS[strains]
    section = EllipticSection(4e-3 * s, 2e-3 * s)
    material = dict(young_modulus=5e7, shear_modulus=2e6, strains=mask)
    stiffness = Beam(length, section, 1200.0, **material).section_stiffness(np.zeros(1))[0]
    beam = Beam(length, section, 1200.0, damping=tuple(1e-2 * stiffness), **material)
    hub_mass = float(beam.mass_per_length(np.zeros(1))[0]) * length
    rng = np.random.default_rng(segments)
    hub = softloco.RigidInertia(hub_mass, np.array([0.01, -0.02, 0.015]) * s,
                                _box_inertia(hub_mass, np.array([0.1, 0.07, 0.05]) * s, _rotation(rng)))
    b = softloco.ModelBuilder(gravity=GRAVITY if gravity else NO_GRAVITY)
    b.add_base("hub", hub)
    clamp = np.eye(4)
    clamp[:3, :3] = Rotation.from_rotvec([0.3, -0.5, 0.2]).as_matrix()
    clamp[:3, 3] = np.array([0.03, 0.01, -0.02]) * s
    b.add_beam("rod", beam, parent="hub", placement=clamp,
               discretization=GeometricallyExact(segments=segments))
    return b.build()


def smooth_field(rng, abscissae, length, count, magnitude):
    """(joints, count) smooth random profiles along the beam, vanishing at the free tip:
    ``magnitude * (1 - X / L) * (a + b cos(pi X / L) + c sin(2 pi X / L))`` per column, with
    a, b, c ~ N(0, 1)."""
    X = np.asarray(abscissae)[:, None] / length
    a, b, c = rng.normal(size=(3, 1, count))
    return magnitude * (1.0 - X) * (a + b * np.cos(np.pi * X) + c * np.sin(2.0 * np.pi * X))


def strain_magnitude(strains, length):
    """(dof,) typical strain of each free component: curvatures 2 / length, stretch and shears
    1e-3."""
    return np.where(CURVATURES, 2.0 / length, 1e-3)[free_mask(BEAM_STRAINS.get(strains, strains))]


def beam_state(model, strains, length, rng, moving=True):
    """A large, smooth 3-D deformation of the beam (:func:`smooth_field`): curvatures and twist
    ~2 / length (a few radians of overall bending and twist), stretch and shears ~1e-3 (stiff
    directions deform little); strain rates 3/s times those; a random base pose (position ~
    length) and twist (0.3 length/s, 1 rad/s). ``moving=False`` gives zero velocities.

    Smooth, as a beam's strain is: a strain field that jumps from joint to joint at random
    makes the elastic forces on the light tip segments, and so the accelerations (~1e9 /s^2
    at 64 segments), so large that no method, a dense solve included, keeps 1e-11 of the
    torques through the round trip.
    """
    mask = free_mask(BEAM_STRAINS.get(strains, strains))
    magnitude = strain_magnitude(strains, length)
    X = model.beams["rod"].joint_abscissae
    q = smooth_field(rng, X, length, mask.sum(), magnitude).ravel()
    dq = smooth_field(rng, X, length, mask.sum(), 3.0 * magnitude).ravel()
    pose = np.eye(4)
    pose[:3, :3] = _rotation(rng)
    pose[:3, 3] = rng.normal(0.0, length, 3)
    twist = np.concatenate([0.3 * length * rng.normal(size=3), rng.normal(size=3)])
    if not moving:
        dq, twist = np.zeros_like(dq), np.zeros(6)
    return softloco.State(pose, twist, q, dq)


@cache
def ball_chain(n, link=0.1, gravity=True, seed=0):
    """A reference body and ``n`` rigid links in a chain on ball joints.

    Link k: joint frame at ``link`` m from its parent's joint, along a random direction of the
    parent frame, with a random rotation; mass ``U(0.5, 2) (link / 0.1)^3`` kg, centre of mass
    ``link / 2`` along a random direction, rotational inertia of a random box of sides
    ~(1, 1/4, 1/5) ``link`` turned at random. The base is 5 links' worth of the same.
    """
    rng = np.random.default_rng(seed + 1000 * n)
    b = softloco.ModelBuilder(gravity=GRAVITY if gravity else NO_GRAVITY)

    def inertia(weight):
        mass = weight * rng.uniform(0.5, 2.0) * (link / 0.1) ** 3
        direction = rng.normal(size=3)
        com = 0.5 * link * direction / np.linalg.norm(direction)
        sides = link * np.array([1.0, 0.25, 0.2]) * rng.uniform(0.7, 1.3, 3)
        return softloco.RigidInertia(mass, com, _box_inertia(mass, sides, _rotation(rng)))

    b.add_base("b0", inertia(5.0))
    joint = softloco.ExponentialJoint(BALL)
    for k in range(1, n + 1):
        placement = np.eye(4)
        placement[:3, :3] = _rotation(rng)
        direction = rng.normal(size=3)
        placement[:3, 3] = link * direction / np.linalg.norm(direction)
        b.add_body(f"b{k}", f"b{k - 1}", joint, inertia(1.0), placement=placement)
    return b.build()


def ball_state(model, link, rng, moving=True):
    """Exponential coordinates of norm U(0.1, 2.5) rad in random directions, angular rates
    N(0, 1) rad/s, random base pose (position ~ 10 links) and twist (~link/s, ~rad/s)."""
    n = model.nv // 3
    directions = rng.normal(size=(n, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    q = (directions * rng.uniform(0.1, 2.5, (n, 1))).ravel()
    pose = np.eye(4)
    pose[:3, :3] = _rotation(rng)
    pose[:3, 3] = rng.normal(0.0, 10 * link, 3)
    twist = np.concatenate([link * rng.normal(size=3), rng.normal(size=3)])
    dq = rng.normal(size=model.nv)
    if not moving:
        dq, twist = np.zeros_like(dq), np.zeros(6)
    return softloco.State(pose, twist, q, dq)


def torque_groups(model):
    """(nv,) int: the index of each generalised coordinate within its joint.

    Every joint of these models has the same basis layout (the beam's free strains, or the
    three rotations), so coordinates with the same index are generalised forces of the same
    physical kind and units (a stretch force times a length, a bending moment times a length,
    a moment): a torque error is judged against the torques of its own kind, not against the
    ~1e5 times larger stretch and shear forces of a Reissner beam.
    """
    groups = np.zeros(model.nv, dtype=np.int64)
    for j in range(1, model.nb):
        s, d = model.v_start[j], model.joint_dof[j]
        groups[s:s + d] = np.arange(d)
    return groups


def grouped_error(value, reference, scale_sources, groups):
    """max over coordinates of ``|value - reference|`` divided by the max of ``|x|`` over
    ``x`` in ``scale_sources`` and over the coordinates of the same group."""
    error = 0.0
    for g in np.unique(groups):
        sel = groups == g
        scale = max(np.abs(x[sel]).max() for x in scale_sources)
        error = max(error, np.abs(value[sel] - reference[sel]).max() / scale)
    return error


def transmitted_scale(model, body_wrench, body_pose):
    """(nv,) the size of the wrench each joint transmits, seen through its basis:
    ``|b_lin| |F_j| + |b_ang| (|C_j| + R |F_j|)`` for the column b of coordinate k of joint j,
    the wrench ``(F_j, C_j)`` the parent exerts on body j (``body_wrench[j]``) and the extent R
    of the system (the largest distance of a body from the reference body, ``body_pose``).

    A joint's generalised force ``S^T f`` is a projection of that whole wrench, which carries
    the stretch, shear and constraint forces and the three moments. The recursions carry
    accelerations out from the base and wrenches in from the tips over the arms between
    bodies, and each move of a wrench over an arm ``a`` rounds its moment by ``eps |a| |F|``:
    no recursive evaluation, the inverse dynamics that serves as reference included, gives a
    torque to better than a rounding error of this size.
    """
    extent = np.linalg.norm(body_pose[:, :3, 3] - body_pose[0, :3, 3], axis=1).max()
    scale = np.zeros(model.nv)
    for j in range(1, model.nb):
        s, d = model.v_start[j], model.joint_dof[j]
        basis = model.joint_basis[j, :, :d]
        force, moment = np.linalg.norm(body_wrench[j, :3]), np.linalg.norm(body_wrench[j, 3:])
        scale[s:s + d] = (np.linalg.norm(basis[:3], axis=0) * force
                          + np.linalg.norm(basis[3:], axis=0) * (moment + extent * force))
    return scale
