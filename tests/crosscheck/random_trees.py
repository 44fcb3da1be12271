"""Build the same random free-floating tree in softloco and in Pinocchio, and convert states.

A tree is first drawn as a plain description (:class:`TreeSpec`, a list of :class:`BodySpec`),
then built twice by :func:`build_pair`:

* softloco: ``ModelBuilder`` with the base as body 0 and every body attached to its parent by
  its joint at ``placement`` (joint frame in the parent body frame).
* Pinocchio: a ``JointModelFreeFlyer`` at the identity under the universe carries the base; each
  softloco body with degrees of freedom becomes one Pinocchio joint (added in softloco order, so
  Pinocchio's joint order, and thus its ``v`` order, follows softloco's ``v`` order). Pinocchio's
  joint frame is the softloco body frame: a softloco joint ``placement @ exp(S q)`` is Pinocchio's
  ``jointPlacement * M_joint(q)``. A body welded by a ``FixedJoint`` has no Pinocchio joint: its
  inertia is appended (``appendBodyToJoint``) to the joint that carries its nearest moving
  ancestor, at the composed placement; its children hang from that joint, also at the composed
  placement.

Joint kinds of a :class:`BodySpec`:

``"revolute"``      softloco ``RevoluteJoint(axis)``     pin ``JointModelRevoluteUnaligned(axis)``
``"prismatic"``     softloco ``PrismaticJoint(axis)``    pin ``JointModelPrismaticUnaligned(axis)``
``"fixed"``         softloco ``FixedJoint()``            folded into the parent's Pinocchio joint
``"exp_revolute"``  softloco ``ExponentialJoint``, basis the rotation about ``axis``, zero offset;
                    pin ``JointModelRevoluteUnaligned(axis)``
``"spherical"``     softloco ``ExponentialJoint`` with basis the three rotations (exponential
                    coordinates q in R^3, ``R = exp_so3(q)``); pin ``JointModelSpherical``
                    (quaternion q, body-frame angular velocity ``w = T(q) dq``)

State conventions (checked by the tests, relied upon here):

* Pinocchio free-flyer ``q[:7] = [p, quaternion (x, y, z, w)]`` of the base pose, and
  ``v[:6] = [v_local; w_local]``: exactly softloco's body-frame base twist ``eta_0``.
* Pinocchio's ``ddq[:6]`` is the time derivative of those body-frame components, i.e. softloco's
  ``base_acceleration``.
* For a spherical joint, softloco's generalised force is ``tau = S^T f = T(q)^T m`` (``m`` the
  joint moment in the child frame) while Pinocchio's is ``m`` itself, so
  ``tau_pin = T(q)^-T tau_softloco``; accelerations map as ``a_pin = T(q) ddq + dT/dt dq``.
"""

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from scipy.spatial.transform import Rotation

import softloco

GRAVITY = np.array([0.0, 0.0, -9.81])
JOINT_DOF = {"revolute": 1, "prismatic": 1, "fixed": 0, "exp_revolute": 1, "spherical": 3}


# --------------------------------------------------------------------------------------------
# Random draws
# --------------------------------------------------------------------------------------------

def random_rotation(rng):
    """A uniformly random rotation matrix (3, 3)."""
    return Rotation.random(random_state=rng).as_matrix()


def random_unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def random_transform(rng, scale=0.3):
    """(4, 4) rigid transform: random rotation, translation with components ~ ``scale`` m."""
    g = np.eye(4)
    g[:3, :3] = random_rotation(rng)
    g[:3, 3] = rng.normal(scale=scale, size=3)
    return g


def random_inertia(rng):
    """A physically consistent random rigid inertia.

    Mass uniform in [0.1, 2] kg, centre of mass offset ~0.1 m, rotational inertia of a solid box
    of random sides 0.05-0.4 m (so the triangle inequality holds) turned by a random rotation.
    """
    mass = rng.uniform(0.1, 2.0)
    a, b, c = rng.uniform(0.05, 0.4, size=3)
    principal = mass / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    R = random_rotation(rng)
    J = R @ np.diag(principal) @ R.T
    return softloco.RigidInertia(mass, rng.normal(scale=0.1, size=3), 0.5 * (J + J.T))


@dataclass(frozen=True)
class BodySpec:
    """One body: its parent index (softloco numbering), joint kind and axis, placement of the
    joint frame in the parent body frame, and inertia in the body frame."""

    parent: int
    kind: str
    axis: np.ndarray
    placement: np.ndarray
    inertia: softloco.RigidInertia


@dataclass(frozen=True)
class TreeSpec:
    """A free-floating tree: base inertia and the other bodies, parents before children."""

    base_inertia: softloco.RigidInertia
    bodies: list = field(default_factory=list)
    gravity: np.ndarray = field(default_factory=lambda: GRAVITY.copy())


def random_tree_spec(rng, n, topology="branching", kinds=("revolute", "prismatic"),
                     fixed_fraction=0.1, gravity=GRAVITY):
    """Draw a random tree of ``n`` bodies beyond the base.

    Parameters
    ----------
    rng : numpy.random.Generator
    n : int
        Number of bodies attached to the base (the base is extra).
    topology : {"branching", "chain"}
        ``"branching"``: each parent uniform among earlier bodies (base included); ``"chain"``:
        each body's parent is the previous one.
    kinds : sequence of str
        Joint kinds to draw uniformly from for the moving joints.
    fixed_fraction : float
        Probability that a body is welded by a fixed joint instead.
    """
    bodies = []
    for k in range(1, n + 1):
        parent = k - 1 if topology == "chain" else int(rng.integers(0, k))
        kind = "fixed" if rng.random() < fixed_fraction else str(rng.choice(list(kinds)))
        bodies.append(BodySpec(parent, kind, random_unit(rng), random_transform(rng),
                               random_inertia(rng)))
    return TreeSpec(random_inertia(rng), bodies, np.asarray(gravity, dtype=float).copy())


# --------------------------------------------------------------------------------------------
# Building both models
# --------------------------------------------------------------------------------------------

def softloco_joint(kind, axis):
    if kind == "revolute":
        return softloco.RevoluteJoint(axis)
    if kind == "prismatic":
        return softloco.PrismaticJoint(axis)
    if kind == "fixed":
        return softloco.FixedJoint()
    if kind == "exp_revolute":
        return softloco.ExponentialJoint(np.concatenate([np.zeros(3), axis])[:, None])
    if kind == "spherical":
        return softloco.ExponentialJoint(np.vstack([np.zeros((3, 3)), np.eye(3)]))
    raise ValueError(kind)


def pin_joint(kind, axis):
    if kind in ("revolute", "exp_revolute"):
        return pin.JointModelRevoluteUnaligned(np.asarray(axis, dtype=float))
    if kind == "prismatic":
        return pin.JointModelPrismaticUnaligned(np.asarray(axis, dtype=float))
    if kind == "spherical":
        return pin.JointModelSpherical()
    raise ValueError(kind)


def se3(g):
    return pin.SE3(np.ascontiguousarray(g[:3, :3]), np.ascontiguousarray(g[:3, 3]))


def pin_inertia(inertia):
    return pin.Inertia(inertia.mass, np.asarray(inertia.com, dtype=float),
                       np.asarray(inertia.rotational_inertia, dtype=float))


@dataclass
class TreePair:
    """The same tree in both libraries, with the maps between them.

    Attributes
    ----------
    spec : TreeSpec
    model : softloco.Model
    pin_model, pin_data : pinocchio Model and Data
    body_joint : (nb,) int
        Pinocchio joint id carrying each softloco body (1 is the free flyer).
    body_in_joint : (nb, 4, 4)
        Pose of each softloco body frame in the frame of the Pinocchio joint that carries it
        (identity for bodies with degrees of freedom, the composed placement for welded ones).
    kinds : list of str
        Joint kind of every softloco body ("free" for the base).
    """

    spec: TreeSpec
    model: object
    pin_model: object
    pin_data: object
    body_joint: np.ndarray
    body_in_joint: np.ndarray
    kinds: list

    @property
    def nb(self):
        return self.model.nb

    def moving_bodies(self):
        """softloco indices of the bodies that have a Pinocchio joint of their own (base first)."""
        return [j for j in range(self.nb) if self.kinds[j] != "fixed"]


def build_pair(spec):
    """Build ``spec`` in softloco and in Pinocchio; returns a :class:`TreePair`."""
    builder = softloco.ModelBuilder(gravity=spec.gravity)
    builder.add_base("b0", spec.base_inertia)
    pm = pin.Model()
    pm.gravity = pin.Motion(np.concatenate([spec.gravity, np.zeros(3)]))
    base = pm.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "j0")
    pm.appendBodyToJoint(base, pin_inertia(spec.base_inertia), pin.SE3.Identity())
    nb = len(spec.bodies) + 1
    body_joint = np.zeros(nb, dtype=np.int64)
    body_in_joint = np.tile(np.eye(4), (nb, 1, 1))
    body_joint[0] = base
    kinds = ["free"]
    for k, body in enumerate(spec.bodies, start=1):
        builder.add_body(f"b{k}", f"b{body.parent}", softloco_joint(body.kind, body.axis),
                         body.inertia, placement=body.placement)
        # joint frame of body k in the frame of the Pinocchio joint carrying its parent
        composed = body_in_joint[body.parent] @ body.placement
        if body.kind == "fixed":
            body_joint[k] = body_joint[body.parent]
            body_in_joint[k] = composed
            pm.appendBodyToJoint(int(body_joint[k]), pin_inertia(body.inertia), se3(composed))
        else:
            jid = pm.addJoint(int(body_joint[body.parent]), pin_joint(body.kind, body.axis),
                              se3(composed), f"j{k}")
            pm.appendBodyToJoint(jid, pin_inertia(body.inertia), pin.SE3.Identity())
            body_joint[k] = jid
        kinds.append(body.kind)
    model = builder.build()
    assert pm.nv == model.nv + 6, (pm.nv, model.nv)
    return TreePair(spec, model, pm, pm.createData(), body_joint, body_in_joint, kinds)


def random_pair(seed, n, topology="branching", **kwargs):
    """:func:`build_pair` of :func:`random_tree_spec` drawn from ``default_rng(seed)``; also
    returns the generator for drawing states."""
    rng = np.random.default_rng(seed)
    return build_pair(random_tree_spec(rng, n, topology, **kwargs)), rng


# --------------------------------------------------------------------------------------------
# SO(3) helpers for the spherical joint
# --------------------------------------------------------------------------------------------

def hat3(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]], dtype=w.dtype)


def right_tangent_so3(q):
    """Right tangent operator T(q) of SO(3): ``(R^T dR/dt)^vee = T(q) dq`` for ``R = exp(q^)``.

    ``T = I - (1 - cos t)/t^2 W + (t - sin t)/t^3 W^2``, ``W = q^``, ``t = |q|``. Written with
    ``sqrt(q . q)`` (no ``abs``) so it stays complex-analytic for the complex-step derivative.
    """
    t = np.sqrt(q @ q)
    W = hat3(q)
    if abs(t) < 1e-6:
        a, b = 0.5 - t * t / 24.0, 1.0 / 6.0 - t * t / 120.0
    else:
        a, b = (1.0 - np.cos(t)) / (t * t), (t - np.sin(t)) / t ** 3
    return np.eye(3) - a * W + b * (W @ W)


def right_tangent_so3_dot(q, dq, h=1e-30):
    """dT/dt along ``q(t)`` with velocity ``dq``, by complex-step differentiation (exact to
    rounding, independent of any closed form)."""
    return right_tangent_so3(q.astype(complex) + 1j * h * dq).imag / h


# --------------------------------------------------------------------------------------------
# State conversion
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class PinState:
    q: np.ndarray
    v: np.ndarray


def random_state(pair, rng, velocity_scale=1.0):
    """A random softloco :class:`~softloco.State`: random base pose (rotation, position ~1 m),
    base twist, joint coordinates and velocities (spherical coordinates of norm < pi)."""
    model = pair.model
    base = np.eye(4)
    base[:3, :3] = random_rotation(rng)
    base[:3, 3] = rng.normal(size=3)
    q = rng.uniform(-1.5, 1.5, size=model.nv)
    for j in range(1, pair.nb):
        if pair.kinds[j] == "spherical":
            sl = slice(model.v_start[j], model.v_start[j] + 3)
            q[sl] = random_unit(rng) * rng.uniform(0.1, 2.5)
    return softloco.State(base, velocity_scale * rng.normal(size=6), q,
                          velocity_scale * rng.normal(size=model.nv))


def _joint_blocks(pair):
    """(softloco body, v slice in softloco, q slice in pin, v slice in pin) per moving joint."""
    model, pm = pair.model, pair.pin_model
    for j in range(1, pair.nb):
        if pair.kinds[j] == "fixed":
            continue
        jid = int(pair.body_joint[j])
        s, d = int(model.v_start[j]), int(model.joint_dof[j])
        iq, iv = pm.idx_qs[jid], pm.idx_vs[jid]
        yield j, slice(s, s + d), slice(iq, iq + pm.nqs[jid]), slice(iv, iv + pm.nvs[jid])


def to_pin_state(pair, state):
    """Pinocchio ``(q, v)`` of a softloco state."""
    pm = pair.pin_model
    q = np.zeros(pm.nq)
    v = np.zeros(pm.nv)
    q[:3] = state.base_pose[:3, 3]
    q[3:7] = Rotation.from_matrix(state.base_pose[:3, :3]).as_quat()  # (x, y, z, w)
    v[:6] = state.base_twist
    for j, sl, iq, iv in _joint_blocks(pair):
        if pair.kinds[j] == "spherical":
            q[iq] = Rotation.from_rotvec(state.q[sl]).as_quat()
            v[iv] = right_tangent_so3(state.q[sl]) @ state.dq[sl]
        else:
            q[iq] = state.q[sl]
            v[iv] = state.dq[sl]
    return PinState(q, v)


def to_pin_torque(pair, state, tau):
    """Pinocchio joint torque (nv_pin,) of softloco joint torques (base wrench zero)."""
    out = np.zeros(pair.pin_model.nv)
    for j, sl, _, iv in _joint_blocks(pair):
        if pair.kinds[j] == "spherical":
            out[iv] = np.linalg.solve(right_tangent_so3(state.q[sl]).T, tau[sl])
        else:
            out[iv] = tau[sl]
    return out


def from_pin_torque(pair, state, tau_pin):
    """softloco joint torques (nv,) of Pinocchio's (drops the base wrench ``tau_pin[:6]``)."""
    out = np.zeros(pair.model.nv)
    for j, sl, _, iv in _joint_blocks(pair):
        if pair.kinds[j] == "spherical":
            out[sl] = right_tangent_so3(state.q[sl]).T @ tau_pin[iv]
        else:
            out[sl] = tau_pin[iv]
    return out


def to_pin_acceleration(pair, state, base_acceleration, ddq):
    """Pinocchio ``a`` (nv_pin,) of softloco's base acceleration and joint accelerations:
    ``a_pin = T(q) ddq + dT/dt dq`` for spherical joints, identical otherwise."""
    out = np.zeros(pair.pin_model.nv)
    out[:6] = base_acceleration
    for j, sl, _, iv in _joint_blocks(pair):
        if pair.kinds[j] == "spherical":
            q, dq = state.q[sl], state.dq[sl]
            out[iv] = right_tangent_so3(q) @ ddq[sl] + right_tangent_so3_dot(q, dq) @ dq
        else:
            out[iv] = ddq[sl]
    return out


def to_pin_fext(pair, external_wrench):
    """Pinocchio ``fext`` (one ``pin.Force`` per joint, joint frame about the joint origin) of
    softloco external wrenches (nb, 6), body frame about the body origin, ``[force; moment]``.

    A welded body's wrench is carried to the frame of the joint that carries it:
    ``f_joint = Ad(X)^-T f_body`` with ``X`` the body pose in the joint frame (``SE3.act``).
    """
    fext = [pin.Force.Zero() for _ in range(pair.pin_model.njoints)]
    for j in range(pair.nb):
        jid = int(pair.body_joint[j])
        fext[jid] = fext[jid] + se3(pair.body_in_joint[j]).act(pin.Force(external_wrench[j]))
    return fext


def rel_err(value, reference):
    """``|value - reference| / |reference|`` (absolute when the reference is zero)."""
    value, reference = np.asarray(value, dtype=float), np.asarray(reference, dtype=float)
    scale = np.linalg.norm(reference)
    diff = np.linalg.norm(value - reference)
    return diff / scale if scale > 0 else diff
