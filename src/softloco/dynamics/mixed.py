"""Mixed, forward and inverse dynamics of a free-floating tree (the paper's Appendix 3).

Each call validates its inputs' types and shapes in Python and their values (finite numbers,
an admissible ``imposed`` mask) in compiled code, where the check costs nanoseconds; only when
that check fails does Python look again, to name the field. With a
:class:`~softloco.dynamics.workspace.Workspace`, a call allocates nothing and returns views
into it; without one, it runs in a workspace kept for the model and returns copies.
"""

import math

import numba
import numpy as np

from softloco.dynamics.kernels import mixed_dynamics_kernel
from softloco.dynamics.workspace import DynamicsResult, Workspace, shared_workspace, workspace_at
from softloco.errors import SingularInertiaError, StateError, field_error
from softloco.state import State, check_state_for
from softloco.validation import as_float_array

#: float64 arrays' dtype: ``is`` costs a third of ``==``; an equal dtype that is another object
#: takes the general path below, which returns the same array
_FLOAT64 = np.dtype(np.float64)


def _array(value, shape, field):
    """``value`` as a C-contiguous float64 array of ``shape`` (as it is when it already is one:
    its values are checked in compiled code), or a StateError naming ``field``."""
    if (type(value) is np.ndarray and value.dtype is _FLOAT64 and value.shape == shape
            and value.flags.c_contiguous):
        return value
    return np.ascontiguousarray(as_float_array(value, shape, field, copy=False))


#: the empty arrays the kernels read as "no external wrench" and "no added inertia" (writable
#: like the caller's arrays, so that both share one compiled specialisation; they have nothing
#: to write into)
NO_WRENCH = np.zeros((0, 6))
NO_INERTIA = np.zeros((0, 6, 6))
NO_MODAL_INERTIA = np.zeros((0, 0, 0))


def modal_inertia_or_none(model, added_modal_inertia):
    """``added_modal_inertia`` checked to be (nb, NE, 6 + NE), or the empty array for None."""
    if added_modal_inertia is None:
        return NO_MODAL_INERTIA
    NE = model.modal_point_shapes.shape[3]
    return _array(added_modal_inertia, (model.nb, NE, 6 + NE), "added_modal_inertia")


def _imposed_mask(model, imposed):
    """``imposed`` checked to be a (nv,) bool array (its admissibility: compiled,
    :func:`_admissible_mask`)."""
    mask = np.asarray(imposed)
    if mask.shape != (model.nv,) or mask.dtype != np.bool_:
        raise field_error(StateError, "imposed", imposed, f"must be a bool array of shape ({model.nv},)")
    return mask


def _check_mask(model, mask):
    """Raise the StateError naming what makes ``mask`` inadmissible (modal coordinates imposed,
    a multi-DoF joint imposed in part)."""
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


@numba.njit(cache=True, inline="always")
def _finite(array):
    """True if every entry of ``array`` is finite. Iterated with ``flat``: in compiled code
    ``ravel()`` costs about 40 ns per array (measured), five times the test of 16 entries."""
    for value in array.flat:
        if not math.isfinite(value):
            return False
    return True


@numba.njit(cache=True, inline="always")
def _admissible_mask(model, imposed):
    """True unless ``imposed`` imposes a modal coordinate or part of a multi-DoF joint."""
    for j in range(model.parent.shape[0]):
        s, d = model.v_start[j], model.joint_dof[j]
        for k in range(1, d):
            if imposed[s + k] != imposed[s]:
                return False
        ne, start = model.modal_index[j, 0], model.modal_index[j, 1]
        for k in range(ne):
            if imposed[start + k]:
                return False
    return True


#: what :func:`_checked_dynamics` found wrong with its inputs (0: nothing)
_STATE_NOT_FINITE, _MASK_INADMISSIBLE, _INPUT_NOT_FINITE = 1, 2, 3


@numba.njit(cache=True)
def _checked_dynamics(address, base_pose, base_twist, q, dq, imposed, ddq_imposed, tau_imposed,
                      base_imposed, base_acceleration, wrench, added, added_modal):
    """:func:`mixed_dynamics_kernel` with every output on the model of the workspace at
    ``address`` (:attr:`Workspace.address`: an integer crosses into compiled code faster
    than the structure), after a compiled check of the inputs' values; returns 0, or the code
    of what was wrong (nothing computed)."""
    ws = workspace_at(address)
    model = ws.model
    if not (_finite(base_pose) and _finite(base_twist) and _finite(q) and _finite(dq)):
        return _STATE_NOT_FINITE
    if not _admissible_mask(model, imposed):
        return _MASK_INADMISSIBLE
    if not (_finite(ddq_imposed) and _finite(tau_imposed) and _finite(base_acceleration)
            and _finite(wrench) and _finite(added) and _finite(added_modal)):
        return _INPUT_NOT_FINITE
    mixed_dynamics_kernel(model, ws, base_pose, base_twist, q, dq, imposed, ddq_imposed,
                          tau_imposed, base_imposed, base_acceleration, wrench, added,
                          added_modal, True)
    return 0


@numba.njit(cache=True)
def _checked_unloaded(address, base_pose, base_twist, q, dq, inverse, given, base_imposed,
                      base_acceleration):
    """:func:`_checked_dynamics` without loads, every coordinate free (``inverse`` False,
    ``given`` (nv,) the torques) or every joint coordinate imposed (True, ``given`` the joint
    accelerations): the workspace's own arrays stand for the inputs not given, so that a call
    from Python unboxes 6 arrays instead of 11 (about 50 ns each)."""
    ws = workspace_at(address)
    if inverse:
        mask, ddq, tau = ws.joint_coordinates, given, ws.zero_coordinates
    else:
        mask, ddq, tau = ws.free, ws.zero_coordinates, given
    return _checked_dynamics(address, base_pose, base_twist, q, dq, mask, ddq, tau, base_imposed,
                             base_acceleration, ws.no_wrench, ws.no_inertia,
                             ws.no_modal_inertia)


def mixed_dynamics(model, state, imposed=None, joint_acceleration=None, joint_torque=None,
                   external_wrench=None, added_inertia=None, base_acceleration=None,
                   added_modal_inertia=None, workspace=None):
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
    workspace : Workspace, optional
        Work arrays made for ``model`` (:class:`~softloco.dynamics.workspace.Workspace`): the
        call allocates nothing and returns ``workspace.result``, views that the next call with
        this workspace overwrites. Without one, the result is the caller's own copy.

    Returns
    -------
    DynamicsResult
        The base (locomotion) acceleration, all joint accelerations and actuation torques, and
        the wrenches bodies transmit through their joints.
    """
    mask = None if imposed is None else _imposed_mask(model, imposed)
    return _solve(model, state, mask, joint_acceleration, joint_torque, external_wrench,
                  added_inertia, base_acceleration, added_modal_inertia, workspace)


def _solve(model, state, mask, joint_acceleration, joint_torque, external_wrench, added_inertia,
           base_acceleration, added_modal_inertia, workspace):
    """:func:`mixed_dynamics` with ``mask`` a checked (nv,) bool array, or None (nothing
    imposed)."""
    if workspace is None:
        shared = shared_workspace(model)
        with shared.lock:
            result = _solve(model, state, mask, joint_acceleration, joint_torque,
                            external_wrench, added_inertia, base_acceleration,
                            added_modal_inertia, shared)
            return DynamicsResult(*(array.copy() for array in result))
    if workspace.__class__ is not Workspace or workspace.model is not model:
        check_state_for(model, state)
        raise field_error(StateError, "workspace", workspace,
                          "must be a softloco Workspace made for this model (Workspace(model))")
    if state.__class__ is not State or state.q.shape[0] != model.nv:
        check_state_for(model, state)
    # forward or inverse dynamics without loads: compiled code supplies the missing inputs
    inverse = mask is model.joint_coordinates and joint_torque is None
    unloaded = (external_wrench is None and added_inertia is None
                and added_modal_inertia is None
                and (inverse or (mask is None and joint_acceleration is None)))
    if mask is None:
        mask = workspace.free
    zeros = workspace.zero_coordinates
    ddq = zeros if joint_acceleration is None else _array(joint_acceleration, zeros.shape,
                                                          "joint_acceleration")
    tau = zeros if joint_torque is None else _array(joint_torque, zeros.shape, "joint_torque")
    base_imposed = base_acceleration is not None
    base_ddq = (_array(base_acceleration, (6,), "base_acceleration") if base_imposed
                else workspace.zero_twist)
    wrench = (NO_WRENCH if external_wrench is None
              else _array(external_wrench, (model.nb, 6), "external_wrench"))
    added = (NO_INERTIA if added_inertia is None
             else _array(added_inertia, (model.nb, 6, 6), "added_inertia"))
    modal = (NO_MODAL_INERTIA if added_modal_inertia is None
             else modal_inertia_or_none(model, added_modal_inertia))
    try:
        if unloaded:
            code = _checked_unloaded(workspace.address, state.base_pose, state.base_twist,
                                     state.q, state.dq, inverse, ddq if inverse else tau,
                                     base_imposed, base_ddq)
        else:
            code = _checked_dynamics(workspace.address, state.base_pose, state.base_twist,
                                     state.q, state.dq, mask, ddq, tau, base_imposed, base_ddq,
                                     wrench, added, modal)
    except SingularInertiaError as error:
        raise error.for_model(model) from None
    if code:
        _report(model, state, code, mask, ddq, tau, base_ddq, wrench, added, modal)
    return workspace.result


def _report(model, state, code, mask, ddq, tau, base_ddq, wrench, added, modal):
    """Raise the StateError naming the input that :func:`_checked_dynamics` found wrong."""
    if code == _STATE_NOT_FINITE:
        state.check_finite()
    elif code == _MASK_INADMISSIBLE:
        _check_mask(model, mask)
    for value, field in ((ddq, "joint_acceleration"), (tau, "joint_torque"),
                         (base_ddq, "base_acceleration"), (wrench, "external_wrench"),
                         (added, "added_inertia"), (modal, "added_modal_inertia")):
        as_float_array(value, value.shape, field, copy=False)


def forward_dynamics(model, state, joint_torque=None, external_wrench=None, added_inertia=None,
                     base_acceleration=None, added_modal_inertia=None, workspace=None):
    """Forward dynamics: every joint torque imposed; see :func:`mixed_dynamics` for arguments."""
    return _solve(model, state, None, None, joint_torque, external_wrench, added_inertia,
                  base_acceleration, added_modal_inertia, workspace)


def inverse_dynamics(model, state, joint_acceleration=None, external_wrench=None,
                     added_inertia=None, base_acceleration=None, added_modal_inertia=None,
                     workspace=None):
    """Inverse dynamics: every joint acceleration imposed (modal coordinates stay free).

    For a free-floating system the base acceleration is still an output: the motion the
    reference body takes when the joints follow ``joint_acceleration``. With
    ``base_acceleration`` given, this is the classical inverse dynamics of a moving-base tree.
    See :func:`mixed_dynamics` for arguments.
    """
    return _solve(model, state, model.joint_coordinates, joint_acceleration, None,
                  external_wrench, added_inertia, base_acceleration, added_modal_inertia,
                  workspace)
