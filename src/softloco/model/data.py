"""What the compiled kernels read of a model: one Numba structure with named fields.

:class:`ModelData` holds the arrays of :class:`softloco.model.Model` that the dynamics kernels
read, by name (``model.parent``, ``model.joint_basis``, ...), in a Numba ``StructRef``: one
object crosses from Python into compiled code instead of some twenty arrays, so a call pays the
argument conversion once (about 0.3 us against 2.5 us for twenty arrays). The fields are the
model's own read-only arrays (no copy).

Fields (nb bodies, nv coordinates, NE the largest mode count, P modal section points)
-------------------------------------------------------------------------------------
parent, joint_kind, joint_dof, v_start : (nb,) int64
joint_placement : (nb, 4, 4)        joint frame in the parent frame.
joint_basis : (nb, 6, 6)            motion basis B, child frame (first ``joint_dof`` columns).
joint_offset : (nb, 6)              joint twist at q = 0.
joint_stiffness, joint_damping : (nv, 6)  rows of the joints' passive K and C.
body_mass : (nb,) kg; body_com : (nb, 3) m; body_rotational_inertia : (nb, 3, 3) kg m^2.
gravity : (3,)                      world gravitational acceleration, m/s^2.
modal_index : (nb, 4) int64         per body: mode count, first modal coordinate, first section
                                    point, point count (zeros for rigid bodies).
modal_tip_shapes : (nb, 2, 3, NE)   Phi_d, Phi_r at the tip section.
modal_length : (nb,)                modal body lengths, m.
modal_point_scalars : (P, 2)        abscissa X and quadrature weight of each section point.
modal_point_inertia : (P, 6, 6)     section inertia per unit length.
modal_point_shapes : (P, 2, 3, NE)  Phi_d, Phi_r at each point.
modal_stiffness, modal_damping : (nb, NE, NE)
has_modal : bool                    some body has modes.
"""

import numba
import numpy as np
from numba.core import types
from numba.experimental import structref


@structref.register
class ModelDataType(types.StructRef):
    """Numba type of :class:`ModelData`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(kind)) for name, kind in fields)


class ModelData(structref.StructRefProxy):
    """A model's kernel arrays as one compiled structure (built by :func:`model_data`)."""


structref.define_boxing(ModelDataType, ModelData)


def _array(dtype, ndim):
    return types.Array(dtype, ndim, "C", readonly=True)


_INT = types.int64
_FLOAT = types.float64
FIELDS = (
    ("parent", _array(_INT, 1)), ("joint_kind", _array(_INT, 1)),
    ("joint_dof", _array(_INT, 1)), ("v_start", _array(_INT, 1)),
    ("joint_placement", _array(_FLOAT, 3)), ("joint_basis", _array(_FLOAT, 3)),
    ("joint_offset", _array(_FLOAT, 2)), ("joint_stiffness", _array(_FLOAT, 2)),
    ("joint_damping", _array(_FLOAT, 2)), ("body_mass", _array(_FLOAT, 1)),
    ("body_com", _array(_FLOAT, 2)), ("body_rotational_inertia", _array(_FLOAT, 3)),
    ("gravity", _array(_FLOAT, 1)), ("modal_index", _array(_INT, 2)),
    ("modal_tip_shapes", _array(_FLOAT, 4)), ("modal_length", _array(_FLOAT, 1)),
    ("modal_point_scalars", _array(_FLOAT, 2)), ("modal_point_inertia", _array(_FLOAT, 3)),
    ("modal_point_shapes", _array(_FLOAT, 4)), ("modal_stiffness", _array(_FLOAT, 3)),
    ("modal_damping", _array(_FLOAT, 3)), ("has_modal", types.boolean),
)
FIELD_NAMES = tuple(name for name, _ in FIELDS)
MODEL_DATA_TYPE = ModelDataType(list(FIELDS))


@numba.njit(cache=True)
def _new_model_data(parent, joint_kind, joint_dof, v_start, joint_placement, joint_basis,
                    joint_offset, joint_stiffness, joint_damping, body_mass, body_com,
                    body_rotational_inertia, gravity, modal_index, modal_tip_shapes,
                    modal_length, modal_point_scalars, modal_point_inertia, modal_point_shapes,
                    modal_stiffness, modal_damping, has_modal):
    data = structref.new(MODEL_DATA_TYPE)
    data.parent = parent
    data.joint_kind = joint_kind
    data.joint_dof = joint_dof
    data.v_start = v_start
    data.joint_placement = joint_placement
    data.joint_basis = joint_basis
    data.joint_offset = joint_offset
    data.joint_stiffness = joint_stiffness
    data.joint_damping = joint_damping
    data.body_mass = body_mass
    data.body_com = body_com
    data.body_rotational_inertia = body_rotational_inertia
    data.gravity = gravity
    data.modal_index = modal_index
    data.modal_tip_shapes = modal_tip_shapes
    data.modal_length = modal_length
    data.modal_point_scalars = modal_point_scalars
    data.modal_point_inertia = modal_point_inertia
    data.modal_point_shapes = modal_point_shapes
    data.modal_stiffness = modal_stiffness
    data.modal_damping = modal_damping
    data.has_modal = has_modal
    return data


def _frozen(array, dtype):
    array = np.ascontiguousarray(array, dtype=dtype)
    if array.flags.writeable:
        array = array.copy()
        array.setflags(write=False)
    return array


def model_arrays(model):
    """``{name: array}`` of the arrays of ``model`` that :class:`ModelData` holds."""
    return {name: getattr(model, name) for name in FIELD_NAMES[:-1]}


def model_data(model, gravity=None):
    """The :class:`ModelData` of ``model`` (its own arrays); ``gravity`` (3,) replaces the
    model's gravity (statics' load continuation)."""
    arrays = model_arrays(model)
    if gravity is not None:
        arrays["gravity"] = np.asarray(gravity, dtype=float)
    for name, kind in FIELDS[:-1]:
        arrays[name] = _frozen(arrays[name], np.int64 if kind.dtype == _INT else np.float64)
    return _new_model_data(*(arrays[name] for name in FIELD_NAMES[:-1]),
                           bool(model.modal_bodies))
