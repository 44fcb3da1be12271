"""The state of a mobile multibody system: plain data, validated once at construction."""

import math
from dataclasses import dataclass

import numpy as np

from softloco.errors import StateError, field_error
from softloco.validation import as_float_array, as_rigid_transform


@dataclass(frozen=True)
class State:
    """Configuration and velocity of a free-floating tree.

    Attributes
    ----------
    base_pose : (4, 4) array
        g_0, pose of the reference body (body frame to world), a rigid transformation.
    base_twist : (6,) array
        eta_0 = (g_0^-1 dg_0/dt)^vee, body frame, ``[v (m/s); w (rad/s)]``.
    q : (nq,) array
        Joint coordinates (rad, m; for the strain joints of beams, strains: 1/m for curvatures,
        dimensionless for stretch and shear).
    dq : (nv,) array
        Joint velocities.
    """

    base_pose: np.ndarray
    base_twist: np.ndarray
    q: np.ndarray
    dq: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "base_pose", as_rigid_transform(self.base_pose, "base_pose"))
        object.__setattr__(self, "base_twist", as_float_array(self.base_twist, (6,), "base_twist"))
        if self.q is None or np.ndim(self.q) != 1:
            raise field_error(StateError, "q", self.q, "must be a 1-D array of joint coordinates")
        q = as_float_array(self.q, np.shape(self.q), "q")
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "dq", as_float_array(self.dq, q.shape, "dq"))

    @classmethod
    def at_rest(cls, model, base_pose=None, q=None):
        """State with zero velocities; base at ``base_pose`` (identity) and joints at ``q`` (zero)."""
        return cls(
            base_pose=np.eye(4) if base_pose is None else base_pose,
            base_twist=np.zeros(6),
            q=np.zeros(model.nq) if q is None else q,
            dq=np.zeros(model.nv),
        )

    def check(self, model):
        """Raise :class:`StateError` unless the state's sizes fit ``model`` and its entries are
        still finite."""
        if self.q.shape != (model.nq,):
            raise field_error(StateError, "q", self.q.tolist(), f"must have shape ({model.nq},)")
        if self.dq.shape != (model.nv,):
            raise field_error(StateError, "dq", self.dq.tolist(), f"must have shape ({model.nv},)")
        self.check_finite()

    def check_finite(self):
        """Raise :class:`StateError` naming the array if a NaN or an inf was written into one
        after construction (one dot product per array, about 1.5 us in all)."""
        pose = self.base_pose.ravel()
        if math.isfinite(pose.dot(pose) + self.base_twist.dot(self.base_twist)
                         + self.q.dot(self.q) + self.dq.dot(self.dq)):
            return
        for name in ("base_pose", "base_twist", "q", "dq"):     # (or an overflow of the dots)
            array = getattr(self, name)
            if not np.all(np.isfinite(array)):
                raise field_error(StateError, name, array.tolist(),
                                  "must contain finite numbers only (changed after the State "
                                  "was built?)")


def check_state_for(model, state):
    """Raise :class:`StateError` unless ``model`` is a Model and ``state`` a State that fits it."""
    from softloco.model.model import Model

    if not isinstance(model, Model):
        raise field_error(StateError, "model", model, "must be a softloco Model")
    if not isinstance(state, State):
        raise field_error(StateError, "state", state, "must be a softloco State")
    state.check(model)
