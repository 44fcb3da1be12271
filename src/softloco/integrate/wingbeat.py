"""Wingbeat control: feedback on the reference body's pose through the imposed stroke.

A flapping MAV does not steer with torques on its body: it changes how its wings beat. The
:class:`WingbeatControl` of this module measures the reference body's pose and twist, and
modulates the amplitude and the mean offset of the :class:`~softloco.integrate.laws.Harmonic`
motions imposed on chosen joints (the stroke joints), as hover controllers of flapping MAVs do:
stroke amplitude for altitude, a mean stroke offset for pitch, left-right differences of
amplitude and offset for roll and yaw. Everything is compiled: the controller is evaluated in
the integrator's right-hand side, with its states in the state vector's controller block.

Channels. Six errors, ``e = [p - p_target(t); log(R_target^T R)]``: the base origin's world
position (m, world axes) and its attitude (rotation vector, rad, base body axes), with rates
``e_dot = [R v - p_target_dot(t); w]`` (``eta = [v; w]`` the base twist, body frame). Each
channel ``i`` gives a command (rad)::

    u_i = clip(-kp_i e_i - kd_i e_dot_i - ki_i z_i, -limit_i, limit_i)

(``z_i = int e_i dt`` when ``ki`` is given, with the conditional-integration anti-windup of
:class:`~softloco.integrate.laws.PD`), followed by a second-order servo, the modulation
``m_i`` (rad), from rest at 0 (the wing actuator's bandwidth; it also keeps the stroke
smooth, as an imposed motion needs two derivatives)::

    m_i'' = omega_n^2 (u_i - m_i) - 2 zeta omega_n m_i'

Joint ``j``, imposed ``r_j(t) = o_j + s(t) A_j cos(2 pi f t + phi_j)`` (a ``Harmonic`` with its
ramp ``s``), then follows::

    r_j = o_j + offset_weights_j . m + s(t) (A_j + amplitude_weights_j . m) cos(2 pi f t + phi_j)

with its two time derivatives exact (from ``m, m', m''``).
"""

import math
from typing import NamedTuple

import numba
import numpy as np

from softloco.errors import ModelError, field_error
from softloco.integrate.laws import (
    LAW_HARMONIC,
    Harmonic,
    MotionController,
    TimeLaw,
    _controller_output,
    _coordinates,
    _harmonic,
    _six,
)
from softloco.spatial.lie import log_so3
from softloco.validation import as_float_array, as_number, as_rigid_transform


class WingbeatTable(NamedTuple):
    """The compiled :class:`WingbeatControl`.

    Attributes
    ----------
    kp, kd, ki, limit : (6,)     gains (rad/m, rad s/m, rad/(m s); rad/rad ...) and saturations.
    target : (4, 4)              target pose (world); its translation is added to the position
                                 laws.
    position_law : (3,) int64    time law of each world coordinate of the target (-1: none).
    servo : (2,)                 omega_n (rad/s), zeta.
    state : (2,) int64           indices in z of the first of the 6 integrals (-1: none) and of
                                 the 12 servo states (m_0, m_0', m_1, m_1', ...).
    law : (J,) int64             time law (a Harmonic) of each modulated joint.
    amplitude_weights, offset_weights : (J, 6)  rad of amplitude and offset per rad of m.
    """

    kp: np.ndarray
    kd: np.ndarray
    ki: np.ndarray
    limit: np.ndarray
    target: np.ndarray
    position_law: np.ndarray
    servo: np.ndarray
    state: np.ndarray
    law: np.ndarray
    amplitude_weights: np.ndarray
    offset_weights: np.ndarray


def _position_law(value, axis):
    """A world coordinate's target: a TimeLaw, or a number (m), or None."""
    if value is None or isinstance(value, TimeLaw):
        return value
    return Harmonic(0.0, 0.0, offset=as_number(value, f"target_position[{axis}]", ModelError))


class WingbeatControl(MotionController):
    """Feedback on the base pose through the amplitude and offset of imposed stroke motions.

    Key it by the reference body's name in ``simulate(motions=...)``, beside the ``Harmonic``
    laws it modulates: ``motions={"right_stroke": Harmonic(...), "left_stroke": Harmonic(...),
    "body": WingbeatControl(...)}``. The channels, the law and the servo: module docstring.

    Parameters
    ----------
    joints : dict               ``{joint key: (amplitude_weights (6,), offset_weights (6,))}``,
                                the joints whose Harmonic motions are modulated, rad per rad of
                                each channel's modulation.
    kp, kd : float or (6,)      per channel: rad/m and rad s/m (position), rad/rad and
                                rad s/rad (attitude).
    ki : float or (6,)          rad/(m s), rad/(rad s); None (the default): no integral term.
    limit : float or (6,)       saturation of each channel's command, rad (> 0; inf: none).
    target_pose : (4, 4)        world pose of the set point (default: the identity).
    target_position : (3,)      laws (TimeLaw, a number in m, or None) added to the target's
                                world position (a commanded climb: a law on z).
    bandwidth : float           the servo's natural frequency, Hz (> 0).
    damping_ratio : float       the servo's damping ratio (> 0).
    """

    def __init__(self, joints, kp, kd, ki=None, limit=math.inf, target_pose=None,
                 target_position=(None, None, None), bandwidth=5.0, damping_ratio=0.7):
        if not isinstance(joints, dict) or not joints:
            raise field_error(ModelError, "joints", joints, "must be a non-empty dict "
                              "{joint key: (6 amplitude weights, 6 offset weights)}")
        self.joints = {key: as_float_array(weights, (2, 6), f"joints[{key!r}]", ModelError)
                       for key, weights in joints.items()}
        self.kp, self.kd = _six(kp, "kp"), _six(kd, "kd")
        self.ki = None if ki is None else _six(ki, "ki")
        self.limit = _six(limit, "limit", minimum=0.0)
        self.target_pose = np.eye(4) if target_pose is None else \
            as_rigid_transform(target_pose, "target_pose", ModelError)
        if not isinstance(target_position, list | tuple) or len(target_position) != 3:
            raise field_error(ModelError, "target_position", target_position,
                              "must be 3 entries (x, y, z): TimeLaw, number (m) or None")
        self.target_position = tuple(_position_law(v, axis) for axis, v in
                                     zip("xyz", target_position, strict=True))
        self.bandwidth = as_number(bandwidth, "bandwidth", ModelError, minimum=0.0)
        self.damping_ratio = as_number(damping_ratio, "damping_ratio", ModelError, minimum=0.0)

    def describe(self):
        return {"law": "WingbeatControl",
                "joints": {key: w.tolist() for key, w in self.joints.items()},
                "kp": self.kp.tolist(), "kd": self.kd.tolist(),
                "ki": None if self.ki is None else self.ki.tolist(),
                "limit": self.limit.tolist(), "target_pose": self.target_pose.tolist(),
                "target_position": [None if law is None else law.describe()
                                    for law in self.target_position],
                "bandwidth": self.bandwidth, "damping_ratio": self.damping_ratio}

    def compile(self, model, builder, motion_law, field):
        """The :class:`WingbeatTable` of this controller, its time laws and states added to
        ``builder`` (the laws' ``_Builder``, after every other law); ``motion_law`` (nv,) the
        law of each imposed coordinate. Errors name ``field``."""
        laws, used = [], [term[3] for term in builder.terms]     # laws of PDs, profiles
        for key in self.joints:
            coordinates = _coordinates(model, key, f"{field} joints")
            law = motion_law[coordinates[0]] if len(coordinates) == 1 else -1
            if law < 0 or builder.law_kind[law] != LAW_HARMONIC or law in used \
                    or np.count_nonzero(motion_law == law) != 1:
                raise field_error(ModelError, f"{field} joints", key, "must name one coordinate "
                                  "whose motion is imposed by a Harmonic of its own (not shared "
                                  "with another coordinate or a torque law)")
            laws.append(law)
        position = np.array([-1 if law is None else builder.time_law(law, field)
                             for law in self.target_position], dtype=np.int64)
        base = model.body_names[0]
        integral = builder.controller_states(f"{base}.integral", 6, self.ki is not None)
        servo = builder.controller_states(f"{base}.servo", 12)
        weights = np.array(list(self.joints.values())).reshape(len(laws), 2, 6)
        return WingbeatTable(
            self.kp, self.kd, np.zeros(6) if self.ki is None else self.ki, self.limit,
            self.target_pose, position,
            np.array([2.0 * math.pi * self.bandwidth, self.damping_ratio]),
            np.array([integral, servo], dtype=np.int64), np.array(laws, dtype=np.int64),
            np.ascontiguousarray(weights[:, 0]), np.ascontiguousarray(weights[:, 1]))


@numba.njit(cache=True, inline="always")
def _errors(control, values, base_pose, base_twist, error, rate):
    """The six channel errors and their rates (module docstring) into ``error``, ``rate``."""
    target = control.target
    for i in range(3):
        law = control.position_law[i]
        goal, goal_rate = target[i, 3], 0.0
        if law >= 0:
            goal, goal_rate = goal + values[law, 0], values[law, 1]
        error[i] = base_pose[i, 3] - goal
        rate[i] = -goal_rate
        for k in range(3):
            rate[i] += base_pose[i, k] * base_twist[k]
    relative = np.empty((3, 3))
    for i in range(3):
        for k in range(3):
            relative[i, k] = (target[0, i] * base_pose[0, k] + target[1, i] * base_pose[1, k]
                              + target[2, i] * base_pose[2, k])
    error[3:] = log_so3(relative)
    rate[3:] = base_twist[3:]


@numba.njit(cache=True)
def modulate_motions(control, table, values, t, base_pose, base_twist, z, z_rate):
    """Add the :class:`WingbeatTable` ``control``'s modulation to the values ``r, r_dot,
    r_ddot`` (L, 3) of its joints' Harmonic laws (of the law table ``table``) at time ``t``,
    base pose (4, 4) and twist (6,); write the rates of its states into ``z_rate``."""
    error, rate, m = np.empty(6), np.empty(6), np.empty((3, 6))
    _errors(control, values, base_pose, base_twist, error, rate)
    integral, servo = control.state[0], control.state[1]
    omega, zeta = control.servo[0], control.servo[1]
    for i in range(6):
        command = _controller_output(
            -control.kp[i] * error[i] - control.kd[i] * rate[i], error[i],
            (control.ki[i], control.limit[i], 1.0, math.inf),
            (integral + i if integral >= 0 else -1, -1), z, z_rate)
        m[0, i], m[1, i] = z[servo + 2 * i], z[servo + 2 * i + 1]
        m[2, i] = omega * omega * (command - m[0, i]) - 2.0 * zeta * omega * m[1, i]
        z_rate[servo + 2 * i], z_rate[servo + 2 * i + 1] = m[1, i], m[2, i]
    for j in range(control.law.shape[0]):
        k, p = control.law[j], table.law_param[control.law[j]]
        h = _harmonic((1.0, p[1], p[2], 0.0, p[4]), t)       # s(t) cos(omega t + phase)
        a, o = np.zeros(3), np.zeros(3)      # amplitude and offset, and their rates
        for d in range(3):
            for i in range(6):
                a[d] += control.amplitude_weights[j, i] * m[d, i]
                o[d] += control.offset_weights[j, i] * m[d, i]
        values[k, 0] += o[0] + a[0] * h[0]
        values[k, 1] += o[1] + a[1] * h[0] + a[0] * h[1]
        values[k, 2] += o[2] + a[2] * h[0] + 2.0 * a[1] * h[1] + a[0] * h[2]
