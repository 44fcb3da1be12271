"""Joint motion laws (imposed joints, ``bo = 1``) and torque laws (``bo = 0``).

A *time law* is a function of time with two derivatives, ``r(t), r_dot(t), r_ddot(t)``:
:class:`Harmonic` (with a smooth ramp), :class:`Tabulated` (a cubic spline through samples),
:class:`Constant` and :class:`UserMotion` (a Python callable). It can impose a joint's motion
(``simulate(motions=...)``), be the target of a :class:`PD` controller, or be a torque profile.

A *torque law* gives an actuation torque that may depend on the joint's state: :class:`Spring`,
:class:`Damper`, :class:`PD`, :class:`TorqueProfile`, a number (constant torque), or
:class:`UserTorque` (a Python callable). Several laws on one coordinate add up; the joint's own
passive spring-damper (from the model) acts in addition.

Every law except the two ``User*`` ones is compiled into flat arrays (:func:`compile_laws`) and
evaluated inside the compiled integrator at no Python cost. A ``User*`` law runs Python at every
right-hand-side evaluation: see :class:`UserTorque` for the cost.
"""

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numba
import numpy as np
from scipy.interpolate import CubicSpline

from softloco.errors import ModelError, StateError, field_error
from softloco.validation import as_number

LAW_HARMONIC = 0
LAW_SPLINE = 1
LAW_PYTHON = 2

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

    Parameters
    ----------
    amplitude : float       rad or m.
    frequency : float       Hz.
    phase : float           rad.
    offset : float          rad or m, not ramped (start the joint at ``offset``).
    ramp : float            duration of the ramp, s (>= 0).
    """

    amplitude: float
    frequency: float
    phase: float = 0.0
    offset: float = 0.0
    ramp: float = 0.0

    def __post_init__(self):
        for name in ("amplitude", "frequency", "phase", "offset"):
            object.__setattr__(self, name, _finite(getattr(self, name), name))
        object.__setattr__(self, "ramp", _finite(self.ramp, "ramp", positive=True))

    def _params(self):
        return LAW_HARMONIC, (self.amplitude, 2.0 * math.pi * self.frequency, self.phase,
                              self.offset, self.ramp)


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


@dataclass(frozen=True, eq=False)
class PD(TorqueLaw):
    """``tau = -kp (q - r(t)) - kd (dq - r_dot(t))`` tracking ``target`` (a TimeLaw or a number)."""

    kp: float
    kd: float
    target: Any = 0.0

    def __post_init__(self):
        object.__setattr__(self, "kp", _finite(self.kp, "kp"))
        object.__setattr__(self, "kd", _finite(self.kd, "kd"))
        if not isinstance(self.target, TimeLaw):
            object.__setattr__(self, "target", Constant(_finite(self.target, "target")))

    def describe(self):
        return {"law": "PD", "kp": self.kp, "kd": self.kd, "target": self.target.describe()}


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


def _jsonable(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, TimeLaw | TorqueLaw):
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
    torque_param : (M, 2)        spring: stiffness, rest; damper: damping, 0; PD: kp, kd;
                                 constant: torque, 0.
    torque_law : (M,) int64      time law of a PD target or a profile (-1 otherwise).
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


class CompiledLaws(NamedTuple):
    """What :func:`compile_laws` returns: the arrays, the Python callables and a description.

    ``python_laws`` lists the :class:`UserMotion` laws in the order of their ``LAW_PYTHON``
    index; ``python_torques`` the ``(coordinate, UserTorque)`` pairs.
    """

    table: LawTable
    imposed: np.ndarray
    python_laws: tuple
    python_torques: tuple
    description: dict


def _coordinates(model, key, field):
    """Coordinates addressed by ``"joint"`` (all of them) or ``"joint[k]"`` (the k-th)."""
    name, index = key, None
    if isinstance(key, str) and key.endswith("]") and "[" in key:
        name, _, rest = key.partition("[")
        try:
            index = int(rest[:-1])
        except ValueError:
            raise field_error(ModelError, field, key, "must be 'joint' or 'joint[k]'") from None
    if not isinstance(name, str) or name not in model.joint_names:
        raise field_error(ModelError, field, key,
                          f"must name a joint with degrees of freedom, one of "
                          f"{list(model.joint_names)} (optionally 'joint[k]')")
    joint = model.joint_slice(name)
    coordinates = list(range(joint.start, joint.stop))
    if index is None:
        return coordinates
    if not 0 <= index < len(coordinates):
        raise field_error(ModelError, field, key, f"coordinate index must be in [0, {len(coordinates)})")
    return [coordinates[index]]


class _Builder:
    """Accumulates time laws and torque terms into the arrays of a :class:`LawTable`."""

    def __init__(self):
        self.law_kind, self.law_param, self.starts, self.coefs = [], [], [], []
        self.python_laws, self.python_torques, self.terms = [], [], []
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
        if isinstance(law, TimeLaw):
            law = TorqueProfile(law)
        if isinstance(law, Spring):
            self.terms.append((TORQUE_SPRING, dof, (law.stiffness, law.rest), -1))
        elif isinstance(law, Damper):
            self.terms.append((TORQUE_DAMPER, dof, (law.damping, 0.0), -1))
        elif isinstance(law, PD):
            self.terms.append((TORQUE_PD, dof, (law.kp, law.kd), self.time_law(law.target, field)))
        elif isinstance(law, TorqueProfile):
            self.terms.append((TORQUE_PROFILE, dof, (0.0, 0.0), self.time_law(law.law, field)))
        elif isinstance(law, UserTorque):
            self.terms.append((TORQUE_PYTHON, dof, (0.0, 0.0), len(self.python_torques)))
            self.python_torques.append((dof, law))
        else:
            self.terms.append((TORQUE_CONSTANT, dof, (_finite(law, field), 0.0), -1))

    def table(self, motion_law):
        terms = self.terms
        return LawTable(
            np.array(self.law_kind, dtype=np.int64),
            np.array(self.law_param, dtype=float).reshape(-1, 5),
            np.array(self.starts, dtype=float),
            np.array(self.coefs, dtype=float).reshape(-1, 4),
            motion_law,
            np.array([t[0] for t in terms], dtype=np.int64),
            np.array([t[1] for t in terms], dtype=np.int64),
            np.array([t[2] for t in terms], dtype=float).reshape(-1, 2),
            np.array([t[3] for t in terms], dtype=np.int64),
        )


def _as_mapping(value, field):
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise field_error(ModelError, field, value, "must be a dict {joint name: law}")
    return value


def compile_laws(model, motions=None, torques=None):
    """Compile ``motions`` and ``torques`` (dicts keyed by joint name or ``"joint[k]"``).

    ``motions[key]`` is a TimeLaw imposing the coordinates of ``key`` (``bo = 1``);
    ``torques[key]`` a torque law, a TimeLaw (torque profile), a number, or a list of them
    (summed), acting on torque-driven coordinates. Returns :class:`CompiledLaws`.
    """
    motions, torques = _as_mapping(motions, "motions"), _as_mapping(torques, "torques")
    builder = _Builder()
    motion_law = np.full(model.nv, -1, dtype=np.int64)
    description = {"motions": {}, "torques": {}}
    for key, law in motions.items():
        for dof in _coordinates(model, key, "motions"):
            motion_law[dof] = builder.time_law(law, f"motions[{key!r}]")
        description["motions"][str(key)] = law.describe()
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
        laws = list(laws) if isinstance(laws, list | tuple) else [laws]
        for dof in _coordinates(model, key, "torques"):
            if imposed[dof]:
                raise field_error(ModelError, "torques", key,
                                  "the joint's motion is imposed; its torque is computed")
            for law in laws:
                builder.torque(law, dof, f"torques[{key!r}]")
        description["torques"][str(key)] = [
            law.describe() if isinstance(law, TimeLaw | TorqueLaw) else law for law in laws
        ]
    return CompiledLaws(builder.table(motion_law), imposed, tuple(builder.python_laws),
                        tuple(builder.python_torques), description)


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


@numba.njit(cache=True)
def _harmonic(param, t):
    amplitude, omega, phase, offset, ramp = param[0], param[1], param[2], param[3], param[4]
    s, ds, dds = _smoothstep(t, ramp)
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
        if kind == LAW_HARMONIC:
            out[k, 0], out[k, 1], out[k, 2] = _harmonic(param, t)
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


@numba.njit(cache=True)
def torque_law_values(table, values, q, dq, tau):
    """Add the compiled torque laws at the state ``q, dq`` (nv,) to ``tau`` (nv,)."""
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
            k = table.torque_law[m]
            tau[dof] -= a * (q[dof] - values[k, 0]) + b * (dq[dof] - values[k, 1])
        elif kind == TORQUE_PROFILE:
            tau[dof] += values[table.torque_law[m], 0]
