"""Load a free-floating tree of rigid bodies from a URDF file.

Conventions
-----------
* The *root link* (the one link that is no joint's child) becomes the free-floating reference
  body, body 0 (:meth:`ModelBuilder.add_base`). URDF has no notion of a floating base; softloco
  always adds one, so ``floating`` and ``planar`` joints are rejected.
* Bodies are added parent-before-child, depth first, children in the file order of their joints.
* A joint's ``<origin xyz rpy>`` is the pose of the joint frame in the parent link frame (m, rad).
  ``rpy`` are fixed-axis roll, pitch, yaw: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``. The child link
  frame is the joint frame after the joint motion, so ``<axis xyz>`` (default ``(1, 0, 0)``) is
  expressed in the joint frame (equivalently the child link frame).
* ``revolute`` and ``continuous`` joints become :func:`RevoluteJoint` (q in rad), ``prismatic``
  joints :func:`PrismaticJoint` (q in m). The coordinate of a continuous joint is the angle,
  not (cos, sin) as in Pinocchio.
* ``fixed`` joints: with ``merge_fixed=True`` (default) the child link is welded onto the body of
  its parent link: its inertia is added (:meth:`RigidInertia.combined`), the joints below it are
  re-expressed in that body's frame, and the link is recorded as a named frame
  (``model.frames[link] = (body index, (4, 4) placement in that body's frame)``). With
  ``merge_fixed=False`` the child link stays a body attached by a :func:`FixedJoint`.
* ``<inertial>``: ``<origin xyz rpy>`` is the centre of mass and the orientation of the inertia
  frame in the link frame; ``<mass value>`` in kg; ``<inertia ixx ixy ixz iyy iyz izz>`` the
  inertia tensor about the centre of mass in the inertia frame (kg m^2). In body axes the
  tensor is ``R @ J_urdf @ R.T``. A link without ``<inertial>`` is massless; it is allowed only
  when it is merged into a body that has mass, otherwise a :class:`ModelError` names it.
* Ignored for now: ``<limit>``, ``<dynamics>`` (damping, friction), ``<mimic>``,
  ``<calibration>``, ``<safety_controller>``, ``<visual>``, ``<collision>``, ``<material>``,
  ``<transmission>`` and ``<gazebo>`` elements.

Every problem in the file (missing or ill-formed file, unknown links, several parents, cycles,
several or no roots, bad numbers, non-positive mass, inertia not positive definite, zero axis,
unsupported joint type) raises :class:`softloco.ModelError` naming the link or joint and value.
"""

import os
import xml.etree.ElementTree as ET

import numpy as np

from softloco.errors import ModelError, field_error
from softloco.model.builder import ModelBuilder
from softloco.model.inertia import RigidInertia
from softloco.model.joints import FixedJoint, PrismaticJoint, RevoluteJoint

__all__ = ["load_urdf", "loads_urdf", "rpy_to_matrix", "urdf_builder"]

_MOVING = ("revolute", "continuous", "prismatic")
_UNSUPPORTED = ("floating", "planar")


def urdf_builder(path, gravity=(0.0, 0.0, -9.81), merge_fixed=True):
    """A :class:`~softloco.model.ModelBuilder` holding the bodies, joints and merged-link
    frames of a URDF file, to which more bodies and beams can be added before ``build()``.

    Parameters
    ----------
    path : str or os.PathLike
        URDF file.
    gravity : (3,) array, optional
        Gravitational acceleration in the world frame, m/s^2.
    merge_fixed : bool, optional
        Merge links attached by ``fixed`` joints into their parent body (default) instead of
        keeping them as bodies welded by a :func:`FixedJoint`.

    Returns
    -------
    ModelBuilder
        Its base is the root link; every link is a body or (merged) a frame of the builder, so
        ``add_body(..., parent=link)`` and ``add_beam(..., parent=link, placement=...)`` attach
        to any link, the placement being in that link's frame.

    Raises
    ------
    ModelError
        If the file cannot be read or parsed, or the robot description is invalid (see the
        module docstring). Joint ``<limit>`` and ``<dynamics>`` are ignored.

    Example
    -------
    >>> builder = urdf_builder("robot.urdf")
    >>> builder.add_beam("tail", Beam(...), parent="pelvis", placement=translation((0.1, 0, 0)))
    >>> model = builder.build()
    """
    try:
        with open(os.fspath(path), "rb") as stream:
            data = stream.read()
    except (OSError, TypeError) as error:
        raise field_error(ModelError, "URDF path", path, f"cannot be read ({error})") from error
    return _builder(data, f"URDF file {os.fspath(path)!r}", gravity, merge_fixed)


ModelBuilder.from_urdf = staticmethod(urdf_builder)


def load_urdf(path, gravity=(0.0, 0.0, -9.81), merge_fixed=True):
    """Load a URDF file into a free-floating :class:`~softloco.model.Model`:
    ``urdf_builder(path, gravity, merge_fixed).build()`` (see :func:`urdf_builder`).

    Body 0 is the root link; ``model.joint_names`` are the URDF names of the moving joints;
    merged links are in ``model.frames``.
    """
    return urdf_builder(path, gravity, merge_fixed).build()


def loads_urdf(text, gravity=(0.0, 0.0, -9.81), merge_fixed=True):
    """Load a URDF description given as a string (or bytes) of XML; see :func:`load_urdf`."""
    if not isinstance(text, str | bytes):
        raise field_error(ModelError, "URDF text", text, "must be a str or bytes of XML")
    return _builder(text, "URDF text", gravity, merge_fixed).build()


def rpy_to_matrix(rpy):
    """(3, 3) rotation of fixed-axis roll, pitch, yaw (rad): ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    roll, pitch, yaw = rpy
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


# --------------------------------------------------------------------------------------------
# Parsing helpers
# --------------------------------------------------------------------------------------------


def _numbers(element, attribute, count, owner, default=None):
    """Read ``count`` finite floats from ``element.attrib[attribute]``; ``owner`` names the item."""
    text = None if element is None else element.get(attribute)
    if text is None:
        if default is None:
            raise ModelError(f"{owner}: <{_tag(element)}> has no attribute {attribute!r}")
        return np.array(default, dtype=float)
    parts = text.split()
    try:
        values = np.array([float(part) for part in parts])
    except ValueError:
        raise field_error(
            ModelError, f"{owner}: {_tag(element)} {attribute}", text, f"must be {count} numbers"
        ) from None
    if values.shape != (count,) or not np.all(np.isfinite(values)):
        raise field_error(
            ModelError, f"{owner}: {_tag(element)} {attribute}", text,
            f"must be {count} finite numbers",
        )
    return values


def _tag(element):
    return "?" if element is None else element.tag


def _origin(element, owner):
    """(4, 4) pose from an ``<origin xyz rpy>`` child of ``element`` (identity if absent)."""
    origin = element.find("origin")
    g = np.eye(4)
    if origin is None:
        return g
    g[:3, 3] = _numbers(origin, "xyz", 3, owner, default=(0.0, 0.0, 0.0))
    g[:3, :3] = rpy_to_matrix(_numbers(origin, "rpy", 3, owner, default=(0.0, 0.0, 0.0)))
    return g


def _link_inertia(link, name):
    """RigidInertia of a ``<link>`` in its link frame, or None when it has no ``<inertial>``."""
    inertial = link.find("inertial")
    if inertial is None:
        return None
    owner = f"link {name!r}"
    pose = _origin(inertial, owner)
    mass_element = inertial.find("mass")
    if mass_element is None:
        raise ModelError(f"{owner}: <inertial> has no <mass>")
    mass = _numbers(mass_element, "value", 1, owner)[0]
    if mass <= 0.0:
        raise field_error(ModelError, f"{owner}: mass", float(mass), "must be > 0 kg")
    inertia_element = inertial.find("inertia")
    if inertia_element is None:
        raise ModelError(f"{owner}: <inertial> has no <inertia>")
    ixx, ixy, ixz, iyy, iyz, izz = (
        _numbers(inertia_element, key, 1, owner)[0]
        for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    )
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    rotation = pose[:3, :3]
    try:
        return RigidInertia(mass, pose[:3, 3], rotation @ tensor @ rotation.T)
    except ModelError as error:
        raise ModelError(f"{owner}: {error}") from error


class _Joint:
    """One parsed ``<joint>``: name, type, parent and child link names, origin, axis."""

    def __init__(self, element, links):
        self.name = element.get("name")
        if not self.name:
            raise ModelError("a <joint> has no name attribute")
        owner = f"joint {self.name!r}"
        self.type = element.get("type")
        if self.type in _UNSUPPORTED:
            raise field_error(
                ModelError, f"{owner}: type", self.type,
                "is not supported (the root link is already free-floating)",
            )
        if self.type not in _MOVING + ("fixed",):
            raise field_error(
                ModelError, f"{owner}: type", self.type,
                "must be one of revolute, continuous, prismatic, fixed",
            )
        for role in ("parent", "child"):
            tag = element.find(role)
            link = None if tag is None else tag.get("link")
            if not link:
                raise ModelError(f"{owner}: missing <{role} link=...>")
            if link not in links:
                raise field_error(
                    ModelError, f"{owner}: {role} link", link,
                    f"missing {role}: no <link> of that name",
                )
            setattr(self, role, link)
        self.origin = _origin(element, owner)
        self.axis = _numbers(element.find("axis"), "xyz", 3, owner, default=(1.0, 0.0, 0.0))
        if self.type in _MOVING and np.linalg.norm(self.axis) < 1e-12:
            raise field_error(
                ModelError, f"{owner}: axis xyz", self.axis.tolist(), "must be a non-zero vector"
            )

    def softloco_joint(self):
        if self.type == "prismatic":
            return PrismaticJoint(self.axis)
        if self.type in ("revolute", "continuous"):
            return RevoluteJoint(self.axis)
        return FixedJoint()


def _parse_tree(root):
    """Links (in file order) and joints of a ``<robot>`` element, with the tree checked."""
    links = {}
    for element in root.findall("link"):
        name = element.get("name")
        if not name:
            raise ModelError("a <link> has no name attribute")
        if name in links:
            raise field_error(ModelError, "link name", name, "is defined twice")
        links[name] = element
    if not links:
        raise ModelError(f"robot {root.get('name')!r} has no <link>")

    joints = []
    joint_names = set()
    parent_joint = {}
    for element in root.findall("joint"):
        joint = _Joint(element, links)
        if joint.name in joint_names:
            raise field_error(ModelError, "joint name", joint.name, "is defined twice")
        joint_names.add(joint.name)
        if joint.child in parent_joint:
            raise field_error(
                ModelError, "link", joint.child,
                f"is the child of two joints ({parent_joint[joint.child].name!r} and "
                f"{joint.name!r})",
            )
        parent_joint[joint.child] = joint
        joints.append(joint)

    # Cycles: follow the (unique) parent of every link up to a link with no parent.
    done = set()
    for start in links:
        path, link = [], start
        while link in parent_joint and link not in done:
            if link in path:
                cycle = path[path.index(link):] + [link]
                names = [parent_joint[member].name for member in cycle[:-1]]
                raise field_error(
                    ModelError, "kinematic cycle", " <- ".join(cycle), f"through joints {names}"
                )
            path.append(link)
            link = parent_joint[link].parent
        done.update(path)

    roots = [name for name in links if name not in parent_joint]
    if len(roots) != 1:
        raise field_error(ModelError, "root links", roots, "a URDF tree needs exactly one root")
    children = {name: [] for name in links}
    for joint in joints:
        children[joint.parent].append(joint)
    return links, roots[0], children


def _builder(data, source, gravity, merge_fixed):
    """The :class:`ModelBuilder` of the URDF XML ``data``; ``source`` names it in errors."""
    try:
        root = ET.fromstring(data)
    except ET.ParseError as error:
        raise ModelError(f"{source}: not valid XML ({error})") from error
    if root.tag != "robot":
        raise field_error(ModelError, f"{source}: root element", root.tag, "must be <robot>")
    links, root_link, children = _parse_tree(root)

    # Walk the tree depth first, children in file order. Each link lands on a body, at a
    # placement in that body's frame; a body is [name, parent body, joint, joint name,
    # placement of the joint frame in the parent body frame, [(link, inertia, pose)]].
    bodies = []
    frames = []
    stack = [(root_link, [root_link, None, None, None, np.eye(4), []], np.eye(4), True)]
    while stack:
        link, body, placement, new_body = stack.pop()
        if new_body:  # registered when popped, so that bodies come in depth-first order
            bodies.append(body)
        else:  # a link merged by a fixed joint
            frames.append((link, body[0], placement))
        inertia = _link_inertia(links[link], link)
        if inertia is not None:
            body[5].append((link, inertia, placement))
        for joint in reversed(children[link]):  # reversed: the stack pops them in file order
            joint_placement = placement @ joint.origin
            if joint.type == "fixed" and merge_fixed:
                stack.append((joint.child, body, joint_placement, False))
            else:
                child = [joint.child, body[0], joint.softloco_joint(), joint.name,
                         joint_placement, []]
                stack.append((joint.child, child, np.eye(4), True))
    builder = ModelBuilder(gravity=gravity)
    for name, parent, joint, joint_name, placement, parts in bodies:
        if not parts:
            raise field_error(
                ModelError, "link", name,
                "has no mass and is not merged into a massive body: give it an <inertial>",
            )
        (_, total, pose), rest = parts[0], parts[1:]
        total = _moved(total, pose)
        for _, inertia, pose in rest:
            total = total.combined(inertia, pose)
        if parent is None:
            builder.add_base(name, total)
        else:
            builder.add_body(name, parent, joint, total, placement=placement,
                             joint_name=joint_name)
    for name, body, placement in frames:
        builder.add_frame(name, body, placement)
    return builder


def _moved(inertia, pose):
    """``inertia`` of a link whose frame sits at ``pose`` (4, 4), expressed in the body frame."""
    rotation = pose[:3, :3]
    return RigidInertia(
        inertia.mass, rotation @ inertia.com + pose[:3, 3],
        rotation @ inertia.rotational_inertia @ rotation.T,
    )
