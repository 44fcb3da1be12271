"""Fixed-step Runge-Kutta-Munthe-Kaas integration (order 4) of the free-floating dynamics.

Over one step the base pose is written ``g_0(t) = g_0(t_n) exp(Theta(t)^)`` with ``Theta(t_n) = 0``;
``Theta`` obeys ``dTheta/dt = T(Theta)^-1 eta_0`` (T the right tangent operator of SE(3)), so the
classical RK4 on ``(Theta, eta_0, q, dq)`` is fourth-order accurate and keeps ``g_0`` on SE(3)
exactly (up to round-off), whatever the step.
"""

import numpy as np

from softloco.dynamics.mixed import mixed_dynamics
from softloco.spatial.lie import exp_se3, tangent_se3_inv
from softloco.state import State


def _derivative(model, pose_start, y, t, controls):
    nv = model.nv
    theta, twist = y[:6], y[6:12]
    q, dq = y[12:12 + nv], y[12 + nv:]
    state = State(pose_start @ exp_se3(theta), twist, q, dq)
    result = mixed_dynamics(model, state, **controls(t, state))
    return np.concatenate((tangent_se3_inv(theta) @ twist, result.base_acceleration, dq,
                           result.joint_acceleration))


def rk4_step(model, state, t, dt, controls=None):
    """Advance ``state`` from time ``t`` by ``dt`` (s) with RKMK4; returns the new :class:`State`.

    ``controls(t, state)`` returns the keyword arguments of :func:`mixed_dynamics` (``imposed``,
    ``joint_acceleration``, ``joint_torque``, ``external_wrench``, ``added_inertia``); none by
    default (all joints torque-free).
    """
    controls = controls or (lambda t, state: {})
    nv = model.nv
    y0 = np.concatenate((np.zeros(6), state.base_twist, state.q, state.dq))
    g = state.base_pose
    k1 = _derivative(model, g, y0, t, controls)
    k2 = _derivative(model, g, y0 + 0.5 * dt * k1, t + 0.5 * dt, controls)
    k3 = _derivative(model, g, y0 + 0.5 * dt * k2, t + 0.5 * dt, controls)
    k4 = _derivative(model, g, y0 + dt * k3, t + dt, controls)
    y = y0 + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return State(g @ exp_se3(y[:6]), y[6:12], y[12:12 + nv], y[12 + nv:])


def simulate_fixed_step(model, state, duration, dt, controls=None, observe=None):
    """Integrate for ``duration`` (s) with steps of ``dt`` (s); returns times and states.

    ``observe(t, state)``, if given, is called at every step and its results are returned as a
    list in place of the states.
    """
    steps = int(round(duration / dt))
    times = np.arange(steps + 1) * dt
    record = observe or (lambda t, s: s)
    out = [record(0.0, state)]
    for n in range(steps):
        state = rk4_step(model, state, times[n], dt, controls)
        out.append(record(times[n + 1], state))
    return times, out
