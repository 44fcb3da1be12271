"""Mixed, forward and inverse dynamics of a free-floating tree (the paper's Appendix 3)."""

from typing import NamedTuple

import numpy as np

from softloco.dynamics.kernels import mixed_dynamics_kernel
from softloco.errors import SingularInertiaError, StateError, field_error
from softloco.state import check_state_for
from softloco.validation import as_float_array


class DynamicsResult(NamedTuple):
    """What one evaluation of the dynamics returns.

    Attributes
    ----------
    base_acceleration : (6,) array
        d eta_0/dt of the reference body, body frame, ``[m/s^2; rad/s^2]`` (the locomotion
        acceleration of eq. 22).
    joint_acceleration : (nv,) array
        Joint accelerations: the imposed ones and those computed (eq. 71).
    joint_torque : (nv,) array
        Actuation torques (generalised forces, passive spring-dampers excluded): the imposed ones
        and those computed (eq. 70).
    body_wrench : (nb, 6) array
        Wrench ``[N; N m]`` that each body's parent exerts on it through its joint, body frame,
        about the body origin (the reaction torques of the paper's Fig. 6b). Row 0: the wrench
        that drives an imposed base motion, zero for a free-floating base.
    body_acceleration : (nb, 6) array
        d eta_j/dt of every body, body frame.
    body_pose : (nb, 4, 4) array
        g_j of every body.
    """

    base_acceleration: np.ndarray
    joint_acceleration: np.ndarray
    joint_torque: np.ndarray
    body_wrench: np.ndarray
    body_acceleration: np.ndarray
    body_pose: np.ndarray


def _vector_or_zero(value, n, field):
    return np.zeros(n) if value is None else as_float_array(value, (n,), field, copy=False)


#: the empty arrays the kernels read as "no external wrench" and "no added inertia"
NO_WRENCH = np.zeros((0, 6))
NO_INERTIA = np.zeros((0, 6, 6))
NO_MODAL_INERTIA = np.zeros((0, 0, 0))
for _empty in (NO_WRENCH, NO_INERTIA, NO_MODAL_INERTIA):
    _empty.setflags(write=False)


def modal_inertia_or_none(model, added_modal_inertia):
    """``added_modal_inertia`` checked to be (nb, NE, 6 + NE), or the empty array for None."""
    if added_modal_inertia is None:
        return NO_MODAL_INERTIA
    NE = model.modal_point_shapes.shape[3]
    return as_float_array(added_modal_inertia, (model.nb, NE, 6 + NE), "added_modal_inertia",
                          copy=False)


def _imposed_mask(model, imposed):
    if imposed is None:
        return np.zeros(model.nv, dtype=np.bool_)
    mask = np.asarray(imposed)
    if mask.shape != (model.nv,) or mask.dtype != np.bool_:
        raise field_error(StateError, "imposed", imposed, f"must be a bool array of shape ({model.nv},)")
    for j in model.modal_bodies:
        start, count = model.modal_index[j, 1], model.modal_index[j, 0]
        if mask[start:start + count].any():
            raise field_error(StateError, "imposed", mask[start:start + count].tolist(),
                              f"modal coordinates of {model.body_names[j]!r} cannot be imposed")
    for j in model.multi_dof_bodies:
        start, dof = model.v_start[j], model.joint_dof[j]
        if mask[start:start + dof].any() != mask[start:start + dof].all():
            raise field_error(
                StateError, "imposed", mask[start:start + dof].tolist(),
                f"joint {model.joint_name_of_body(j)!r} must be imposed or free as a whole",
            )
    return mask


def mixed_dynamics(model, state, imposed=None, joint_acceleration=None, joint_torque=None,
                   external_wrench=None, added_inertia=None, base_acceleration=None,
                   added_modal_inertia=None):
    """Solve the mixed dynamics: imposed joints get torques, free joints get accelerations.

    Parameters
    ----------
    model : Model
    state : State
    imposed : (nv,) bool array, optional
        ``bo(j)``: True where the joint acceleration is imposed and its torque computed; False
        where the torque is imposed and its acceleration computed. All False by default.
    joint_acceleration : (nv,) array, optional
        Imposed joint accelerations (read where ``imposed``); zero by default.
    joint_torque : (nv,) array, optional
        Imposed actuation torques (read where not ``imposed``); zero by default. Passive
        spring-dampers of the joints (a beam's rheology) act in addition. At the modal
        coordinates of floating-frame bodies: generalized forces applied to the modes.
    external_wrench : (nb, 6) array, optional
        External wrench on each body, body frame, about the body origin, ``[N; N m]``.
        Gravity is added from ``model.gravity``; do not include it here.
    added_inertia : (nb, 6, 6) array, optional
        Acceleration-dependent load per body: the load is ``-added_inertia[j] @ eta_dot_j``
        (body frame). It enters the articulated inertias exactly (added mass).
    base_acceleration : (6,) array, optional
        Impose the reference body's acceleration ``d eta_0/dt`` (body frame) instead of
        computing it: the base becomes a moving clamp, and ``body_wrench[0]`` is the wrench that
        drives it. Free-floating (computed) by default.
    added_modal_inertia : (nb, NE, 6 + NE) array, optional
        The rest of an added inertia on floating-frame bodies (NE the model's largest mode
        count): row k of body j is ``[Mc_a[k] (6,), m_a[k] (NE,)]``, and the loads are
        ``-Mc_a eta_dot_j - m_a r_ddot`` on the modes and ``-Mc_a^T r_ddot`` on the body
        (what :func:`softloco.dynamics.points.project_point_loads` returns).

    Returns
    -------
    DynamicsResult
        The base (locomotion) acceleration, all joint accelerations and actuation torques, and
        the wrenches bodies transmit through their joints.
    """
    check_state_for(model, state)
    mask = _imposed_mask(model, imposed)
    ddq = _vector_or_zero(joint_acceleration, model.nv, "joint_acceleration")
    tau = _vector_or_zero(joint_torque, model.nv, "joint_torque")
    base_imposed = base_acceleration is not None
    base_ddq = _vector_or_zero(base_acceleration, 6, "base_acceleration")
    wrench = (NO_WRENCH if external_wrench is None
              else as_float_array(external_wrench, (model.nb, 6), "external_wrench", copy=False))
    added = (NO_INERTIA if added_inertia is None
             else as_float_array(added_inertia, (model.nb, 6, 6), "added_inertia", copy=False))
    try:
        return DynamicsResult(*mixed_dynamics_kernel(
            *model.kernel_arrays, state.base_pose, state.base_twist, state.q, state.dq, mask,
            ddq, tau, base_imposed, base_ddq, wrench, added,
            modal_inertia_or_none(model, added_modal_inertia),
        ))
    except SingularInertiaError as error:
        raise error.for_model(model) from None


def forward_dynamics(model, state, joint_torque=None, external_wrench=None, added_inertia=None,
                     base_acceleration=None, added_modal_inertia=None):
    """Forward dynamics: every joint torque imposed; see :func:`mixed_dynamics` for arguments."""
    return mixed_dynamics(model, state, imposed=None, joint_torque=joint_torque,
                          external_wrench=external_wrench, added_inertia=added_inertia,
                          base_acceleration=base_acceleration,
                          added_modal_inertia=added_modal_inertia)


def inverse_dynamics(model, state, joint_acceleration=None, external_wrench=None,
                     added_inertia=None, base_acceleration=None, added_modal_inertia=None):
    """Inverse dynamics: every joint acceleration imposed (modal coordinates stay free).

    For a free-floating system the base acceleration is still an output: the motion the
    reference body takes when the joints follow ``joint_acceleration``. With
    ``base_acceleration`` given, this is the classical inverse dynamics of a moving-base tree.
    See :func:`mixed_dynamics` for arguments.
    """
    return mixed_dynamics(model, state, imposed=model.joint_coordinates,
                          joint_acceleration=joint_acceleration,
                          external_wrench=external_wrench, added_inertia=added_inertia,
                          base_acceleration=base_acceleration,
                          added_modal_inertia=added_modal_inertia)
