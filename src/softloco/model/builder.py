"""Python builder of a mobile multibody system: a reference body and a tree of bodies."""

import functools
import inspect
from dataclasses import dataclass

import numpy as np

from softloco.errors import ModelError, field_error
from softloco.model.inertia import RigidInertia
from softloco.model.joints import JOINT_FREE, Joint
from softloco.model.model import Model
from softloco.model.points import PointSet
from softloco.validation import as_float_array, as_rigid_transform


@dataclass(frozen=True)
class BodyDescription:
    """One body of the tree as the user described it (before compilation)."""

    name: str
    parent: str | None
    joint: Joint | None
    joint_name: str | None
    placement: np.ndarray
    inertia: RigidInertia
    modal: object = None


def _transactional(method):
    """Make a failed ``add_*`` call leave the builder as it was (calls made inside it, such as
    a beam's segments, are part of the outer call), and record a successful outer call in
    :attr:`ModelBuilder.calls`."""
    signature = inspect.signature(method)

    @functools.wraps(method)
    def call(self, *args, **kwargs):
        if self._in_call:
            return method(self, *args, **kwargs)
        saved = self._description()
        self._in_call = True
        try:
            result = method(self, *args, **kwargs)
        except BaseException:
            (self._bodies, self._names, self._joint_names, self._frames, self._beams,
             self._point_sets) = saved
            raise
        finally:
            self._in_call = False
        arguments = signature.bind(self, *args, **kwargs).arguments
        self.calls.append((method.__name__, {k: v for k, v in arguments.items() if k != "self"}))
        return result

    return call


class ModelBuilder:
    """Describe a free-floating tree body by body, then ``build()`` a :class:`Model`.

    Parameters
    ----------
    gravity : (3,) array
        Gravitational acceleration in the world frame, m/s^2. Applied as body wrenches.

    Example
    -------
    >>> b = ModelBuilder(gravity=(0, 0, -9.81))
    >>> b.add_base("torso", RigidInertia(1.0, rotational_inertia=np.eye(3) * 1e-2))
    >>> b.add_body("arm", parent="torso", joint=RevoluteJoint((0, 0, 1)),
    ...            inertia=RigidInertia(0.2, com=(0.1, 0, 0), rotational_inertia=np.eye(3) * 1e-4),
    ...            placement=translation((0.2, 0, 0)))
    >>> model = b.build()
    """

    #: What ``add_beam`` discretizes a beam with when given none: a class or function that
    #: returns a discretization. The model layer knows no discretization; ``softloco.bodies``
    #: sets this to ``GeometricallyExact`` when it is imported (as ``import softloco`` does).
    default_discretization = None

    #: ``ModelBuilder.from_urdf(path, gravity=..., merge_fixed=True)``: a builder holding a
    #: URDF robot, to add beams and bodies on its links
    #: (:func:`softloco.io.urdf.urdf_builder`). The model layer reads no files;
    #: ``softloco.io.urdf`` sets this when it is imported (as ``import softloco`` does).
    from_urdf = None

    def __init__(self, gravity=(0.0, 0.0, -9.81)):
        self.gravity = as_float_array(gravity, (3,), "gravity", ModelError)
        self._bodies = []
        self._names = set()
        self._joint_names = set()
        self._frames = {}
        self._beams = {}
        self._point_sets = {}
        self._in_call = False
        #: the outer ``add_*`` calls made so far, ``(method name, {parameter: argument})``:
        #: replaying them on a new builder with this gravity builds the same model
        #: (``add_point_set`` called from outside an ``add_*`` call is recorded too)
        self.calls = []

    def _description(self):
        """Copies of everything the ``add_*`` methods change (O(bodies), a few us each; the beam
        layouts are immutable values)."""
        return (list(self._bodies), set(self._names), set(self._joint_names), dict(self._frames),
                dict(self._beams), dict(self._point_sets))

    @_transactional
    def add_base(self, name, inertia, *, points=None):
        """Add the free-floating reference body (body 0); must be called first and once.
        ``points``: its material points, as in :meth:`add_body`."""
        if self._bodies:
            raise field_error(ModelError, "base", name, "the base must be added first and only once")
        self._check_name(name)
        description = BodyDescription(name, None, None, None, np.eye(4),
                                      _check_inertia(inertia, name))
        point_set = _declared_points(points, name)
        self._bodies.append(description)
        self._names.add(name)
        if point_set is not None:
            self._point_sets[name] = point_set
        return name

    @_transactional
    def add_body(self, name, parent, joint, inertia, placement=None, joint_name=None, *,
                 points=None, modal=None):
        """Add a body attached to ``parent`` by ``joint``.

        Parameters
        ----------
        name : str
            Unique body name.
        parent : str
            Name of a body already added, of a beam (the body hangs at its tip) or of a frame
            (:meth:`add_frame`: ``placement`` is then relative to the frame).
        joint : Joint
            From :func:`FixedJoint`, :func:`RevoluteJoint`, :func:`PrismaticJoint`,
            :func:`ExponentialJoint`.
        inertia : RigidInertia
            Inertia in the body frame (the joint's child frame).
        placement : (4, 4) array, optional
            Pose of the joint frame in the parent body frame; identity by default.
        joint_name : str, optional
            Name of the joint; ``name`` by default.
        points : ElongatedBody, LiftingSurface or PointCloud, optional
            The body's material points, where loads of the environment act on it
            (:mod:`softloco.model.points`); the point set is named ``name``.
        modal : softloco.bodies.ffa.ModalBody, optional
            Makes the body a floating-frame (modal) body deforming on its modes; set by
            :class:`~softloco.bodies.FloatingFrame` (``add_beam``), not by hand.
        """
        if not self._bodies:
            raise field_error(ModelError, "parent", parent, "add the base before other bodies")
        self._check_name(name)
        if not isinstance(joint, Joint):
            raise field_error(ModelError, "joint", joint, f"must be a softloco Joint (body {name!r})")
        joint_name = name if joint_name is None else joint_name
        if not isinstance(joint_name, str) or not joint_name or joint_name in self._joint_names:
            raise field_error(ModelError, "joint_name", joint_name, "must be a new non-empty string")
        parent, placement = self._frame_parent(parent, placement)
        if parent in self._beams:
            parent, joint, placement = self._beam_tip(parent, joint, placement, joint_name)
        if parent not in self._names:
            raise field_error(ModelError, "parent", parent, f"no body of that name (body {name!r})")
        placement = np.eye(4) if placement is None else as_rigid_transform(
            placement, f"placement of body {name!r}", ModelError
        )
        description = BodyDescription(
            name, parent, joint, joint_name, placement, _check_inertia(inertia, name), modal
        )
        point_set = _declared_points(points, name)
        # register the names only once every check has passed, so a failed call can be retried
        self._names.add(name)
        self._joint_names.add(joint_name)
        self._bodies.append(description)
        if point_set is not None:
            self._point_sets[name] = point_set
        return name

    def add_point_set(self, point_set):
        """Register the material points of a body or beam (a :class:`PointSet`, named after
        it); the discretizations call this for their beams' sections."""
        if not isinstance(point_set, PointSet):
            raise field_error(ModelError, "point_set", point_set, "must be a softloco PointSet")
        if point_set.name in self._point_sets:
            raise field_error(ModelError, "point_set", point_set.name, "already has points")
        self._point_sets[point_set.name] = point_set.check()
        if not self._in_call:
            self.calls.append(("add_point_set", {"point_set": point_set}))

    @_transactional
    def add_beam(self, name, beam, parent=None, placement=None, discretization=None):
        """Add a Cosserat beam, discretized as ``discretization`` (geometrically exact by default).

        Parameters
        ----------
        name : str
            Beam name. Geometrically exact: its segments are bodies ``name[k]``, its strain
            joints ``name.strain[k]``; floating-frame: one modal body ``name``.
        beam : softloco.bodies.Beam
        parent : str, optional
            Body (or beam, meaning its tip, or frame, the placement then relative to it) to
            which the beam's root is clamped. ``None`` makes
            the beam's first segment the free-floating reference body (the beam must then be
            the first thing added): the root is a free end.
        placement : (4, 4) array, optional
            Pose of the root cross-section frame (s along the axis) in the parent frame.
        discretization : GeometricallyExact or FloatingFrame, optional
            How the beam becomes bodies; :attr:`default_discretization` by default. Any object
            with an ``add_to(builder, name, beam, parent, placement)`` method that adds the
            bodies and returns the beam's layout (or None) will do.

        To hinge a beam on an actuated or passive joint, add a rigid hub body with that joint
        and clamp the beam to the hub. Bodies attached with ``parent=name`` hang at the tip; a
        ``FixedJoint`` with no placement there becomes the beam's tip strain joint.
        """
        if discretization is None and self.default_discretization is not None:
            discretization = self.default_discretization()
        if not callable(getattr(discretization, "add_to", None)):
            raise field_error(ModelError, "discretization", discretization,
                              "must be GeometricallyExact(...) or FloatingFrame(...)")
        if name in self._beams or name in self._names:
            raise field_error(ModelError, "name", name, "is already used by a body or beam")
        parent, placement = self._frame_parent(parent, placement)
        if parent is not None and parent in self._beams:
            parent, _, placement = self._beam_tip(parent, None, placement, name)
        layout = discretization.add_to(self, name, beam, parent, placement)
        if layout is not None:
            self._beams[name] = layout
        return name

    def _frame_parent(self, parent, placement):
        """``(parent, placement)`` with a frame as parent replaced by its body and the placement
        (4, 4, relative to the frame; identity if None) by the one in that body's frame."""
        if not isinstance(parent, str) or parent not in self._frames:
            return parent, placement
        body, frame = self._frames[parent]
        relative = np.eye(4) if placement is None else as_rigid_transform(
            placement, f"placement relative to frame {parent!r}", ModelError)
        return body, frame @ relative

    def _beam_tip(self, beam_name, joint, placement, joint_name):
        """Parent body, joint and placement for something attached at a beam's tip (the beam's
        layout then lists a tip strain joint if one is made)."""
        parent, joint, placement, self._beams[beam_name] = self._beams[beam_name].tip_attachment(
            joint, placement, joint_name)
        return parent, joint, placement

    @_transactional
    def add_frame(self, name, body, placement=None):
        """Name a frame rigidly attached to ``body`` at ``placement`` (4x4, body frame).

        Frames carry no inertia; they mark points of interest (sensors, merged URDF links).
        """
        if body not in self._names:
            raise field_error(ModelError, "body", body, f"no body of that name (frame {name!r})")
        if not isinstance(name, str) or not name or name in self._frames or name in self._names:
            raise field_error(ModelError, "frame name", name, "must be a new non-empty string")
        placement = np.eye(4) if placement is None else as_rigid_transform(
            placement, f"placement of frame {name!r}", ModelError
        )
        self._frames[name] = (body, placement)
        return name

    def names(self):
        """The names of the bodies, beams and frames added so far (the possible parents)."""
        return (*(body.name for body in self._bodies), *self._beams, *self._frames)

    def __contains__(self, name):
        """Whether ``name`` is a body, a beam or a frame of the builder (a possible parent)."""
        return name in self._names or name in self._beams or name in self._frames

    def _check_name(self, name):
        if not isinstance(name, str) or not name:
            raise field_error(ModelError, "name", name, "must be a non-empty string")
        if name in self._names or name in self._frames:
            raise field_error(ModelError, "name", name, "is already used by another body or frame")

    def build(self):
        """Compile the description into an immutable :class:`Model` of flat arrays."""
        if not self._bodies:
            raise ModelError("the model has no base: call add_base first")
        index = {body.name: j for j, body in enumerate(self._bodies)}
        nb = len(self._bodies)
        parent = np.full(nb, -1, dtype=np.int64)
        joint_kind = np.full(nb, JOINT_FREE, dtype=np.int64)
        joint_placement = np.tile(np.eye(4), (nb, 1, 1))
        joint_basis = np.zeros((nb, 6, 6))
        joint_offset = np.zeros((nb, 6))
        joint_dof = np.zeros(nb, dtype=np.int64)
        block = [0] + [body.joint.dof + (body.modal.count if body.modal else 0)
                       for body in self._bodies[1:]]
        starts = np.concatenate(([0], np.cumsum(block)[:-1]))
        nv = sum(block)
        joint_stiffness = np.zeros((nv, 6))
        joint_damping = np.zeros((nv, 6))
        body_inertia = np.zeros((nb, 6, 6))
        body_com = np.zeros((nb, 3))
        body_rotational_inertia = np.zeros((nb, 3, 3))
        for j, body in enumerate(self._bodies):
            body_inertia[j] = body.inertia.matrix()
            body_com[j] = body.inertia.com
            body_rotational_inertia[j] = body.inertia.rotational_inertia
            if j == 0:
                continue
            parent[j] = index[body.parent]
            joint_kind[j] = body.joint.kind
            joint_placement[j] = body.placement
            joint_dof[j] = body.joint.dof
            joint_basis[j, :, : body.joint.dof] = body.joint.basis
            joint_offset[j] = body.joint.offset
            start, dof = starts[j], body.joint.dof
            joint_stiffness[start:start + dof, :dof] = body.joint.stiffness
            joint_damping[start:start + dof, :dof] = body.joint.damping
        return Model(
            body_names=tuple(body.name for body in self._bodies),
            joint_names_all=tuple(body.joint_name for body in self._bodies),
            parent=parent,
            joint_kind=joint_kind,
            joint_placement=joint_placement,
            joint_basis=joint_basis,
            joint_offset=joint_offset,
            joint_dof=joint_dof,
            joint_stiffness=joint_stiffness,
            joint_damping=joint_damping,
            body_inertia=body_inertia,
            body_com=body_com,
            body_rotational_inertia=body_rotational_inertia,
            gravity=self.gravity.copy(),
            descriptions=tuple(self._bodies),
            frames={name: (index[body], placement) for name, (body, placement) in self._frames.items()},
            beams=dict(self._beams),
            modal_bodies={j: body.modal for j, body in enumerate(self._bodies) if body.modal},
            point_sets=tuple(self._point_sets.values()),
            construction=tuple(self.calls),
        )


def _declared_points(points, name):
    """The checked PointSet of the declaration ``points`` of body ``name`` (None for none)."""
    if points is None:
        return None
    if not callable(getattr(points, "point_set", None)):
        raise field_error(ModelError, "points", points,
                          f"must be an ElongatedBody, LiftingSurface or PointCloud (body {name!r})")
    return points.point_set(name, name).check()


def _check_inertia(inertia, name):
    if not isinstance(inertia, RigidInertia):
        raise field_error(ModelError, "inertia", inertia, f"must be a RigidInertia (body {name!r})")
    return inertia


def translation(p):
    """(4, 4) pure translation by ``p`` (3,) m."""
    g = np.eye(4)
    g[:3, 3] = as_float_array(p, (3,), "translation", ModelError)
    return g
