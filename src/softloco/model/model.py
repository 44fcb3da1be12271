"""The compiled model: an immutable set of flat arrays that the Numba kernels read."""

import numpy as np

from softloco.errors import ModelError, field_error
from softloco.model.data import model_data
from softloco.model.points import compile_point_table


class Model:
    """A free-floating tree of bodies, compiled to flat arrays. Built by :class:`ModelBuilder`.

    Bodies are numbered parent-before-child; body 0 is the free-floating reference body. Body
    ``j > 0`` is attached to ``parent[j]`` by joint ``j``: its frame is
    ``g_j = g_parent @ joint_placement[j] @ exp((joint_offset[j] + B_j q_j)^)``, with ``B_j`` the
    first ``joint_dof[j]`` columns of ``joint_basis[j]``.

    Attributes
    ----------
    nb : int
        Number of bodies, reference body included.
    nq, nv : int
        Number of joint coordinates and velocities (equal; the base pose is not in q).
    body_names, joint_names : tuple of str
        All bodies in order; the joints that have degrees of freedom, in the order of q.
    parent : (nb,) int64
        Parent body index, -1 for the base.
    joint_kind : (nb,) int64
        ``JOINT_*`` codes of :mod:`softloco.model.joints` (``JOINT_FREE`` for the base).
    joint_placement : (nb, 4, 4) float64
        Joint frame in the parent body frame at q = 0.
    joint_basis : (nb, 6, 6) float64
        Motion basis, first ``joint_dof[j]`` columns used, child frame.
    joint_offset : (nb, 6) float64
        Joint twist at q = 0.
    joint_dof : (nb,) int64
        Degrees of freedom per joint (0 for fixed joints and for the base).
    v_start : (nb,) int64
        Index in q of each joint's first coordinate.
    joint_stiffness, joint_damping : (nv, 6) float64
        Passive spring-damper of each joint: row ``v_start[j] + a`` holds row a of the joint's
        (d, d) stiffness and damping matrices (first d columns).
    body_inertia : (nb, 6, 6) float64
        Spatial inertia of each body about its frame origin, body frame, ``[linear; angular]``.
    body_mass : (nb,) float64
        Masses, kg.
    body_com : (nb, 3) float64
        Centres of mass in the body frames, m.
    body_rotational_inertia : (nb, 3, 3) float64
        Rotational inertias about the centres of mass, body axes, kg m^2.
    gravity : (3,) float64
        World-frame gravitational acceleration, m/s^2.
    joint_coordinates : (nv,) bool
        True for the coordinates of joints, False for modal coordinates (never imposed).
    frames : dict
        Named frames ``{name: (body index, (4, 4) placement in the body frame)}``.
    beams : dict
        ``{name: BeamLayout}`` of the discretized Cosserat beams (see :mod:`softloco.bodies`).
    point_sets : dict
        ``{name: CompiledPointSet}``: the material points of each body or beam that has some
        (:mod:`softloco.model.points`), named after it.
    point_table : PointTable
        All material points in flat arrays (what the compiled point stage reads).
    construction : tuple
        The builder calls that made the model, ``(method name, {parameter: argument})``
        (:attr:`ModelBuilder.calls`); replayed on a builder with the model's gravity, they
        build it again.
    """

    def __init__(self, *, body_names, joint_names_all, parent, joint_kind, joint_placement,
                 joint_basis, joint_offset, joint_dof, joint_stiffness, joint_damping,
                 body_inertia, body_com,
                 body_rotational_inertia, gravity, descriptions=(), frames=None,
                 beams=None, modal_bodies=None, point_sets=(), construction=()):
        self.body_names = tuple(body_names)
        self.nb = len(self.body_names)
        modal_bodies = dict(modal_bodies or {})
        modal_dof = np.array([modal_bodies[j].count if j in modal_bodies else 0
                              for j in range(len(body_names))], dtype=np.int64)
        self.nv = int(joint_dof.sum() + modal_dof.sum())
        self.nq = self.nv
        self.parent = parent
        self.joint_kind = joint_kind
        self.joint_placement = joint_placement
        self.joint_basis = joint_basis
        self.joint_offset = joint_offset
        self.joint_dof = joint_dof
        self.joint_stiffness = joint_stiffness
        self.joint_damping = joint_damping
        block = joint_dof + modal_dof
        self.v_start = np.concatenate(([0], np.cumsum(block)[:-1])).astype(np.int64)
        self.modal_bodies = modal_bodies
        self._pack_modal(modal_dof)
        self.body_inertia = body_inertia
        self.body_mass = body_inertia[:, 0, 0].copy()
        self.body_com = body_com
        self.body_rotational_inertia = body_rotational_inertia
        self.gravity = gravity
        self.descriptions = descriptions
        self.construction = tuple(construction)
        self.frames = dict(frames or {})
        self.beams = dict(beams or {})
        self._joint_names_all = tuple(joint_names_all)
        self._blocks = {}
        for j, (name, dof) in enumerate(zip(joint_names_all, joint_dof, strict=True)):
            if dof > 0:
                self._blocks[name] = slice(int(self.v_start[j]), int(self.v_start[j] + dof))
            if modal_dof[j] > 0:
                start = int(self.v_start[j] + dof)
                self._blocks[f"{body_names[j]}.modes"] = slice(start, start + int(modal_dof[j]))
        self.joint_names = tuple(self._blocks)
        self.joint_coordinates = np.ones(self.nv, dtype=np.bool_)
        for j, body in modal_bodies.items():
            start = self.v_start[j] + joint_dof[j]
            self.joint_coordinates[start:start + body.count] = False
        self.multi_dof_bodies = tuple(int(j) for j in np.flatnonzero(joint_dof > 1))
        self.point_table, self.point_sets = compile_point_table(
            point_sets, self.body_index, self.modal_point_shapes.shape[3])
        for name in ("parent", "joint_kind", "joint_placement", "joint_basis", "joint_offset",
                     "joint_dof", "v_start", "joint_stiffness", "joint_damping", "body_mass",
                     "body_com", "body_rotational_inertia", "gravity", "modal_index",
                     "modal_tip_shapes", "modal_length", "modal_point_scalars",
                     "modal_point_inertia", "modal_point_shapes", "modal_stiffness",
                     "modal_damping", "body_inertia"):
            getattr(self, name).setflags(write=False)
        self._data = None

    @property
    def data(self):
        """The :class:`~softloco.model.data.ModelData` the compiled kernels read (built on first
        use; not pickled)."""
        if self._data is None:
            self._data = model_data(self)
        return self._data

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_data"] = None                 # a compiled structure: rebuilt on first use
        return state


    @property
    def total_mass(self):
        return float(self.body_mass.sum())

    def body_index(self, name):
        """Index of the body called ``name``."""
        try:
            return self.body_names.index(name)
        except ValueError:
            raise field_error(ModelError, "body name", name,
                              f"not in {list(self.body_names)}") from None

    def _pack_modal(self, modal_dof):
        """Flat arrays of the modal bodies (see :mod:`softloco.dynamics.modal`)."""
        nb, bodies = len(self.body_names), self.modal_bodies
        NE = int(modal_dof.max()) if nb else 0
        points = [bodies[j].scalars.shape[0] for j in sorted(bodies)]
        self.modal_index = np.zeros((nb, 4), dtype=np.int64)
        self.modal_tip_shapes = np.zeros((nb, 2, 3, NE))
        self.modal_length = np.zeros(nb)
        self.modal_stiffness = np.zeros((nb, NE, NE))
        self.modal_damping = np.zeros((nb, NE, NE))
        self.modal_point_scalars = np.zeros((sum(points), 2))
        self.modal_point_inertia = np.zeros((sum(points), 6, 6))
        self.modal_point_shapes = np.zeros((sum(points), 2, 3, NE))
        first = 0
        for j in sorted(bodies):
            body, ne = bodies[j], int(modal_dof[j])
            count = body.scalars.shape[0]
            self.modal_index[j] = (ne, self.v_start[j] + self.joint_dof[j], first, count)
            self.modal_tip_shapes[j, :, :, :ne] = body.tip_shapes
            self.modal_length[j] = body.length
            self.modal_stiffness[j, :ne, :ne] = body.stiffness
            self.modal_damping[j, :ne, :ne] = body.damping
            self.modal_point_scalars[first:first + count] = body.scalars
            self.modal_point_inertia[first:first + count] = body.inertia
            self.modal_point_shapes[first:first + count, :, :, :ne] = body.shapes
            first += count

    def beam_layout(self, name):
        """The :class:`~softloco.bodies.BeamLayout` of the geometrically exact beam ``name``."""
        if name not in self.beams:
            raise field_error(ModelError, "beam", name, f"not a beam of the model {list(self.beams)}")
        return self.beams[name]

    def point_set(self, name, field="points"):
        """The :class:`~softloco.model.points.CompiledPointSet` of the body or beam ``name``;
        a ModelError naming ``field`` and the bodies that have points if it has none."""
        if name not in self.point_sets:
            raise field_error(ModelError, field, name,
                              f"has no material points (bodies and beams with points: "
                              f"{list(self.point_sets)}; declare a rigid body's with "
                              "add_body(..., points=ElongatedBody(...)))")
        return self.point_sets[name]

    def body_of_joint(self, name):
        """Index of the body that the joint called ``name`` attaches to its parent."""
        try:
            return self._joint_names_all.index(name)
        except ValueError:
            raise field_error(ModelError, "joint", name, "not in the model") from None

    def joint_name_of_body(self, j):
        """Name of the joint that attaches body ``j`` to its parent."""
        return self._joint_names_all[j]

    def joint_slice(self, name):
        """Slice of q (and v) holding the coordinates of the joint called ``name``."""
        if name not in self._blocks:
            raise field_error(ModelError, "joint name", name, f"not in {list(self.joint_names)}")
        return self._blocks[name]

    def __repr__(self):
        return f"Model(bodies={self.nb}, nv={self.nv}, joints={list(self.joint_names)[:6]}...)"
