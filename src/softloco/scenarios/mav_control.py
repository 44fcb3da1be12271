"""Closed-loop hovering of the paper's MAV: a hover controller acting through the stroke.

Open-loop hovering of the paper's design is pitch-unstable (docs/reproduction.md): the wings'
fore-aft swing rocks the light body, the rocking adds to the wings' passive twist and halves
the lift, and no passive parameter set both climbs and stays level. Flapping MAVs hover under
feedback; :class:`HoverControl` is such a feedback, compiled into the run as a
:class:`~softloco.integrate.WingbeatControl` on the two stroke joints:

- altitude (world z of the body's centre): the stroke amplitude of both wings (collective);
- pitch (rotation about s0): a mean stroke offset, both wings' mean position moved towards
  +n0 or -n0 together, which moves the lift's point of application fore and aft;
- roll (about n0): a left-right difference of amplitude;
- yaw (about a0): a left-right difference of offset (gains 0 by default: a mean offset does
  not change a wing's mean drag moment about a0, so this channel has little authority; the
  symmetric flight keeps roll and yaw at zero anyway).

The errors are the base's pose against the set point (pitch ``pitch``, level otherwise, at
the initial position, plus a commanded climb of ``climb`` m at constant rate over
``climb_time``), each channel a PID (rad of stroke per m or per rad) saturated at ``limit``,
followed by a second-order servo of ``bandwidth`` Hz (the stroke actuator).

The controlled MAV is the ``controlled`` parameter set (:meth:`MavParameters.controlled`): the
calibrated wing's shear modulus with a lighter leading edge and a heavier body, at the
calibrated total mass. Frames and units: :mod:`softloco.scenarios.mav_hovering`.
"""

import math
from dataclasses import asdict, dataclass

import numpy as np

from softloco.errors import ModelError, field_error
from softloco.integrate import Tabulated, WingbeatControl
from softloco.spatial.lie import exp_so3, log_so3
from softloco.validation import as_number

#: the flight envelope of the set points: |pitch| (rad) and |climb rate| (m/s) at most
MAX_PITCH = math.radians(30.0)
MAX_CLIMB_RATE = 0.5
#: cycles after the ramp before the hover is judged (the paper's initial state must settle)
SETTLE_CYCLES = 4
#: the headline's tolerances on the cycle-averaged pitch (deg) and altitude (m)
PITCH_TOLERANCE_DEG = 5.0
ALTITUDE_TOLERANCE_M = 0.01

# (amplitude weights, offset weights) of each stroke joint on the channels
# [x, y, z, about s0, about n0, about a0] (the left stroke's law is the right one's mirror)
_STROKE_WEIGHTS = {
    "right_stroke": ((0, 0, 1, 0, -1, 0), (0, 0, 0, 1, 0, 1)),
    "left_stroke": ((0, 0, -1, 0, -1, 0), (0, 0, 0, -1, 0, 1)),
}


def _gains(value, field):
    """Three gains (kp, kd, ki), each a finite number >= 0."""
    if not isinstance(value, list | tuple) or len(value) != 3:
        raise field_error(ModelError, field, value, "must be three gains (kp, kd, ki)")
    return tuple(as_number(v, f"{field}[{k}]", ModelError, minimum=0.0, inclusive=True)
                 for k, v in enumerate(value))


@dataclass(frozen=True)
class HoverControl:
    """The hover controller of the MAV (module docstring).

    Gains ``(kp, kd, ki)`` per channel: ``altitude_gains`` in rad/m, rad s/m, rad/(m s) (of
    stroke amplitude); ``pitch_gains``, ``roll_gains``, ``yaw_gains`` in rad/rad, rad s/rad,
    rad/(rad s) (of stroke offset or difference). ``pitch`` the pitch set point (rad, about
    s0, |pitch| <= 30 deg); ``climb`` (m) commanded at constant rate over ``climb_time`` (s),
    |climb / climb_time| <= 0.5 m/s; ``limit`` (rad) the saturation of each channel;
    ``bandwidth`` (Hz) and ``damping_ratio`` of the stroke servo.
    """

    altitude_gains: tuple = (8.0, 1.0, 80.0)
    pitch_gains: tuple = (0.3, 0.04, 0.0)
    roll_gains: tuple = (0.3, 0.04, 0.0)
    yaw_gains: tuple = (0.0, 0.0, 0.0)
    pitch: float = 0.0
    climb: float = 0.0
    climb_time: float = 0.4
    limit: float = 0.6
    bandwidth: float = 8.0
    damping_ratio: float = 0.7

    def __post_init__(self):
        for name in ("altitude_gains", "pitch_gains", "roll_gains", "yaw_gains"):
            object.__setattr__(self, name, _gains(getattr(self, name), name))
        pitch = as_number(self.pitch, "pitch", ModelError)
        if abs(pitch) > MAX_PITCH:
            raise field_error(ModelError, "pitch", self.pitch, "is outside the flight envelope: "
                              f"|pitch| <= {MAX_PITCH:.4f} rad (30 deg)")
        climb = as_number(self.climb, "climb", ModelError)
        climb_time = as_number(self.climb_time, "climb_time", ModelError, minimum=0.0)
        if abs(climb) > MAX_CLIMB_RATE * climb_time:
            raise field_error(ModelError, "climb", self.climb, "is outside the flight envelope: "
                              f"|climb| / climb_time <= {MAX_CLIMB_RATE:g} m/s (climb_time = "
                              f"{climb_time:g} s)")
        for name in ("limit", "bandwidth", "damping_ratio"):
            as_number(getattr(self, name), name, ModelError, minimum=0.0)

    def target_pose(self, start):
        """The set point's world pose (4, 4): pitched by ``pitch`` about s0 at the initial
        position ``start`` (3,) m."""
        pose = np.eye(4)
        pose[:3, :3] = exp_so3(np.array([self.pitch, 0.0, 0.0]))
        pose[:3, 3] = start
        return pose

    def law(self, start):
        """The :class:`~softloco.integrate.WingbeatControl` of the two stroke joints, with the
        set point at the initial position ``start`` (3,) m."""
        gains = np.zeros((3, 6))
        for channel, values in ((2, self.altitude_gains), (3, self.pitch_gains),
                                (4, self.roll_gains), (5, self.yaw_gains)):
            gains[:, channel] = values
        climb = None if self.climb == 0.0 else Tabulated([0.0, self.climb_time],
                                                         [0.0, self.climb])
        return WingbeatControl(_STROKE_WEIGHTS, gains[0], gains[1], ki=gains[2],
                               limit=self.limit, target_pose=self.target_pose(start),
                               target_position=(None, None, climb), bandwidth=self.bandwidth,
                               damping_ratio=self.damping_ratio)

    def target_altitude(self, time, start):
        """The commanded altitude (ns,) m at ``time`` (ns,) s from ``start`` (m)."""
        return start + self.climb * np.clip(np.asarray(time) / self.climb_time, 0.0, 1.0)

    def describe(self):
        """The settings as a JSON-serialisable dict."""
        return asdict(self)


def _cycles(time, period, first):
    """Masks (ns,) of the whole stroke cycles from cycle ``first`` (index, from t = 0)."""
    count = math.floor(time[-1] / period + 1e-9)
    return [(time >= k * period - 1e-12) & (time <= (k + 1) * period + 1e-12)
            for k in range(first, count)]


def hover_metrics(p, control, trajectory, stroke, twist):
    """The controlled flight's figures: per whole cycle after the ramp and
    :data:`SETTLE_CYCLES` cycles, the cycle-averaged pitch (deg) and altitude (m) against
    their set points (largest deviations), the intra-cycle rocking (half the peak-to-peak
    pitch within a cycle, deg), the rise (m) at 0.4 s (the paper's Fig. 5b), the largest pitch
    deviation over the whole run (deg, a tumble shows there), the mean stroke amplitude and
    offset (deg, right wing) the controller settles on, and whether the headline holds."""
    time, poses = trajectory.time, trajectory.base_pose
    start = poses[0, :3, 3]
    target = control.target_pose(start)
    error = np.array([log_so3(target[:3, :3].T @ g[:3, :3]) for g in poses])
    altitude_error = poses[:, 2, 3] - control.target_altitude(time, start[2])
    first = int(round(p.ramp_cycles)) + SETTLE_CYCLES
    cycles = _cycles(time, p.period, first)
    mean = np.array([[error[m, 0].mean(), altitude_error[m].mean()] for m in cycles]) \
        if cycles else np.full((0, 2), math.nan)
    rocking = [0.5 * np.ptp(error[m, 0]) for m in cycles]
    pitch_dev = math.degrees(np.abs(mean[:, 0]).max()) if cycles else math.nan
    altitude_dev = float(np.abs(mean[:, 1]).max()) if cycles else math.nan
    nan = math.nan
    rise_time = 0.4
    rise = float(np.interp(rise_time, time, poses[:, 2, 3]) - start[2]) \
        if time[-1] >= rise_time - 1e-12 else nan
    settled = np.any(cycles, axis=0) if cycles else np.zeros(time.shape, dtype=bool)
    return {
        "controlled": True,
        "pitch_set_point_deg": math.degrees(control.pitch),
        "commanded_climb_m": control.climb,
        "judged_cycles": len(cycles),
        "judged_from_s": first * p.period,
        "cycle_pitch_max_deviation_deg": pitch_dev,
        "cycle_altitude_max_deviation_m": altitude_dev,
        "rocking_mean_deg": math.degrees(float(np.mean(rocking))) if cycles else nan,
        "rocking_max_deg": math.degrees(float(np.max(rocking))) if cycles else nan,
        "max_pitch_deviation_deg": math.degrees(float(np.abs(error[:, 0]).max())),
        "max_roll_yaw_deg": math.degrees(float(np.abs(error[:, 1:]).max())),
        "rise_at_0.4s_m": rise,
        "stroke_amplitude_deg": math.degrees(0.5 * np.ptp(stroke[settled, 0]))
        if cycles else nan,
        "stroke_offset_deg": math.degrees(float(stroke[settled, 0].mean())) if cycles else nan,
        "judged_twist_amplitude_deg": math.degrees(0.5 * np.ptp(twist[settled, 0]))
        if cycles else nan,
        "pitch_holds": bool(pitch_dev <= PITCH_TOLERANCE_DEG),
        "altitude_holds": bool(altitude_dev <= ALTITUDE_TOLERANCE_M),
    }


def headline(metrics):
    """One line: whether the controlled hover holds its set points, with the numbers."""
    if not metrics["judged_cycles"]:
        return ("headline: not judged (the run is shorter than the ramp and "
                f"{SETTLE_CYCLES} settling cycles)")
    holds = metrics["pitch_holds"] and metrics["altitude_holds"]
    line = (f"headline: {'holds' if holds else 'does NOT hold'}: over "
            f"{metrics['judged_cycles']} cycles from t = {metrics['judged_from_s']:.2f} s the "
            f"cycle-averaged pitch stays within {metrics['cycle_pitch_max_deviation_deg']:.2f} "
            f"deg of its set point (limit {PITCH_TOLERANCE_DEG:g}) and the altitude within "
            f"{1e3 * metrics['cycle_altitude_max_deviation_m']:.1f} mm (limit "
            f"{1e3 * ALTITUDE_TOLERANCE_M:g}); intra-cycle rocking +-"
            f"{metrics['rocking_mean_deg']:.1f} deg")
    if metrics["commanded_climb_m"]:
        line += (f"; commanded climb {metrics['commanded_climb_m']:g} m: risen "
                 f"{metrics['rise_at_0.4s_m']:.3f} m at 0.4 s, largest pitch deviation "
                 f"{metrics['max_pitch_deviation_deg']:.1f} deg")
    return line
