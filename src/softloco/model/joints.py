"""Joint descriptions: how a body moves relative to its parent.

Every joint is an exponential joint ``g_a(q) = exp((offset + basis @ q)^)`` between the joint
frame placed on the parent and the child body frame. Its body-frame motion subspace is
``S(q) = T(offset + basis @ q) @ basis`` with ``T`` the right tangent operator of SE(3).
Revolute and prismatic joints are the one-degree-of-freedom cases with ``offset = 0``, for which
``S`` is constant; the compiled algorithm treats them by dedicated fast paths. Strain joints of
discretized Cosserat beams are exponential joints whose basis selects the free strain components.
"""

from dataclasses import dataclass, field

import numpy as np

from softloco.errors import ModelError, field_error
from softloco.validation import as_float_array

JOINT_FREE = -1  # the reference body: six degrees of freedom integrated on SE(3), not in q
JOINT_FIXED = 0
JOINT_REVOLUTE = 1
JOINT_PRISMATIC = 2
JOINT_EXPONENTIAL = 3

JOINT_KIND_NAMES = {
    JOINT_FREE: "free",
    JOINT_FIXED: "fixed",
    JOINT_REVOLUTE: "revolute",
    JOINT_PRISMATIC: "prismatic",
    JOINT_EXPONENTIAL: "exponential",
}


@dataclass(frozen=True)
class Joint:
    """A joint with motion ``exp((offset + basis q)^)``; use the subclasses to build one.

    Attributes
    ----------
    kind : int
        One of the ``JOINT_*`` codes.
    basis : (6, dof) array
        Columns are twists ``[linear; angular]`` in the child frame (per unit coordinate).
    offset : (6,) array
        Twist of the joint at ``q = 0`` (non-zero for pre-strained beam segments).
    stiffness, damping : (dof, dof) arrays
        Passive spring-damper in parallel with the actuator: generalised force
        ``-stiffness @ q - damping @ dq`` (N m/rad and N m s/rad for a revolute joint).
    """

    def __post_init__(self):
        dof = self.basis.shape[1]
        for name in ("stiffness", "damping"):
            value = getattr(self, name)
            matrix = np.zeros((dof, dof)) if np.size(value) == 0 else np.array(value, dtype=float)
            if matrix.ndim == 0:
                matrix = matrix * np.eye(dof)
            matrix = as_float_array(matrix, (dof, dof), name, ModelError)
            if dof and np.linalg.eigvalsh(0.5 * (matrix + matrix.T)).min() < -1e-12 * max(
                    1.0, np.abs(matrix).max()):
                raise field_error(ModelError, name, matrix.tolist(),
                                  "must be positive semi-definite")
            object.__setattr__(self, name, matrix)

    kind: int
    basis: np.ndarray = field(default_factory=lambda: np.zeros((6, 0)))
    offset: np.ndarray = field(default_factory=lambda: np.zeros(6))
    stiffness: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    damping: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    @property
    def dof(self):
        """Number of joint coordinates (equal to the number of joint velocities)."""
        return self.basis.shape[1]


def _unit_axis(axis, field_name):
    axis = as_float_array(axis, (3,), field_name, ModelError)
    norm = np.linalg.norm(axis)
    if norm < 1e-12:
        raise field_error(ModelError, field_name, axis.tolist(), "must be a non-zero vector")
    return axis / norm


def FixedJoint():
    """A joint with no degree of freedom: the child is welded to the parent at the placement."""
    return Joint(JOINT_FIXED)


def RevoluteJoint(axis=(0.0, 0.0, 1.0), stiffness=0.0, damping=0.0):
    """Rotation about ``axis`` (3,) through the joint origin, in the joint frame; q in rad.

    ``stiffness`` (N m/rad) and ``damping`` (N m s/rad) add a passive torsion spring-damper.
    """
    basis = np.zeros((6, 1))
    basis[3:, 0] = _unit_axis(axis, "axis")
    return Joint(JOINT_REVOLUTE, basis, stiffness=stiffness, damping=damping)


def PrismaticJoint(axis=(1.0, 0.0, 0.0), stiffness=0.0, damping=0.0):
    """Translation along ``axis`` (3,), in the joint frame; q in m.

    ``stiffness`` (N/m) and ``damping`` (N s/m) add a passive spring-damper.
    """
    basis = np.zeros((6, 1))
    basis[:3, 0] = _unit_axis(axis, "axis")
    return Joint(JOINT_PRISMATIC, basis, stiffness=stiffness, damping=damping)


def ExponentialJoint(basis, offset=None, stiffness=0.0, damping=0.0):
    """General joint ``g(q) = exp((offset + basis q)^)`` with ``basis`` (6, dof), ``offset`` (6,).

    ``dof`` must be 1 to 6 and the columns of ``basis`` linearly independent. ``stiffness`` and
    ``damping`` (scalars or (dof, dof) matrices) add the passive force ``-K q - C dq``.
    """
    basis = np.array(basis, dtype=float)
    if basis.ndim == 1:
        basis = basis[:, None]
    if basis.ndim != 2 or basis.shape[0] != 6 or not 1 <= basis.shape[1] <= 6:
        raise field_error(ModelError, "basis", basis.tolist(), "must have shape (6, dof), 1 <= dof <= 6")
    basis = as_float_array(basis, basis.shape, "basis", ModelError)
    if np.linalg.matrix_rank(basis) < basis.shape[1]:
        raise field_error(ModelError, "basis", basis.tolist(), "columns must be linearly independent")
    offset = np.zeros(6) if offset is None else as_float_array(offset, (6,), "offset", ModelError)
    kind = JOINT_EXPONENTIAL
    if basis.shape[1] == 1 and not offset.any():
        # exp(q b^) with b a pure rotation (translation) is a revolute (prismatic) joint whose
        # coordinate is scaled by |b|: the compiled algorithm has faster paths for those
        if not basis[:3].any():
            kind = JOINT_REVOLUTE
        elif not basis[3:].any():
            kind = JOINT_PRISMATIC
    return Joint(kind, basis, offset, stiffness=stiffness, damping=damping)
