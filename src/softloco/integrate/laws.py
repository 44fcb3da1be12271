"""Joint motion laws (imposed joints, ``bo = 1``) and torque laws (``bo = 0``).

A *time law* is a function of time with two derivatives, ``r(t), r_dot(t), r_ddot(t)``:
:class:`Harmonic` (with a smooth ramp), :class:`Tabulated` (a cubic spline through samples),
:class:`Constant` and :class:`UserMotion` (a Python callable). It can impose a joint's motion
(``simulate(motions=...)``), be the target of a :class:`PD` controller, or be a torque profile.

A *torque law* gives an actuation torque that may depend on the joint's state: :class:`Spring`,
:class:`Damper`, :class:`PD` (a PD or PID controller, with saturation and a rate limit),
:class:`TorqueProfile`, a number (constant torque), or :class:`UserTorque` (a Python callable).
Several laws on one coordinate add up; the joint's own passive spring-damper (from the model)
acts in addition. :class:`BasePD`, keyed by the reference body's name, is the same controller
of the base pose and twist, whose output is a wrench on the base (or torques on chosen joints).
PID integrals and rate-limited actuators are *controller states*, integrated with the system.

A *whole-beam law* (:class:`BeamLaw`, in :mod:`softloco.integrate.beam_laws`) imposes one strain
component on every strain joint of a geometrically exact beam; it expands into one time law per
coordinate, so it is evaluated like any other.

Every law except the two ``User*`` ones is compiled into flat arrays (:func:`compile_laws`) and
evaluated inside the compiled integrator at no Python cost. A ``User*`` law runs Python at every
right-hand-side evaluation: see :class:`UserTorque` for the cost.
"""

import difflib
import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numba
import numpy as np
from scipy.interpolate import CubicSpline

from softloco.errors import ModelError, StateError, field_error
from softloco.integrate.time_series import read_time_series
from softloco.spatial.lie import log_so3
from softloco.validation import as_float_array, as_number, as_rigid_transform

LAW_HARMONIC = 0
LAW_SPLINE = 1
LAW_PYTHON = 2
LAW_HARMONIC_LINEAR = 3

TORQUE_CONSTANT = 0
TORQUE_SPRING = 1
TORQUE_DAMPER = 2
TORQUE_PD = 3
TORQUE_PROFILE = 4
TORQUE_PYTHON = 5


def _finite(value, field, positive=False):
    return as_number(value, field, ModelError, minimum=0.0 if positive else None, inclusive=True)


class TimeLaw:
    """Base class of the laws ``r(t)`` (rad or m) with two time derivatives."""

    def describe(self):
        """A JSON-serialisable description (kind and parameters), stored in result files."""
        return {"law": type(self).__name__, **{k: _jsonable(v) for k, v in vars(self).items()}}


@dataclass(frozen=True, eq=False)
class Harmonic(TimeLaw):
    """``r(t) = offset + s(t) amplitude cos(2 pi frequency t + phase)``.

    The ramp ``s(u) = 10 u^3 - 15 u^4 + 6 u^5``, ``u = t / ramp`` (clipped to [0, 1]), brings the
    motion in with zero position, velocity and acceleration at ``t = 0``; ``ramp = 0`` means no
    ramp (s = 1). The ramp multiplies the position, not the acceleration: a ramped acceleration
    (the paper's printed choice) leaves a mean stroke offset (docs/physics.md#stroke-ramp).
    With ``ramp_shape="linear"`` the ramp is ``s(u) = u`` instead (PyElastica's muscle torques;
    continuous, its derivative jumps at ``t = 0`` and ``t = ramp``: meant for torque profiles).

    Parameters
    ----------
    amplitude : float       rad or m.
    frequency : float       Hz.
    phase : float           rad.
    offset : float          rad or m, not ramped (start the joint at ``offset``).
    ramp : float            duration of the ramp, s (>= 0).
    ramp_shape : str        ``"quintic"`` (default) or ``"linear"``.
    """

    amplitude: float
    frequency: float
    phase: float = 0.0
    offset: float = 0.0
    ramp: float = 0.0
    ramp_shape: str = "quintic"

    def __post_init__(self):
        for name in ("amplitude", "frequency", "phase", "offset"):
            object.__setattr__(self, name, _finite(getattr(self, name), name))
        object.__setattr__(self, "ramp", _finite(self.ramp, "ramp", positive=True))
        if self.ramp_shape not in ("quintic", "linear"):
            raise field_error(ModelError, "ramp_shape", self.ramp_shape,
                              "must be 'quintic' or 'linear'")

    def _params(self):
        kind = LAW_HARMONIC if self.ramp_shape == "quintic" else LAW_HARMONIC_LINEAR
        return kind, (self.amplitude, 2.0 * math.pi * self.frequency, self.phase, self.offset,
                      self.ramp)


def Constant(value):
    """The constant law ``r(t) = value`` (a PD set point, a fixed joint angle)."""
    return Harmonic(0.0, 0.0, offset=value)


class Tabulated(TimeLaw):
    """A C2 cubic spline through samples ``(times[k], values[k])``.

    Parameters
    ----------
    times : (m,) array      strictly increasing, s (m >= 2).
    values : (m,) array     rad or m.
    bc_type : str           scipy's CubicSpline end conditions: "not-a-knot" (default),
                            "clamped" (zero end velocities), "natural" or "periodic".
    periodic : bool         repeat the table with period ``times[-1] - times[0]`` (requires
                            ``values[-1] == values[0]``; uses "periodic" end conditions).

    Outside ``[times[0], times[-1]]`` a non-periodic law holds its end value with zero velocity
    and acceleration; make the table end at rest ("clamped") to keep the motion smooth.
    """

    def __init__(self, times, values, bc_type="not-a-knot", periodic=False):
        times = np.asarray(times, dtype=float)
        values = np.asarray(values, dtype=float)
        if times.ndim != 1 or times.size < 2 or not np.all(np.isfinite(times)) \
                or not np.all(np.diff(times) > 0):
            raise field_error(ModelError, "times", times.tolist(),
                              "must be a strictly increasing 1-D array of >= 2 finite times")
        if values.shape != times.shape or not np.all(np.isfinite(values)):
            raise field_error(ModelError, "values", values.tolist(),
                              f"must be {times.size} finite numbers, one per time")
        if periodic:
            bc_type = "periodic"
        try:
            spline = CubicSpline(times, values, bc_type=bc_type)
        except ValueError as error:
            raise field_error(ModelError, "bc_type", bc_type, str(error)) from None
        self.times, self.values = times, values
        self.bc_type, self.periodic = bc_type, bool(periodic)
        # coefficients of (t - times[k])^3, ^2, ^1, ^0 on interval k
        self._coefficients = np.ascontiguousarray(spline.c.T)

    @classmethod
    def from_csv(cls, path, column, time_column=None, bc_type="not-a-knot", periodic=False):
        """The spline through column ``column`` of the CSV file ``path`` against its time column.

        The file has a header row naming its columns and one row of numbers per sample;
        ``time_column`` (default: the first column) holds the times in s, strictly increasing.
        Missing files, unknown columns, non-numeric cells and non-increasing times raise a
        :class:`~softloco.errors.ModelError` naming the file and the column.
        """
        times, values = read_time_series(path, column, time_column)
        return cls(times, values, bc_type=bc_type, periodic=periodic)

    def describe(self):
        return {"law": "Tabulated", "times": self.times.tolist(), "values": self.values.tolist(),
                "bc_type": self.bc_type, "periodic": self.periodic}


def _check_callable(function):
    if not callable(function):
        raise field_error(ModelError, "function", function, "must be callable")


def _describe_callable(law):
    """Metadata of a law that wraps a Python callable."""
    return {"law": type(law).__name__,
            "function": getattr(law.function, "__qualname__", repr(law.function))}


@dataclass(frozen=True, eq=False)
class UserMotion(TimeLaw):
    """A Python time law: ``function(t) -> (r, r_dot, r_ddot)`` (three floats).

    Speed: the call goes through Python at every right-hand-side evaluation (about 2 us of
    transition plus the function's own time, against a few microseconds for the whole compiled
    dynamics of a small tree); prefer :class:`Tabulated` for long runs.
    """

    function: Any

    def __post_init__(self):
        _check_callable(self.function)

    def describe(self):
        return _describe_callable(self)


class TorqueLaw:
    """Base class of the laws giving an actuation torque (N m or N) on one joint coordinate."""

    def describe(self):
        """A JSON-serialisable description (kind and parameters), stored in result files."""
        return {"law": type(self).__name__, **{k: _jsonable(v) for k, v in vars(self).items()}}


@dataclass(frozen=True, eq=False)
class Spring(TorqueLaw):
    """``tau = -stiffness (q - rest)``; stiffness in N m/rad (or N/m), may be negative."""

    stiffness: float
    rest: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "stiffness", _finite(self.stiffness, "stiffness"))
        object.__setattr__(self, "rest", _finite(self.rest, "rest"))


@dataclass(frozen=True, eq=False)
class Damper(TorqueLaw):
    """``tau = -damping dq``; damping in N m s/rad (or N s/m), may be negative."""

    damping: float

    def __post_init__(self):
        object.__setattr__(self, "damping", _finite(self.damping, "damping"))


def _limit(value, field):
    """A saturation bound (> 0, inf: none) as a float."""
    return as_number(value, field, ModelError, minimum=0.0, allow_inf=True)


@dataclass(frozen=True, eq=False)
class PD(TorqueLaw):
    """A PD (PID with ``ki``) controller of one coordinate tracking ``target``::

        e = q - r(t),   u = -kp e - kd (dq - r_dot(t)) - ki z,   c = clip(u, -limit, limit)

    and ``tau = c``, with ``z = int e dt`` (from z = 0 at t = 0) when ``ki != 0``: a controller
    state integrated with the system (appended to the state vector after dq). Anti-windup by
    conditional integration: z stops integrating while u is saturated and e would deepen the
    saturation.

    With a ``rate_limit``, the torque is an actuator state instead (from tau = 0 at t = 0), a
    first-order lag of time constant ``time_constant`` whose slew rate is limited::

        d tau/dt = clip((c - tau) / time_constant, -rate_limit, rate_limit)

    (a pure rate limiter is the limit ``time_constant -> 0``, which is stiff).

    Parameters
    ----------
    kp : float        N m/rad (or N/m; N m^2 for a beam curvature in 1/m).
    kd : float        N m s/rad (or N s/m).
    target : TimeLaw or float   the set point r(t), rad or m (a number: constant).
    limit : float     saturation of the torque, N m or N (> 0; inf, the default: none).
    ki : float        N m/(rad s) (or N/(m s)); 0 (the default): no integral term, no state.
    rate_limit : float     N m/s (or N/s), > 0; inf (the default): no actuator state.
    time_constant : float  s, > 0: the actuator's lag when ``rate_limit`` is finite.
    """

    kp: float
    kd: float
    target: Any = 0.0
    limit: float = math.inf
    ki: float = 0.0
    rate_limit: float = math.inf
    time_constant: float = 1e-3

    def __post_init__(self):
        object.__setattr__(self, "kp", _finite(self.kp, "kp"))
        object.__setattr__(self, "kd", _finite(self.kd, "kd"))
        object.__setattr__(self, "ki", _finite(self.ki, "ki"))
        object.__setattr__(self, "limit", _limit(self.limit, "limit"))
        object.__setattr__(self, "rate_limit", _limit(self.rate_limit, "rate_limit"))
        object.__setattr__(self, "time_constant", as_number(self.time_constant,
                                                            "time_constant", ModelError, 0.0))
        if not isinstance(self.target, TimeLaw):
            object.__setattr__(self, "target", Constant(_finite(self.target, "target")))

    def describe(self):
        return {"law": "PD", "kp": self.kp, "kd": self.kd, "ki": self.ki,
                "target": self.target.describe(), "limit": self.limit,
                "rate_limit": self.rate_limit, "time_constant": self.time_constant}


def _six(value, field, minimum=None):
    """A number or 6 numbers as a (6,) float array (>= ``minimum`` if given, inf allowed then)."""
    try:                                  # text or ragged input: refused below, by name
        array = np.broadcast_to(np.asarray(value, dtype=float), (6,)).copy() \
            if np.ndim(value) == 0 or np.shape(value) == (6,) else None
    except (TypeError, ValueError):
        array = None
    finite = array is not None and (np.all(np.isfinite(array)) if minimum is None
                                    else not np.any(np.isnan(array)))
    if not finite or (minimum is not None and np.any(array <= minimum)):
        bound = "" if minimum is None else f" > {minimum:g} (inf: none)"
        raise field_error(ModelError, field, value, f"must be a number or 6 numbers{bound}, "
                          "[x, y, z, about x, about y, about z] in the base's body frame")
    return array


class BasePD(TorqueLaw):
    """A PD controller of the reference body's pose and twist, acting as a wrench on the base.

    With the base pose ``g = (R, p)`` (body to world) and twist ``eta = [v; w]`` (body frame),
    the error ``e = [R^T (p - p_target); log(R_target^T R)]`` (m, rad; body axes, ``log`` the
    rotation vector, |.| <= pi) gives the wrench ``[f; m]`` (N, N m; body frame of the base,
    about its origin), each component clipped to ``[-limit, limit]``::

        [f; m] = clip(-kp * e - kd * (eta - target_twist) - ki * z, -limit, limit)

    (``*`` componentwise), with ``z = int e dt`` (6 controller states, from 0 at t = 0, with the
    conditional integration of :class:`PD`) when ``ki`` is given, and, with a ``rate_limit``,
    the wrench an actuator state following that command through the rate-limited lag of
    :class:`PD` (6 more states, from 0). Key it by the reference body's name:
    ``simulate(..., torques={"thorax": BasePD(...)})``; several add up.

    The wrench acts on the base, or, given ``joints``, on chosen joint coordinates instead:
    ``tau_k = weights_k . [f; m]`` (a reaction wheel about z: ``{"wheel": (0, 0, 0, 0, 0, -1)}``,
    the wheel's torque reacting on the base as the commanded moment).

    Parameters
    ----------
    kp : float or (6,)          N/m (position, body axes), N m/rad (attitude).
    kd : float or (6,)          N s/m, N m s/rad.
    target_pose : (4, 4)        world pose of the set point (default: the identity).
    target_twist : (6,)         body-frame twist set point [m/s; rad/s] (default: zero).
    limit : float or (6,)       saturation of each wrench component, N or N m (inf: none).
    ki : float or (6,)          N/(m s), N m/(rad s); None (the default): no integral, no state.
    rate_limit : float or (6,)  N/s, N m/s (> 0); None (the default): no actuator states.
    time_constant : float       s, > 0: the actuators' lag when ``rate_limit`` is given.
    joints : dict, optional     ``{coordinate key ("joint" or "joint[k]"): (6,) weights}``,
                                N m (or N) per N and per N m; None: the wrench acts on the base.
    """

    def __init__(self, kp, kd, target_pose=None, target_twist=None, limit=math.inf, ki=None,
                 rate_limit=None, time_constant=1e-3, joints=None):
        self.kp, self.kd = _six(kp, "kp"), _six(kd, "kd")
        self.ki = None if ki is None else _six(ki, "ki")
        self.rate_limit = None if rate_limit is None else _six(rate_limit, "rate_limit", 0.0)
        self.time_constant = as_number(time_constant, "time_constant", ModelError, 0.0)
        if joints is not None and (not isinstance(joints, dict) or not joints):
            raise field_error(ModelError, "joints", joints,
                              "must be a non-empty dict {coordinate key: 6 weights}")
        self.joints = None if joints is None else {
            key: as_float_array(weights, (6,), f"joints[{key!r}]", ModelError)
            for key, weights in joints.items()}
        self.target_pose = np.eye(4) if target_pose is None else \
            as_rigid_transform(target_pose, "target_pose", ModelError)
        self.target_twist = np.zeros(6) if target_twist is None else \
            as_float_array(target_twist, (6,), "target_twist", ModelError)
        self.limit = _six(limit, "limit", minimum=0.0)

    def describe(self):
        joints = None if self.joints is None else {
            key: weights.tolist() for key, weights in self.joints.items()}
        return {**super().describe(), "joints": joints}


@dataclass(frozen=True, eq=False)
class TorqueProfile(TorqueLaw):
    """``tau = law(t)``: a torque that follows a time law (N m or N)."""

    law: TimeLaw

    def __post_init__(self):
        if not isinstance(self.law, TimeLaw):
            raise field_error(ModelError, "law", self.law, "must be a TimeLaw")

    def describe(self):
        return {"law": "TorqueProfile", "profile": self.law.describe()}


@dataclass(frozen=True, eq=False)
class UserTorque(TorqueLaw):
    """A Python torque law: ``function(t, q, dq, base_pose, base_twist) -> float``.

    ``q, dq`` are the whole (nv,) joint vectors (do not modify them). Speed: like
    :class:`UserMotion`, this runs Python at every right-hand-side evaluation (about 2 us of
    transition plus the function's own time, docs/integration.md); prefer :class:`PD`.
    """

    function: Any

    def __post_init__(self):
        _check_callable(self.function)

    def describe(self):
        return _describe_callable(self)


class MotionController:
    """Base class of the controllers that modulate imposed motions from the base's state
    (:class:`~softloco.integrate.wingbeat.WingbeatControl`), keyed by the reference body's
    name in ``motions``.

    A subclass gives :meth:`compile`: its compiled table, read by the integrator's kernels.
    """

    def compile(self, model, builder, motion_law, field):
        """The compiled table; time laws and controller states are added to ``builder`` (a
        ``_Builder``), ``motion_law`` (nv,) is the time law of each imposed coordinate (-1:
        none); errors name ``field``."""
        raise NotImplementedError

    def describe(self):
        """A JSON-serialisable description (kind and parameters), stored in result files."""
        raise NotImplementedError


class BeamLaw:
    """Base class of the laws imposing one strain component along a whole geometrically exact
    beam (:mod:`softloco.integrate.beam_laws`), keyed by the beam's name in ``motions``.

    A subclass gives :meth:`joint_laws`: one :class:`TimeLaw` per strain joint, the imposed
    strain deviation ``q = xi - xi_rest`` of the driven component at the joint's node.
    """

    def joint_laws(self, model, layout, field):
        """``[(coordinate index in q, TimeLaw), ...]`` for the beam of ``layout`` (a
        :class:`~softloco.bodies.BeamLayout` of ``model``); errors name ``field``."""
        raise NotImplementedError

    def describe(self):
        """A JSON-serialisable description (kind and parameters), stored in result files."""
        return {"law": type(self).__name__, **{k: _jsonable(v) for k, v in vars(self).items()}}


class BeamTorqueLaw(BeamLaw):
    """Base class of the torque laws along a whole geometrically exact beam (a muscle torque
    wave, :class:`~softloco.integrate.beam_laws.TorqueWave`), keyed by the beam's name in
    ``torques``. A subclass gives :meth:`joint_torques`: one torque law per strain joint, the
    generalized force on its coordinate."""

    def joint_torques(self, model, layout, field):
        """``[(coordinate index in q, TorqueLaw or TimeLaw), ...]`` for the beam of ``layout``."""
        raise NotImplementedError


def _jsonable(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, TimeLaw | TorqueLaw | BeamLaw):
        return value.describe()
    return value


class LawTable(NamedTuple):
    """Compiled laws, the arrays the integrator kernels read.

    Attributes
    ----------
    law_kind : (L,) int64        ``LAW_*`` code of each time law.
    law_param : (L, 5) float64   harmonic: amplitude, omega (rad/s), phase, offset, ramp;
                                 spline: first interval, interval count, period (0: none),
                                 first time, last time; Python: index in the Python list.
    spline_start : (S,) float64  start time of every spline interval (all splines, concatenated).
    spline_coef : (S, 4) float64 cubic coefficients of each interval, highest power first.
    motion_law : (nv,) int64     time law imposing each coordinate, -1 where torque-driven.
    torque_kind : (M,) int64     ``TORQUE_*`` code of each torque term.
    torque_dof : (M,) int64      coordinate the term acts on.
    torque_param : (M, 6)        spring: stiffness, rest; damper: damping; PD: kp, kd, limit, ki,
                                 time constant, rate limit; constant: torque (unused entries 0).
    torque_law : (M,) int64      time law of a PD target or a profile (-1 otherwise).
    torque_state : (M, 2) int64  indices in the controller states z of a PD's integral and of
                                 its actuator torque (-1: none).
    base : BaseControl or None   the :class:`BasePD` controllers; None without any, so that
                                 the step loop compiles a specialisation without them (a
                                 branch merely present costs about 2 us per evaluation).
    motion_control : tuple or None  the compiled :class:`MotionController` (a
                                 :class:`~softloco.integrate.wingbeat.WingbeatTable`); None
                                 without one (compiled away like ``base``).
    """

    law_kind: np.ndarray
    law_param: np.ndarray
    spline_start: np.ndarray
    spline_coef: np.ndarray
    motion_law: np.ndarray
    torque_kind: np.ndarray
    torque_dof: np.ndarray
    torque_param: np.ndarray
    torque_law: np.ndarray
    torque_state: np.ndarray
    base: Any
    motion_control: Any = None


class BaseControl(NamedTuple):
    """The compiled :class:`BasePD` controllers (B of them).

    Attributes
    ----------
    kp, kd, ki : (B, 6)          gains.
    target : (B, 4, 4)           target poses (world).
    target_twist : (B, 6)        target twists (base body frame).
    limit, rate : (B, 6)         saturations and rate limits of each wrench component.
    time_constant : (B,)         the actuators' lags, s.
    state : (B, 2) int64         indices in z of the first of their 6 integrals and of their 6
                                 actuator wrench components (-1: none).
    on_base : (B,) bool          True: the wrench acts on the base; False: on the joint
                                 coordinates through ``joint_weights``.
    joint_weights : (B, nv, 6)   torque on each coordinate per wrench component.
    """

    kp: np.ndarray
    kd: np.ndarray
    ki: np.ndarray
    target: np.ndarray
    target_twist: np.ndarray
    limit: np.ndarray
    rate: np.ndarray
    time_constant: np.ndarray
    state: np.ndarray
    on_base: np.ndarray
    joint_weights: np.ndarray


class CompiledLaws(NamedTuple):
    """What :func:`compile_laws` returns: the arrays, the Python callables and a description.

    ``python_laws`` lists the :class:`UserMotion` laws in the order of their ``LAW_PYTHON``
    index; ``python_torques`` the ``(coordinate, UserTorque)`` pairs; ``controller_names``
    names the controller states (PID integrals, rate-limited actuators, servos) appended to the
    state vector, in their order there (:meth:`_Builder.controller_states`).
    """

    table: LawTable
    imposed: np.ndarray
    python_laws: tuple
    python_torques: tuple
    description: dict
    controller_names: tuple

    @property
    def controller_states(self):
        """Number of controller states."""
        return len(self.controller_names)


def coordinate_names(model):
    """Name of every coordinate of q: ``"joint"``, or ``"joint[k]"`` in a multi-coordinate
    block (multi-DoF joints, the ``"body.modes"`` block of a modal body)."""
    names = [None] * model.nq
    for name in model.joint_names:
        block = model.joint_slice(name)
        for k in range(block.start, block.stop):
            names[k] = name if block.stop - block.start == 1 else f"{name}[{k - block.start}]"
    return tuple(names)


def _coordinates(model, key, field, others=""):
    """Coordinates addressed by a joint's name (all of them) or by ``"joint[k]"`` (its k-th).

    A joint whose own name ends in brackets (a beam's strain joint ``"eel.strain[3]"``) is found
    by its name first; ``"eel.strain[3][1]"`` is then its coordinate 1. ``others`` names the
    other keys valid for ``field``, for the error message.
    """
    if isinstance(key, str) and key in model.joint_names:
        block = model.joint_slice(key)
        return list(range(block.start, block.stop))
    name, _, index = key.rpartition("[") if isinstance(key, str) else ("", "", "")
    if name in model.joint_names and index.endswith("]") and index[:-1].isdigit():
        block = model.joint_slice(name)
        if int(index[:-1]) < block.stop - block.start:
            return [block.start + int(index[:-1])]
        raise field_error(ModelError, field, key, f"joint {name!r} has coordinates 0 to "
                          f"{block.stop - block.start - 1}")
    close = difflib.get_close_matches(str(key), model.joint_names, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise field_error(ModelError, field, key,
                      f"must name a joint with degrees of freedom{hint}, one of "
                      f"{list(model.joint_names)}, or one of its coordinates 'joint[k]'{others}")


def _beam_layout(model, key, field):
    """The layout of the geometrically exact beam called ``key`` (a whole-beam law's key)."""
    if key not in model.beams:
        raise field_error(ModelError, field, key, f"a whole-beam law must be keyed by a "
                          f"geometrically exact beam, one of {list(model.beams)}")
    return model.beams[key]


class _Builder:
    """Accumulates time laws and torque terms into the arrays of a :class:`LawTable`."""

    def __init__(self, model):
        self.law_kind, self.law_param, self.starts, self.coefs = [], [], [], []
        self.python_laws, self.python_torques, self.terms = [], [], []
        self.base_controllers, self.state_names = [], []
        self.coordinate_names = coordinate_names(model)
        self._index = {}

    def time_law(self, law, field):
        if not isinstance(law, TimeLaw):
            raise field_error(ModelError, field, law, "must be a TimeLaw (Harmonic, Tabulated, "
                              "Constant or UserMotion)")
        if id(law) in self._index:
            return self._index[id(law)]
        if isinstance(law, Harmonic):
            kind, param = law._params()
        elif isinstance(law, Tabulated):
            period = law.times[-1] - law.times[0] if law.periodic else 0.0
            kind = LAW_SPLINE
            param = (len(self.starts), len(law.times) - 1, period, law.times[0], law.times[-1])
            self.starts.extend(law.times[:-1])
            self.coefs.extend(law._coefficients)
        else:
            kind, param = LAW_PYTHON, (len(self.python_laws), 0.0, 0.0, 0.0, 0.0)
            self.python_laws.append(law)
        self.law_kind.append(kind)
        self.law_param.append(param)
        self._index[id(law)] = len(self.law_kind) - 1
        return self._index[id(law)]

    def torque(self, law, dof, field):
        name = self.coordinate_names[dof]
        if isinstance(law, TimeLaw):
            law = TorqueProfile(law)
        stateless = (-1, -1)
        if isinstance(law, Spring):
            self.terms.append((TORQUE_SPRING, dof, (law.stiffness, law.rest), -1, stateless))
        elif isinstance(law, Damper):
            self.terms.append((TORQUE_DAMPER, dof, (law.damping,), -1, stateless))
        elif isinstance(law, PD):
            self.terms.append((TORQUE_PD, dof, (law.kp, law.kd, law.limit, law.ki,
                                                law.time_constant, law.rate_limit),
                               self.time_law(law.target, field),
                               (self.controller_states(f"{name}.integral", 1, law.ki != 0.0),
                                self.controller_states(f"{name}.actuator", 1,
                                                       law.rate_limit < math.inf))))
        elif isinstance(law, TorqueProfile):
            self.terms.append((TORQUE_PROFILE, dof, (), self.time_law(law.law, field),
                               stateless))
        elif isinstance(law, UserTorque):
            self.terms.append((TORQUE_PYTHON, dof, (), len(self.python_torques), stateless))
            self.python_torques.append((dof, law))
        elif isinstance(law, BasePD):
            raise field_error(ModelError, field, law.describe(), "a BasePD acts on the base: "
                              "key it by the reference body's name")
        else:
            self.terms.append((TORQUE_CONSTANT, dof, (_finite(law, field),), -1, stateless))

    def controller_states(self, name, count, needed=True):
        """Reserve ``count`` controller states called ``name`` (``name[k]`` if ``count`` > 1;
        ``name#2``... for a second controller of the same name) if ``needed``; the index of
        the first, or -1."""
        if not needed:
            return -1
        first, taken = len(self.state_names), set(self.state_names)
        label, copy = name, 1
        while label in taken or f"{label}[0]" in taken:
            copy += 1
            label = f"{name}#{copy}"
        self.state_names.extend([label] if count == 1 else
                                [f"{label}[{k}]" for k in range(count)])
        return first

    def base_control(self, nv):
        """The :class:`BaseControl` of the base controllers, None without any."""
        base = self.base_controllers
        if not base:
            return None
        return BaseControl(
            np.array([c.kp for c, _, _ in base]), np.array([c.kd for c, _, _ in base]),
            np.array([np.zeros(6) if c.ki is None else c.ki for c, _, _ in base]),
            np.array([c.target_pose for c, _, _ in base]),
            np.array([c.target_twist for c, _, _ in base]),
            np.array([c.limit for c, _, _ in base]),
            np.array([np.full(6, math.inf) if c.rate_limit is None else c.rate_limit
                      for c, _, _ in base]),
            np.array([c.time_constant for c, _, _ in base], dtype=float),
            np.array([states for _, states, _ in base], dtype=np.int64),
            np.array([c.joints is None for c, _, _ in base], dtype=np.bool_),
            np.array([weights for _, _, weights in base]).reshape(len(base), nv, 6))

    def base_controller(self, model, law, imposed, field):
        """Add the :class:`BasePD` ``law`` of ``model`` (anything else: an error naming
        ``field``); its ``joints`` must be torque-driven (``imposed`` (nv,) False)."""
        if not isinstance(law, BasePD):
            raise field_error(ModelError, field, law, "the reference body takes BasePD "
                              "controllers only (it has no joint coordinates)")
        base = model.body_names[0]
        states = (self.controller_states(f"{base}.integral", 6, law.ki is not None),
                  self.controller_states(f"{base}.actuator", 6, law.rate_limit is not None))
        weights = np.zeros((model.nv, 6))
        for key, row in (law.joints or {}).items():
            coordinates = _coordinates(model, key, f"{field} joints")
            if len(coordinates) != 1 or imposed[coordinates[0]]:
                raise field_error(ModelError, f"{field} joints", key, "must name one "
                                  "torque-driven coordinate ('joint' with one degree of "
                                  "freedom or 'joint[k]')")
            weights[coordinates[0]] = row
        self.base_controllers.append((law, states, weights))

    def table(self, motion_law, motion_control=None):
        terms = self.terms
        return LawTable(
            np.array(self.law_kind, dtype=np.int64),
            np.array(self.law_param, dtype=float).reshape(-1, 5),
            np.array(self.starts, dtype=float),
            np.array(self.coefs, dtype=float).reshape(-1, 4),
            motion_law,
            np.array([t[0] for t in terms], dtype=np.int64),
            np.array([t[1] for t in terms], dtype=np.int64),
            np.array([(*t[2], *(0.0,) * (6 - len(t[2]))) for t in terms],
                     dtype=float).reshape(-1, 6),
            np.array([t[3] for t in terms], dtype=np.int64),
            np.array([t[4] for t in terms], dtype=np.int64).reshape(-1, 2),
            self.base_control(motion_law.size),
            motion_control,
        )


def _as_mapping(value, field):
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise field_error(ModelError, field, value, "must be a dict {joint name: law}")
    return value


def _as_list(laws):
    """A law or a list (tuple) of laws as a list."""
    return list(laws) if isinstance(laws, list | tuple) else [laws]


def _motion_laws(model, key, laws, field):
    """``[(coordinate, TimeLaw), ...]`` of ``motions[key]``: a TimeLaw on a joint's coordinates,
    or whole-beam laws (one, or a list: one per strain component) on a beam."""
    if isinstance(laws, BeamLaw) or isinstance(laws, list | tuple):
        layout = _beam_layout(model, key, "motions")
        pairs = [pair for law in _as_list(laws) for pair in _beam_law(law, field).joint_laws(
            model, layout, field)]
        coordinates = [dof for dof, _ in pairs]
        if len(set(coordinates)) < len(coordinates):
            raise field_error(ModelError, field, [law.describe() for law in _as_list(laws)],
                              "two whole-beam laws drive the same strain component")
        return pairs
    if isinstance(laws, MotionController):
        raise field_error(ModelError, "motions", key, f"a motion controller "
                          f"({type(laws).__name__}) is keyed by the reference body "
                          f"{model.body_names[0]!r}, whose motion it controls")
    return [(dof, laws) for dof in _coordinates(
        model, key, "motions", f", or a geometrically exact beam {list(model.beams)} with a "
        f"whole-beam law")]


def _motion_controller(law, field):
    if not isinstance(law, MotionController):
        raise field_error(ModelError, field, law, "the reference body takes a motion "
                          "controller (WingbeatControl) only: it has no joint coordinates")
    return law


def _beam_law(law, field):
    if isinstance(law, BeamTorqueLaw):
        raise field_error(ModelError, field, law.describe(), "is a whole-beam torque law: key "
                          "it by the beam's name in torques")
    if not isinstance(law, BeamLaw):
        raise field_error(ModelError, field, law, "must be a whole-beam law (CurvatureWave, "
                          "TabulatedStrainField) or a list of them")
    return law


def _joint_torques(builder, model, key, laws, imposed, field):
    """Add the torque ``laws`` of ``torques[key]`` on the torque-driven coordinates of ``key``
    (``imposed`` (nv,) marks the imposed ones); whole-beam torque laws on a beam's joints."""
    if key in model.beams and all(isinstance(law, BeamTorqueLaw) for law in laws):
        pairs = [pair for law in laws
                 for pair in law.joint_torques(model, model.beams[key], field)]
        for dof, law in pairs:
            if imposed[dof]:
                raise field_error(ModelError, "torques", key,
                                  "the beam's strain is imposed; its torques are computed")
            builder.torque(law, dof, field)
        return
    for dof in _coordinates(model, key, "torques",
                            f", or the reference body {model.body_names[0]!r} (BasePD)"):
        if imposed[dof]:
            raise field_error(ModelError, "torques", key,
                              "the joint's motion is imposed; its torque is computed")
        for law in laws:
            builder.torque(law, dof, field)


def compile_laws(model, motions=None, torques=None):
    """Compile ``motions`` and ``torques`` (dicts keyed by joint name or ``"joint[k]"``).

    ``motions[key]`` is a TimeLaw imposing the coordinates of ``key`` (``bo = 1``), or, keyed
    by a geometrically exact beam's name, a whole-beam law (or a list of them), or, keyed by
    the reference body's name, a :class:`MotionController` modulating imposed motions;
    ``torques[key]`` a torque law, a TimeLaw (torque profile), a number, or a list of them
    (summed), acting on torque-driven coordinates, and ``torques[base body name]`` a
    :class:`BasePD` (or a list). Returns :class:`CompiledLaws`.
    """
    motions, torques = _as_mapping(motions, "motions"), _as_mapping(torques, "torques")
    builder = _Builder(model)
    motion_law = np.full(model.nv, -1, dtype=np.int64)
    description = {"motions": {}, "torques": {}}
    base, controller = model.body_names[0], None
    for key, law in motions.items():
        field = f"motions[{key!r}]"
        if key == base:
            controller = _motion_controller(law, field)
            description["motions"][base] = law.describe()
            continue
        for dof, coordinate_law in _motion_laws(model, key, law, field):
            motion_law[dof] = builder.time_law(coordinate_law, field)
        description["motions"][str(key)] = _jsonable(law) if not isinstance(law, list | tuple) \
            else [_jsonable(item) for item in law]
    imposed = motion_law >= 0
    modal = imposed & ~model.joint_coordinates
    if modal.any():
        raise field_error(ModelError, "motions", list(motions),
                          f"modal coordinates {np.flatnonzero(modal).tolist()} cannot be imposed")
    for j in model.multi_dof_bodies:
        start, dof = int(model.v_start[j]), int(model.joint_dof[j])
        if imposed[start:start + dof].any() != imposed[start:start + dof].all():
            raise field_error(ModelError, "motions", list(motions),
                              f"joint {model.joint_name_of_body(j)!r} must be imposed as a whole")
    for key, laws in torques.items():
        laws, field = _as_list(laws), f"torques[{key!r}]"
        if key == base:
            for law in laws:
                builder.base_controller(model, law, imposed, field)
        else:
            _joint_torques(builder, model, key, laws, imposed, field)
        description["torques"][str(key)] = [_jsonable(law) for law in laws]
    motion_control = None if controller is None else controller.compile(
        model, builder, motion_law, f"motions[{base!r}]")
    return CompiledLaws(builder.table(motion_law, motion_control), imposed,
                        tuple(builder.python_laws), tuple(builder.python_torques), description,
                        tuple(builder.state_names))


def evaluate_python_laws(laws, t):
    """Values ``(r, r_dot, r_ddot)`` (len(laws), 3) of the :class:`UserMotion` laws at ``t``."""
    out = np.empty((len(laws), 3))
    for k, law in enumerate(laws):
        value = law.function(t)
        try:
            if value is None or isinstance(value, str | bytes):   # (NumPy would store them)
                raise TypeError
            out[k] = value
        except (TypeError, ValueError):
            raise field_error(StateError, "UserMotion function", value,
                              "must return three numbers (r, r_dot, r_ddot)") from None
    return out


@numba.njit(cache=True)
def _smoothstep(t, duration):
    """s, ds/dt, d2s/dt2 of the quintic ramp 10 u^3 - 15 u^4 + 6 u^5, u = t / duration."""
    if duration <= 0.0 or t >= duration:
        return 1.0, 0.0, 0.0
    if t <= 0.0:
        return 0.0, 0.0, 0.0
    u = t / duration
    s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
    ds = 30.0 * u * u * (1.0 - u) * (1.0 - u) / duration
    dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (duration * duration)
    return s, ds, dds


@numba.njit(cache=True, inline="always")
def _linear_ramp(t, duration):
    """s, ds/dt, d2s/dt2 of the linear ramp u = t / duration clipped to [0, 1]."""
    if duration <= 0.0 or t >= duration:
        return 1.0, 0.0, 0.0
    if t <= 0.0:
        return 0.0, 0.0, 0.0
    return t / duration, 1.0 / duration, 0.0


@numba.njit(cache=True)
def _harmonic(param, t, linear=False):
    """r, r_dot, r_ddot of a :class:`Harmonic` (its ramp linear if ``linear``)."""
    amplitude, omega, phase, offset, ramp = param[0], param[1], param[2], param[3], param[4]
    s, ds, dds = _linear_ramp(t, ramp) if linear else _smoothstep(t, ramp)
    c = amplitude * math.cos(omega * t + phase)
    sn = amplitude * math.sin(omega * t + phase)
    return (offset + s * c, ds * c - s * omega * sn,
            dds * c - 2.0 * ds * omega * sn - s * omega * omega * c)


@numba.njit(cache=True)
def _spline(param, starts, coef, t):
    first, count, period, t_first, t_last = int(param[0]), int(param[1]), param[2], param[3], \
        param[4]
    if period > 0.0:
        t = t_first + (t - t_first) % period
    hold = t < t_first or t > t_last
    t = min(max(t, t_first), t_last)
    k = first + np.searchsorted(starts[first:first + count], t, side="right") - 1
    k = min(max(k, first), first + count - 1)
    x = t - starts[k]
    a, b, c, d = coef[k, 0], coef[k, 1], coef[k, 2], coef[k, 3]
    r = ((a * x + b) * x + c) * x + d
    if hold:
        return r, 0.0, 0.0
    return r, (3.0 * a * x + 2.0 * b) * x + c, 6.0 * a * x + 2.0 * b


@numba.njit(cache=True)
def time_law_values(table, python_values, t, out):
    """Write ``r, r_dot, r_ddot`` of every time law at ``t`` into ``out`` (L, 3).

    ``python_values`` (P, 3) holds the values of the Python laws at ``t``.
    """
    for k in range(table.law_kind.shape[0]):
        kind, param = table.law_kind[k], table.law_param[k]
        if kind == LAW_HARMONIC or kind == LAW_HARMONIC_LINEAR:
            out[k, 0], out[k, 1], out[k, 2] = _harmonic(param, t, kind == LAW_HARMONIC_LINEAR)
        elif kind == LAW_SPLINE:
            out[k, 0], out[k, 1], out[k, 2] = _spline(param, table.spline_start,
                                                      table.spline_coef, t)
        else:
            p = int(param[0])
            out[k, 0], out[k, 1], out[k, 2] = (python_values[p, 0], python_values[p, 1],
                                               python_values[p, 2])


@numba.njit(cache=True)
def apply_motions(table, values, q, dq, ddq_imposed):
    """Overwrite imposed coordinates of ``q, dq`` (nv,) with their laws; fill ``ddq_imposed``."""
    for dof in range(q.shape[0]):
        k = table.motion_law[dof]
        if k >= 0:
            q[dof], dq[dof], ddq_imposed[dof] = values[k, 0], values[k, 1], values[k, 2]
        else:
            ddq_imposed[dof] = 0.0


@numba.njit(cache=True, inline="always")
def _saturated(command, error, ki, limit):
    """``clip(command, -limit, limit)`` and the rate of the integral of ``error`` behind its
    ``-ki z`` term: ``error``, or 0 while the command is saturated and integrating would
    deepen the saturation (conditional integration, the anti-windup of :class:`PD`)."""
    deepening = (command > limit and ki * error < 0.0) or (command < -limit and ki * error > 0.0)
    return min(max(command, -limit), limit), 0.0 if deepening else error


@numba.njit(cache=True, inline="always")
def _controller_output(command, error, gains, states, z, z_rate):
    """The output of one PD channel and the rates of its states.

    ``command`` is ``-kp e - kd e_dot``; ``gains`` = (ki, limit, time constant, rate limit);
    ``states`` = (integral slot, actuator slot) in ``z`` (-1: none). Returns the saturated
    command, or the actuator state that follows it (:class:`PD`).
    """
    ki, limit, time_constant, rate_limit = gains
    integral, actuator = states
    if integral >= 0:
        command -= ki * z[integral]
    output, rate = _saturated(command, error, ki, limit)
    if integral >= 0:
        z_rate[integral] = rate
    if actuator >= 0:
        slew = (output - z[actuator]) / time_constant
        z_rate[actuator] = min(max(slew, -rate_limit), rate_limit)
        output = z[actuator]
    return output


@numba.njit(cache=True)
def torque_law_values(table, values, q, dq, z, tau, z_rate):
    """Add the compiled torque laws at the state ``q, dq`` (nv,) and controller states ``z``
    to ``tau`` (nv,); write the rates of the PID integrals into ``z_rate``."""
    for m in range(table.torque_kind.shape[0]):
        kind, dof = table.torque_kind[m], table.torque_dof[m]
        a, b = table.torque_param[m, 0], table.torque_param[m, 1]
        if kind == TORQUE_CONSTANT:
            tau[dof] += a
        elif kind == TORQUE_SPRING:
            tau[dof] -= a * (q[dof] - b)
        elif kind == TORQUE_DAMPER:
            tau[dof] -= a * dq[dof]
        elif kind == TORQUE_PD:
            k, param = table.torque_law[m], table.torque_param[m]
            error = q[dof] - values[k, 0]
            tau[dof] += _controller_output(
                -a * error - b * (dq[dof] - values[k, 1]), error,
                (param[3], param[2], param[4], param[5]),
                (table.torque_state[m, 0], table.torque_state[m, 1]), z, z_rate)
        elif kind == TORQUE_PROFILE:
            tau[dof] += values[table.torque_law[m], 0]


@numba.njit(cache=True, inline="always")
def base_control(control, base_pose, base_twist, z, base_wrench, tau, z_rate):
    """Apply the :class:`BasePD` controllers ``control`` (a :class:`BaseControl`) at the base
    pose (4, 4, body to world), twist (6,, body frame) and controller states ``z``: add their
    wrenches ``[f; m]`` (N, N m; body frame of the base, about its origin) to ``base_wrench``
    (6,), or their joint torques to ``tau`` (nv,); write the rates of their states into
    ``z_rate``."""
    error, relative, output = np.empty(6), np.empty((3, 3)), np.empty(6)
    for c in range(control.kp.shape[0]):
        target, integral, actuator = control.target[c], control.state[c, 0], \
            control.state[c, 1]
        for i in range(3):
            error[i] = 0.0
            for k in range(3):
                error[i] += base_pose[k, i] * (base_pose[k, 3] - target[k, 3])
                relative[i, k] = (target[0, i] * base_pose[0, k] + target[1, i] * base_pose[1, k]
                                  + target[2, i] * base_pose[2, k])
        error[3:] = log_so3(relative)
        for i in range(6):
            output[i] = _controller_output(
                -control.kp[c, i] * error[i]
                - control.kd[c, i] * (base_twist[i] - control.target_twist[c, i]),
                error[i], (control.ki[c, i], control.limit[c, i],
                           control.time_constant[c], control.rate[c, i]),
                (integral + i if integral >= 0 else -1, actuator + i if actuator >= 0 else -1),
                z, z_rate)
        if control.on_base[c]:
            base_wrench += output
        else:
            for dof in range(tau.shape[0]):
                for i in range(6):
                    tau[dof] += control.joint_weights[c, dof, i] * output[i]
