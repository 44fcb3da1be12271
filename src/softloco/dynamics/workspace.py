"""Reusable work arrays of the dynamics kernels, like Pinocchio's ``Data``.

A :class:`Workspace` holds every array the mixed algorithm (:mod:`softloco.dynamics.kernels`)
writes for one model: the passes' intermediate quantities and the outputs. A call given a
workspace allocates nothing, and its results are views into the workspace: they hold the
values of the latest call made with that workspace (copy them to keep them). Build one per
model and per thread of calls::

    ws = softloco.Workspace(model)
    result = softloco.forward_dynamics(model, state, joint_torque=tau, workspace=ws)

Compiled side: :class:`WorkspaceData`, a Numba ``StructRef`` with named fields (one object
crosses into compiled code). Fields, world axes about each body's own origin p_j unless said
otherwise (nb bodies, nv coordinates, NE the largest mode count):

==================  ================  ==========================================================
field               shape             meaning
==================  ================  ==========================================================
poses               (nb, 4, 4)        g_j with the base's translation removed (base-centred)
body_pose           (nb, 4, 4)        g_j, world (output)
V                   (nb, 6)           twists
body_twist          (nb, 6)           eta_j, body frame
S                   (nv, 6)           joint motion subspaces, one row per coordinate
c                   (nb, 6)           velocity-product accelerations nu_j (eq. 55)
joint_g, joint_S,   (nb, 4, 4),       every joint's relative pose, body-frame motion subspace
joint_nu            (nb, 6, 6), (nb, 6)  and ``dS/dt dq`` (zero but for exponential joints)
tip_h, tip_J,       (nb, 4, 4),       tip section of modal bodies in their floating frame:
tip_J_dot_dr        (nb, 6, NE), (nb, 6)  pose, Jacobian, ``dJ/dt dr``
distal, V_distal    (nb, 4, 4), (nb, 6)  tip section pose (base-centred) and twist (about p_j)
S_tip, c_tip        (nb, 6, NE), (nb, 6)  tip motion per unit modal velocity, its bias
IA, pA              (nb, 6, 6), (nb, 6)   articulated inertias M_j^+ and bias wrenches -F_j^+
U, D_inv, u         (nv, 6), (nv, 6), (nv,)  eqs. 58-61 per coordinate
Mc, m, e, m_inv     (nb, NE, 6), (nb, NE, NE), (nb, NE), (nb, NE, NE)  modal rows (eqs. 63-68)
A, A_distal         (nb, 6)           accelerations of the bodies and of their tip sections
base_acceleration   (6,)              d eta_0/dt, body frame (output)
ddq, tau            (nv,)             joint accelerations and actuation torques (outputs)
body_wrench         (nb, 6)           wrench from the parent through joint j, body frame (output)
body_acceleration   (nb, 6)           d eta_j/dt, body frame (output)
==================  ================  ==========================================================

The remaining fields are (6,), (6, 6), (4, 4), (NE, NE), (6, NE) and (2, NE) scratch of the
passes; the inputs of a call that gives none (``free`` and ``joint_coordinates``, (nv,) bool
masks, ``zero_coordinates``, ``zero_twist``, and the empty ``no_wrench``, ``no_inertia``,
``no_modal_inertia``: compiled code reads them, so a call from Python passes fewer arrays, each
about 50 ns); and ``model``, the model's :class:`~softloco.model.data.ModelData` (a call from
Python then passes one structure). The public calls pass not even that: a structure costs about 1 us
to pass from Python (Numba types it by a call into Python), an integer about 0.05 us, so they
pass :attr:`Workspace.address` and compiled code rebuilds the structure
(:func:`workspace_at`).
"""

import threading
import weakref
from typing import NamedTuple

import numba
import numpy as np
from numba.core import cgutils, types
from numba.experimental import structref
from numba.extending import intrinsic

from softloco.errors import StateError, field_error
from softloco.model.data import MODEL_DATA_TYPE
from softloco.model.model import Model


@structref.register
class WorkspaceDataType(types.StructRef):
    """Numba type of :class:`WorkspaceData`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(kind)) for name, kind in fields)


class WorkspaceData(structref.StructRefProxy):
    """The compiled side of a :class:`Workspace` (built by :func:`new_workspace_data`)."""


structref.define_boxing(WorkspaceDataType, WorkspaceData)

_ARRAYS = {
    1: ("base_acceleration", "ddq", "tau", "u", "relative", "twist", "momentum",
        "wrench", "pa", "pa_parent", "gamma", "scratch", "arm", "a", "f", "psi", "psi_dot"),
    2: ("V", "body_twist", "S", "c", "joint_nu", "tip_J_dot_dr", "V_distal", "c_tip", "pA", "U",
        "D_inv", "e", "A", "A_distal", "body_wrench", "body_acceleration", "D", "W",
        "L", "L_inv", "Ia", "Ia_parent", "added", "exp_psi", "work3", "L_modal",
        "L_inv_modal", "base_inverse", "modal_W", "modal_vector"),
    3: ("poses", "body_pose", "joint_g", "joint_S", "tip_h", "tip_J", "distal", "S_tip", "IA",
        "Mc", "m", "m_inv"),
}
#: the inputs of a call that gives none (never written): no coordinate imposed or every joint
#: coordinate imposed (bool, nv), zero coordinates and twist, no wrench or added inertia
_INPUTS = (("free", types.Array(types.bool_, 1, "C")),
           ("joint_coordinates", types.Array(types.bool_, 1, "C")),
           ("zero_coordinates", types.Array(types.float64, 1, "C")),
           ("zero_twist", types.Array(types.float64, 1, "C")),
           ("no_wrench", types.Array(types.float64, 2, "C")),
           ("no_inertia", types.Array(types.float64, 3, "C")),
           ("no_modal_inertia", types.Array(types.float64, 3, "C")))
FIELDS = tuple((name, types.Array(types.float64, ndim, "C"))
               for ndim, names in _ARRAYS.items() for name in names) + _INPUTS + (
    ("model", MODEL_DATA_TYPE),)
WORKSPACE_TYPE = WorkspaceDataType(list(FIELDS))


@numba.njit(cache=True)
def new_workspace_data(model, nb, nv, NE, joint_coordinates):
    """A :class:`WorkspaceData` for the :class:`~softloco.model.data.ModelData` ``model`` of nb
    bodies, nv coordinates and NE modes at most (arrays zeroed; ``ws.model`` is ``model``, so
    that a call from Python passes one structure); ``joint_coordinates`` (nv,) bool, True at
    the joints' (not modal) coordinates, is copied."""
    ws = structref.new(WORKSPACE_TYPE)
    ws.model = model
    ws.free = np.zeros(nv, dtype=np.bool_)
    ws.joint_coordinates = joint_coordinates.copy()
    ws.zero_coordinates = np.zeros(nv)
    ws.zero_twist = np.zeros(6)
    ws.no_wrench = np.zeros((0, 6))
    ws.no_inertia = np.zeros((0, 6, 6))
    ws.no_modal_inertia = np.zeros((0, 0, 0))
    ws.base_acceleration = np.zeros(6)
    ws.ddq = np.zeros(nv)
    ws.tau = np.zeros(nv)
    ws.u = np.zeros(nv)
    ws.relative = np.zeros(6)
    ws.twist = np.zeros(6)
    ws.momentum = np.zeros(6)
    ws.wrench = np.zeros(6)
    ws.pa = np.zeros(6)
    ws.pa_parent = np.zeros(6)
    ws.gamma = np.zeros(6)
    ws.scratch = np.zeros(6)
    ws.arm = np.zeros(3)
    ws.a = np.zeros(6)
    ws.f = np.zeros(6)
    ws.psi = np.zeros(6)
    ws.psi_dot = np.zeros(6)
    ws.V = np.zeros((nb, 6))
    ws.body_twist = np.zeros((nb, 6))
    ws.S = np.zeros((nv, 6))
    ws.c = np.zeros((nb, 6))
    ws.joint_nu = np.zeros((nb, 6))
    ws.tip_J_dot_dr = np.zeros((nb, 6))
    ws.V_distal = np.zeros((nb, 6))
    ws.c_tip = np.zeros((nb, 6))
    ws.pA = np.zeros((nb, 6))
    ws.U = np.zeros((nv, 6))
    ws.D_inv = np.zeros((nv, 6))
    ws.e = np.zeros((nb, NE))
    ws.A = np.zeros((nb, 6))
    ws.A_distal = np.zeros((nb, 6))
    ws.body_wrench = np.zeros((nb, 6))
    ws.body_acceleration = np.zeros((nb, 6))
    ws.D = np.zeros((6, 6))
    ws.W = np.zeros((6, 6))
    ws.L = np.zeros((6, 6))
    ws.L_inv = np.zeros((6, 6))
    ws.Ia = np.zeros((6, 6))
    ws.Ia_parent = np.zeros((6, 6))
    ws.added = np.zeros((6, 6))
    ws.exp_psi = np.zeros((4, 4))
    ws.work3 = np.zeros((7, 3))
    ws.modal_W = np.zeros((6, NE))
    ws.modal_vector = np.zeros((2, NE))
    ws.L_modal = np.zeros((NE, NE))
    ws.L_inv_modal = np.zeros((NE, NE))
    ws.base_inverse = np.zeros((6, 6))
    ws.poses = np.zeros((nb, 4, 4))
    ws.body_pose = np.zeros((nb, 4, 4))
    ws.joint_g = np.zeros((nb, 4, 4))
    ws.joint_S = np.zeros((nb, 6, 6))
    ws.tip_h = np.zeros((nb, 4, 4))
    ws.tip_J = np.zeros((nb, 6, NE))
    ws.distal = np.zeros((nb, 4, 4))
    ws.S_tip = np.zeros((nb, 6, NE))
    ws.IA = np.zeros((nb, 6, 6))
    ws.Mc = np.zeros((nb, NE, 6))
    ws.m = np.zeros((nb, NE, NE))
    ws.m_inv = np.zeros((nb, NE, NE))
    return ws


@intrinsic
def _meminfo_address(typingctx, ws):
    """The address of the structure ``ws``'s meminfo, an integer (no reference taken)."""
    def codegen(context, builder, signature, args):
        meminfo = cgutils.create_struct_proxy(signature.args[0])(
            context, builder, value=args[0]).meminfo
        return builder.ptrtoint(meminfo, cgutils.intp_t)
    return types.intp(ws), codegen


@intrinsic
def workspace_at(typingctx, address):
    """The :class:`WorkspaceData` whose meminfo is at ``address`` (from :func:`address_of`),
    a new reference, in compiled code. Passing a structure from Python costs about 1 us (its
    Numba type is found by a Python call); an integer, about 0.05 us. The address is valid
    while the Python proxy it was taken from lives (:class:`Workspace` keeps it)."""
    def codegen(context, builder, signature, args):
        ws = cgutils.create_struct_proxy(WORKSPACE_TYPE)(context, builder)
        ws.meminfo = builder.inttoptr(args[0], cgutils.voidptr_t)
        value = ws._getvalue()
        context.nrt.incref(builder, WORKSPACE_TYPE, value)
        return value
    return WORKSPACE_TYPE(types.intp), codegen


@numba.njit(cache=True)
def address_of(ws):
    """The address :func:`workspace_at` takes, of the :class:`WorkspaceData` ``ws``."""
    return _meminfo_address(ws)


@numba.njit(cache=True)
def _outputs(ws):
    return (ws.base_acceleration, ws.ddq, ws.tau, ws.body_wrench, ws.body_acceleration,
            ws.body_pose)


@numba.njit(cache=True)
def _inputs(ws):
    return ws.free, ws.zero_coordinates, ws.zero_twist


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


class Workspace:
    """Preallocated work arrays and outputs of the dynamics of one model (see the module).

    Parameters
    ----------
    model : Model

    Attributes
    ----------
    model : Model               the model it was made for (a call with another raises).
    data : WorkspaceData        the compiled side.
    address : int               where ``data`` is, for :func:`workspace_at` (valid while
                                this workspace lives).
    result : DynamicsResult     views into the outputs, rewritten by every call.
    """

    def __init__(self, model):
        if not isinstance(model, Model):
            raise field_error(StateError, "model", model, "must be a softloco Model")
        self.model = model
        self.data = new_workspace_data(model.data, model.nb, model.nv,
                                       model.modal_point_shapes.shape[3],
                                       model.joint_coordinates)
        self.result = DynamicsResult(*_outputs(self.data))
        #: what compiled entry points take in place of ``data`` (:func:`workspace_at`)
        self.address = address_of(self.data)
        #: the inputs of a call that gives none: no coordinate imposed, zero vectors (writable
        #: like the caller's arrays, so both share one compiled specialisation; never written;
        #: views of the fields of ``data`` that compiled code reads in their place)
        self.free, self.zero_coordinates, self.zero_twist = _inputs(self.data)
        #: held while a call without a workspace uses the model's shared one
        self.lock = threading.Lock()

    def __repr__(self):
        return f"Workspace(model with {self.model.nb} bodies, nv={self.model.nv})"


#: the workspace of each model's calls made without one
_SHARED = weakref.WeakKeyDictionary()


def shared_workspace(model):
    """The :class:`Workspace` that calls on ``model`` made without one use (hold its
    ``lock`` while using it, and copy what you keep)."""
    workspace = _SHARED.get(model)
    if workspace is None:
        workspace = _SHARED[model] = Workspace(model)
    return workspace
