"""WingbeatControl: feedback on the base pose through the amplitude and offset of imposed
Harmonic motions, against closed-form inputs and SciPy's linear-system response (the servo)."""

import math

import numpy as np
import pytest
from scipy import signal

import softloco
from softloco.errors import ModelError
from softloco.integrate import Harmonic, WingbeatControl

AMPLITUDE, FREQUENCY = 0.2, 3.0
BANDWIDTH, ZETA = 4.0, 0.6


def flapper():
    """A free base (no gravity) with a feather-light paddle on a revolute joint: the joint's
    imposed motion does not move the base (1e-9 kg), so the base keeps its initial twist."""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("base", softloco.RigidInertia(1.0, rotational_inertia=np.diag([0.1, 0.2, 0.3])))
    b.add_body("paddle", "base", softloco.RevoluteJoint((0.0, 0.0, 1.0)),
               softloco.RigidInertia(1e-9, rotational_inertia=1e-15 * np.eye(3)),
               placement=softloco.translation((0.1, 0.0, 0.0)), joint_name="stroke")
    return b.build()


def servo_response(time, command):
    """m, m' (ns,) of the servo m'' = w^2 (u - m) - 2 zeta w m' from rest, driven by the
    piecewise-linear command u(time) (SciPy's exact first-order-hold response)."""
    w = 2 * math.pi * BANDWIDTH
    system = signal.StateSpace([[0.0, 1.0], [-w * w, -2 * ZETA * w]], [[0.0], [w * w]],
                               np.eye(2), np.zeros((2, 1)))
    _, _, states = signal.lsim(system, command, time, interp=True)
    return states[:, 0], states[:, 1]


CASES = {
    # channel, base twist (body frame), offset weight?, kp, kd: the command u(t) is linear
    "altitude to amplitude": (2, (0.0, 0.0, 0.3, 0.0, 0.0, 0.0), False, 1.5, 0.4),
    "pitch to offset": (3, (0.0, 0.0, 0.0, 0.5, 0.0, 0.0), True, 0.8, 0.1),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_modulated_stroke_follows_the_servo_of_the_pid_command(case):
    """A base drifting up at 0.3 m/s (or spinning at 0.5 rad/s about x) from the set point: the
    error grows linearly, e = c t, so the command is u = -kp c t - kd c; the joint's motion is
    ``(A + m) cos(2 pi f t)`` (amplitude channel) or ``m + A cos(2 pi f t)`` (offset channel)
    with m the servo's response to u, to 1e-7 rad, and its rate to 1e-5 rad/s."""
    channel, twist, offset, kp, kd = CASES[case]
    gains = np.zeros((2, 6))
    gains[:, channel] = kp, kd
    weights = np.zeros((2, 6))
    weights[1 if offset else 0, channel] = 1.0
    control = WingbeatControl({"stroke": weights}, gains[0], gains[1], bandwidth=BANDWIDTH,
                              damping_ratio=ZETA)
    model = flapper()
    start = softloco.State(np.eye(4), np.array(twist), np.zeros(1), np.zeros(1))
    law = Harmonic(AMPLITUDE, FREQUENCY)
    trajectory = softloco.simulate(model, start, 0.6, method="dop853", rtol=1e-11, atol=1e-12,
                                   samples=601, motions={"stroke": law, "base": control})
    time = trajectory.time
    rate = twist[channel]
    m, m_dot = servo_response(time, -kp * rate * time - kd * rate)
    phase = 2 * math.pi * FREQUENCY * time
    carrier, carrier_dot = np.cos(phase), -2 * math.pi * FREQUENCY * np.sin(phase)
    if offset:
        expected = m + AMPLITUDE * carrier
        expected_dot = m_dot + AMPLITUDE * carrier_dot
    else:
        expected = (AMPLITUDE + m) * carrier
        expected_dot = m_dot * carrier + (AMPLITUDE + m) * carrier_dot
    assert np.abs(m).max() > 0.05                     # the modulation is not negligible
    assert trajectory.q[:, 0] == pytest.approx(expected, abs=1e-7)
    assert trajectory.dq[:, 0] == pytest.approx(expected_dot, abs=1e-5)
    # the servo's states are recorded, named: m_i and m_i' of channel i at servo[2i], [2i+1]
    assert trajectory.controller_names == tuple(f"base.servo[{k}]" for k in range(12))
    assert trajectory.controller_state[:, 2 * channel] == pytest.approx(m, abs=1e-7)
    assert trajectory.controller_state[:, 2 * channel + 1] == pytest.approx(m_dot, abs=1e-5)


def test_saturated_command_holds_the_modulation_at_the_limit():
    """A constant error 0.5 m above the set point with kp = 2 (u = -1 rad) and limit 0.3 rad:
    the modulation settles at -0.3 rad (the servo's steady state), the stroke offset with it."""
    control = WingbeatControl({"stroke": np.array([[0.0] * 6, [0, 0, 1, 0, 0, 0]])}, 2.0, 0.0,
                              limit=0.3, bandwidth=BANDWIDTH, damping_ratio=ZETA)
    model = flapper()
    pose = np.eye(4)
    pose[2, 3] = 0.5
    trajectory = softloco.simulate(model, softloco.State(pose, np.zeros(6), np.zeros(1),
                                                         np.zeros(1)),
                                   2.0, method="dop853", rtol=1e-10, atol=1e-12, samples=201,
                                   motions={"stroke": Harmonic(0.0, 0.0), "base": control})
    m, _ = servo_response(trajectory.time, np.full(trajectory.time.shape, -0.3))
    assert trajectory.q[:, 0] == pytest.approx(m, abs=1e-7)
    assert trajectory.q[-1, 0] == pytest.approx(-0.3, abs=1e-6)


def test_bad_controllers_name_the_field():
    law = Harmonic(AMPLITUDE, FREQUENCY)
    weights = np.zeros((2, 6))
    with pytest.raises(ModelError, match="kp"):
        WingbeatControl({"stroke": weights}, [1.0, "fast", 0, 0, 0, 0], 0.0)
    with pytest.raises(ModelError, match="bandwidth"):
        WingbeatControl({"stroke": weights}, 1.0, 0.0, bandwidth=0.0)
    with pytest.raises(ModelError, match=r"joints\['stroke'\]"):
        WingbeatControl({"stroke": np.zeros(6)}, 1.0, 0.0)
    model, start = flapper(), softloco.State.at_rest(flapper())
    control = WingbeatControl({"stroke": weights}, 1.0, 0.0)
    with pytest.raises(ModelError, match="Harmonic of its own"):       # not imposed
        softloco.simulate(model, start, 0.01, motions={"base": control})
    with pytest.raises(ModelError, match="motion controller"):
        softloco.simulate(model, start, 0.01, motions={"stroke": law, "base": law})
