"""The right-hand side the integrators advance: state vector, joint laws, loads, dynamics.

State vector (one flat (n,) float64 array, blocks in this order):

======================  =======  ==========================================================
block                   size     meaning
======================  =======  ==========================================================
``theta``               6        base pose in a local chart: ``g_0 = anchor exp(theta^)``
``base_twist``          6        eta_0, body frame, ``[m/s; rad/s]``
``q``                   nq       joint coordinates (the modal coordinates of floating-frame
                                 bodies are blocks of q, so they need no block of their own)
``dq``                  nv       joint velocities
``z``                   nc       controller states: the integrals of the PID terms and the
                                 outputs of the rate-limited actuators
                                 (:class:`~softloco.integrate.laws.PD` and
                                 :class:`~softloco.integrate.laws.BasePD` with ``ki`` or
                                 ``rate_limit``), and the integrals and servo states of a
                                 :class:`~softloco.integrate.wingbeat.WingbeatControl`, from
                                 0 at t = 0
======================  =======  ==========================================================

The chart's ``anchor`` (4, 4) is the base pose at the start of the current step; ``theta`` is
reset to zero after every step (Runge-Kutta-Munthe-Kaas), and ``d theta/dt = T(theta)^-1 eta_0``
with ``T`` the right tangent operator of SE(3). Imposed joint coordinates are overwritten by
their laws at every evaluation, and their derivatives are the laws' derivatives.

Loads. The point loads of :mod:`softloco.loads` (a :class:`~softloco.loads.points.LoadTable`)
are evaluated inside the compiled evaluation: point kinematics, per-point densities, projection
(:func:`softloco.loads.points.evaluate_point_loads`). Other loads (the interface of
docs/integration.md) are Python objects: when there are any, or any ``User*`` law, each
evaluation calls Python once through ``numba.objmode`` (about 2 us plus the loads' own time).

Compilation. Every compiled function that calls the dynamics kernels, directly or through
other compiled functions, links them and re-optimises them (6-12 s each on this machine). So
only :func:`derivative` and the driver's ``_sample`` call the kernels (:func:`energies`, a
thin wrapper of the invariants kernel, is inlined where it is called); the integrators'
functions that call :func:`derivative` are ``inline="always"`` and compile inside the step
loop's entry point, one per method family (:func:`softloco.integrate.driver.advance_explicit`,
:func:`softloco.integrate.driver.advance_radau`), which compiles that family's steps only.
"""

import itertools
import weakref
from typing import NamedTuple

import numba
import numpy as np
from numba.core import types
from numba.extending import overload

from softloco._numba_cache import opaque
from softloco.dynamics.kernels import dynamics_passes, kinematics_pass
from softloco.dynamics.kinematics import system_invariants
from softloco.errors import StateError, field_error
from softloco.integrate.laws import (
    apply_motions,
    base_control,
    evaluate_python_laws,
    time_law_values,
    torque_law_values,
)
from softloco.integrate.wingbeat import modulate_motions
from softloco.loads.interface import sum_loads
from softloco.loads.points import evaluate_point_loads
from softloco.spatial.action import compose_into
from softloco.spatial.lie import exp_se3, tangent_se3_inv_into

#: offset of the joint coordinates in the state vector
Q_START = 12


class RunSystem(NamedTuple):
    """The compiled inputs of one run (everything the right-hand side reads).

    model : ModelData       ``model.data`` (what the dynamics kernels read).
    workspace : WorkspaceData  the dynamics' work arrays (``Workspace(model).data``).
    points : PointTable     ``model.point_table``.
    modal_index : (nb, 4)   ``model.modal_index``.
    gravity : (3,)          ``model.gravity`` (m/s^2, world).
    point_loads : LoadTable the compiled point loads.
    motion : PointMotion    work arrays of the point kinematics.
    scratch : PointScratch  work arrays of the point loads.
    laws : LawTable         compiled motion and torque laws.
    imposed : (nv,) bool    coordinates whose motion is imposed.
    fixed_base : bool       True: d eta_0/dt = 0 (a clamp, or a uniformly moving base).
    python_key : int        the run's :class:`PythonInputs` (its ``key``; 0: none), which the
                            compiled code's calls into Python look up.
    python_laws : int       number of :class:`UserMotion` laws (evaluated in Python).
    python_forces : bool    True if loads or :class:`UserTorque` laws must be called.
    added_inertia : bool    True if a load may add inertia (a point load with a nonzero added
                            inertia density, or a Python load); False: the dynamics get an
                            empty added inertia and skip its terms (about 5 us per evaluation
                            for 20 bodies).
    nq, nv : int            joint coordinate and velocity counts.
    nc : int                controller state count (the last block of the state vector).
    """

    model: object
    workspace: object
    points: tuple
    modal_index: np.ndarray
    gravity: np.ndarray
    point_loads: tuple
    motion: tuple
    scratch: tuple
    laws: tuple
    imposed: np.ndarray
    fixed_base: bool
    python_key: int
    python_laws: int
    python_forces: bool
    added_inertia: bool
    nq: int
    nv: int
    nc: int


def state_size(system):
    """Length n of the state vector of ``system``."""
    return Q_START + system.nq + system.nv + system.nc


@numba.njit(cache=True, inline="always")
def controller_start(system):
    """Offset of the controller states z in the state vector."""
    return Q_START + system.nq + system.nv


#: key -> the live :class:`PythonInputs` of that key (an entry goes with its run)
_PYTHON_INPUTS = weakref.WeakValueDictionary()
_KEYS = itertools.count(1)


class PythonInputs:
    """The Python side of a run: :class:`UserMotion` laws, :class:`UserTorque` laws and loads
    (the interface of :mod:`softloco.loads`).

    Each has its own ``key`` (an int >= 1), which the run's :class:`RunSystem` carries into
    compiled code; the compiled code's calls into Python find these inputs by it, so runs
    nested in a Python load or running in other threads each call their own."""

    def __init__(self, model, python_laws=(), python_torques=(), loads=()):
        self.model = model
        self.python_laws = tuple(python_laws)
        self.python_torques = tuple(python_torques)
        self.loads = tuple(loads)
        self.key = next(_KEYS)
        _PYTHON_INPUTS[self.key] = self

    def motion_values(self, t):
        """(P, 3) values ``r, r_dot, r_ddot`` of the Python time laws at ``t``."""
        return evaluate_python_laws(self.python_laws, t)

    def forces(self, t, poses, body_twists, base_pose, base_twist, q, dq):
        """Summed load wrenches, added inertias, the Python torques plus the loads'
        generalized forces (nv,) and added modal inertias at ``t``. The loads and laws get the
        arrays read-only (they are the compiled evaluation's own: a write would change what it
        integrates)."""
        for array in (poses, body_twists, base_pose, base_twist, q, dq):
            array.setflags(write=False)
        wrench, added, tau, modal = sum_loads(self.loads, t, self.model, poses, body_twists, q,
                                              dq)
        for dof, law in self.python_torques:
            value = law.function(t, q, dq, base_pose, base_twist)
            try:
                tau[dof] += value
            except (TypeError, ValueError):
                raise field_error(StateError, f"UserTorque function of coordinate {dof}", value,
                                  "must return a number (N m or N)") from None
        return (np.zeros((0, 6)) if wrench is None else wrench,
                np.zeros((0, 6, 6)) if added is None else added, tau,
                np.zeros((0, 0, 0)) if modal is None else modal)


def _python_motion_values(key, t):
    return _PYTHON_INPUTS[key].motion_values(t)


def _python_forces(key, t, poses, body_twists, base_pose, base_twist, q, dq):
    return _PYTHON_INPUTS[key].forces(t, poses, body_twists, base_pose, base_twist, q, dq)


@numba.njit(cache=True)
def _call_python_motions(key, t):
    with numba.objmode(values="float64[:, :]"):
        values = _python_motion_values(key, t)
    return values


@numba.njit(cache=True)
def _call_python_forces(key, t, poses, twists, base_pose, base_twist, q, dq):
    with numba.objmode(wrench="float64[:, :]", added="float64[:, :, :]", extra="float64[:]",
                       modal="float64[:, :, :]"):
        wrench, added, extra, modal = _python_forces(key, t, poses, twists, base_pose,
                                                     base_twist, q, dq)
    return wrench, added, extra, modal


def _with_motion_control(control, laws, values, t, base_pose, base_twist, z, z_rate):
    """Modulate the time-law ``values`` (L, 3) by the motion controller ``control`` (a
    :class:`~softloco.integrate.wingbeat.WingbeatTable`) at the base pose and twist; writes the
    rates of its states into ``z_rate``. Compiled through :func:`_with_motion_control_typed`."""


@overload(_with_motion_control, inline="always")
def _with_motion_control_typed(control, laws, values, t, base_pose, base_twist, z, z_rate):
    """:func:`_with_motion_control` chosen by type: nothing is compiled in without a motion
    controller (``control`` None), as for the base controllers."""
    if isinstance(control, types.NoneType):
        return lambda control, laws, values, t, base_pose, base_twist, z, z_rate: None

    def apply(control, laws, values, t, base_pose, base_twist, z, z_rate):
        modulate_motions(control, laws, values, t, base_pose, base_twist, z, z_rate)
    return apply


@numba.njit(cache=True)
def joint_inputs(system, t, base_pose, base_twist, q, dq, z, z_rate):
    """Joint state with imposed coordinates from their laws (modulated by a motion controller
    at the base pose (4, 4) and twist (6,)), imposed accelerations, torques at the controller
    states ``z`` (nc,); writes the rates of the joint controllers' states into ``z_rate``
    (nc,)."""
    laws = system.laws
    python_values = (_call_python_motions(system.python_key, t) if system.python_laws > 0
                     else np.empty((0, 3)))
    values = np.empty((laws.law_kind.shape[0], 3))
    time_law_values(laws, python_values, t, values)
    _with_motion_control(laws.motion_control, laws, values, t, base_pose, base_twist, z, z_rate)
    nq, nv = q.shape[0], system.nv
    work = np.empty(nq + 3 * nv)        # one allocation for the four outputs
    q_eff, dq_eff = work[:nq], work[nq:nq + nv]
    ddq_imposed, tau = work[nq + nv:nq + 2 * nv], work[nq + 2 * nv:]
    q_eff[:], dq_eff[:], tau[:] = q, dq, 0.0
    apply_motions(laws, values, q_eff, dq_eff, ddq_imposed)
    torque_law_values(laws, values, q_eff, dq_eff, z, tau, z_rate)
    return q_eff, dq_eff, ddq_imposed, tau


@numba.njit(cache=True, inline="always")
def _add_into(total, part):
    """total += part (same shape), or nothing when ``part`` is empty."""
    if part.shape[0] > 0:
        total += part


@numba.njit(cache=True, inline="always")
def _loads(system, t, base_pose, base_twist, q, dq, tau, flow_given):
    """External wrenches (nb, 6), added inertias (nb, 6, 6) and added modal inertias
    (nb, NE, 6 + NE) of the point loads and the Python loads (empty arrays without any); adds
    their generalized forces and the Python torques to tau (``flow_given`` as
    :func:`state_rates`)."""
    point_loads = system.point_loads.kind.shape[0] > 0
    if not system.python_forces and not point_loads:
        return np.zeros((0, 6)), np.zeros((0, 6, 6)), np.zeros((0, 0, 0))
    poses, twists = system.workspace.body_pose, system.workspace.body_twist
    nb, NE = poses.shape[0], system.points.shapes.shape[3]
    wrench = np.zeros((nb, 6))
    added = np.zeros((nb, 6, 6))
    modal = np.zeros((nb, NE, 6 + NE))
    if point_loads:
        force = np.empty(system.nv)
        evaluate_point_loads(system.point_loads, system.points, system.modal_index,
                             system.gravity, t, poses, twists, q, dq, system.motion,
                             system.scratch, wrench, added, force, modal, opaque(flow_given))
        tau += force
    if system.python_forces:        # copies: a Python load may keep what it is given
        python_wrench, python_added, extra, python_modal = _call_python_forces(
            system.python_key, t, poses.copy(), twists.copy(), base_pose, base_twist, q, dq)
        tau += extra
        _add_into(wrench, python_wrench)
        _add_into(added, python_added)
        _add_into(modal, python_modal)
    return wrench, added if system.added_inertia else added[:0], modal


def _with_base_control(control, base_pose, base_twist, z, z_rate, wrench, tau, nb):
    """The external wrenches ``wrench`` (nb, 6, or empty) with the wrench of the base
    controllers ``control`` (:class:`~softloco.integrate.laws.BaseControl`) added to row 0, the
    base's (body frame, about its origin), or their joint torques added to ``tau``; writes the
    rates of their states into ``z_rate``. Compiled through :func:`_with_base_control_typed`."""


@overload(_with_base_control, inline="always")
def _with_base_control_typed(control, base_pose, base_twist, z, z_rate, wrench, tau, nb):
    """:func:`_with_base_control` chosen by type: without base controllers (``control`` None)
    nothing is compiled in (a branch merely present cost 2 us per evaluation, measured on a
    pendulum)."""
    if isinstance(control, types.NoneType):
        return lambda control, base_pose, base_twist, z, z_rate, wrench, tau, nb: wrench

    def apply(control, base_pose, base_twist, z, z_rate, wrench, tau, nb):
        out = wrench if wrench.shape[0] > 0 else np.zeros((nb, 6))
        base_control(control, base_pose, base_twist, z, out[0], tau, z_rate)
        return out
    return apply


@numba.njit(cache=True, inline="always")
def evaluate(system, t, base_pose, base_twist, q, dq, z, z_rate, full_outputs, flow_given):
    """All outputs of the mixed dynamics at one state, laws, controllers and loads applied: the
    kinematics pass, the loads on the poses and twists it wrote, then the dynamics passes
    (:mod:`softloco.dynamics.kernels`); the rates of the controller states ``z`` (nc,) are
    written into ``z_rate`` (nc,).

    Returns ``q, dq`` (imposed coordinates from their laws) and views into the workspace: base
    acceleration (6,), ddq (nv,), actuation torques (nv,), interbody wrenches (nb, 6), body
    accelerations (nb, 6), poses (nb, 4, 4) (the wrenches and body accelerations only with
    ``full_outputs``). The next evaluation overwrites the views. ``flow_given`` as
    :func:`state_rates`.
    """
    q_eff, dq_eff, ddq_imposed, tau = joint_inputs(system, t, base_pose, base_twist, q, dq, z,
                                                   z_rate)
    ws = system.workspace
    kinematics_pass(system.model, ws, base_pose, base_twist, q_eff, dq_eff)
    wrench, added, modal = _loads(system, t, base_pose, base_twist, q_eff, dq_eff, tau,
                                  flow_given)
    wrench = _with_base_control(system.laws.base, base_pose, base_twist, z, z_rate, wrench, tau,
                                system.modal_index.shape[0])
    # full_outputs is a literal of the callers: opaque() makes it a plain bool, so that the
    # passes compile once for the step loop's derivative, its samples and the public calls
    dynamics_passes(system.model, ws, q_eff, dq_eff, system.imposed, ddq_imposed, tau,
                    system.fixed_base, np.zeros(6), wrench, added, modal, opaque(full_outputs))
    return (q_eff, dq_eff, ws.base_acceleration, ws.ddq, ws.tau, ws.body_wrench,
            ws.body_acceleration, ws.body_pose)


@numba.njit(cache=True)
def chart_pose(anchor, theta):
    """Base pose ``anchor @ exp(theta^)`` (4, 4) of the local chart coordinates theta (6,)."""
    pose = np.empty((4, 4))
    compose_into(anchor, exp_se3(theta), pose)
    return pose


@numba.njit(cache=True, inline="always")
def derivative(system, t, anchor, y, out):
    """Write dy/dt (n,) at time t (s) of the state y (n,) in the chart of ``anchor`` into out."""
    state_rates(system, t, anchor, y, out, opaque(False))


@numba.njit(cache=True)
def state_rates(system, t, anchor, y, out, flow_given):
    """:func:`derivative`; ``flow_given`` True: the point loads' ambient flow is the one their
    scratch arrays hold, which an evaluation at the same time and positions (base pose, q)
    wrote: the Jacobian's velocity columns (``radau.jacobian``) do not sample the flow again
    for every column. The one compiled right-hand side (``derivative`` inlines a call)."""
    nq, zs = system.nq, controller_start(system)
    theta, twist = y[0:6], y[6:12]
    pose = chart_pose(anchor, theta)
    q_eff, dq_eff, base_acc, ddq, _, _, _, _ = evaluate(
        system, t, pose, twist, y[Q_START:Q_START + nq], y[Q_START + nq:zs], y[zs:], out[zs:],
        False, flow_given)
    tangent_se3_inv_into(theta, twist, out[0:6], np.empty((2, 6)))
    out[6:12] = base_acc
    out[Q_START:Q_START + nq] = dq_eff
    out[Q_START + nq:zs] = ddq


@numba.njit(cache=True, inline="always")
def energies(system, base_pose, base_twist, q, dq):
    """Spatial momentum (6,) world frame, kinetic, gravitational and elastic energy (J) of
    :func:`~softloco.dynamics.kinematics.system_invariants` (modal bodies included)."""
    momentum, _, kinetic, potential, elastic = system_invariants(
        system.model, system.workspace, base_pose, base_twist, q, dq)
    return momentum, kinetic, potential, elastic
