"""Position Verlet on SE(3): PyElastica's ``PositionVerlet``, one evaluation per step, with the
velocities of its evaluation predicted at the step's midpoint.

One step of size h from ``(t, y)`` in the chart of the step's start (``theta = y[:6] = 0``,
the base pose ``anchor``), ``eta`` the base twist (body frame), ``q, dq`` the joint
coordinates and velocities, ``z`` the controller states, ``f_-`` the derivative evaluated by
the previous step (at the start of the run: at ``(t_0, y_0)``):

1. half drift: ``g_1/2 = anchor exp(h/2 eta_n)`` (chart ``theta = h/2 eta_n``) and
   ``q_1/2 = q_n + h/2 dq_n``;
2. one evaluation ``f = dy/dt`` at ``t + h/2`` and the midpoint ``(g_1/2, q_1/2)`` with the
   velocities and controller states predicted there, ``(eta, dq, z)_n + h/2 f_-``;
3. kick: ``eta, dq, z <- (eta, dq, z)_n + h f``;
4. half drift with the new velocities: ``g_n+1 = g_1/2 exp(h/2 eta_n+1)``, so that
   ``theta_n+1 = log(exp(h/2 eta_n) exp(h/2 eta_n+1))``, and ``q_n+1 = q_1/2 + h/2 dq_n+1``.

Nothing is evaluated at the step's end: the next step starts from the kicked velocities.
When the accelerations depend on the positions and time only, the prediction does not enter
and this is PyElastica's PositionVerlet (Stormer-Verlet: order 2, symplectic, no energy drift
on a conservative joint system). PyElastica takes velocity-dependent forces (friction,
dampers, the gyroscopic terms of a spinning base) at the step's start velocities, which makes
it first order; the prediction (the previous step's accelerations over half a step, as in
Groot and Warren's modified velocity Verlet) keeps it second order at no extra evaluation.
Stable for an undamped mode of angular frequency omega when ``h omega < 2``; damping narrows
that bound more than for PyElastica's kick (to ``h c < 1`` for a pure damping rate c, against
2; ``h omega < 0.47`` for a critically damped mode, against 0.83). Imposed coordinates are
drifted and kicked like the others; the evaluation replaces them by their laws, as in every
method.

Dense output (:func:`dense_value`): on each step the positions (``theta`` and ``q``) are the
quadratic through the step's start value, its slope ``h`` times the start velocity and the end
value; the velocities and controller states are linear between the step's ends. On the joint
coordinates this is exactly the motion under the constant acceleration ``(dq_n+1 - dq_n) / h``
(the position's derivative is the interpolated velocity); its interpolation error, ``O(h^3)`` on
positions and ``O(h^2)`` on velocities, is below the scheme's global error, so the samples are
second order too. Samples at a step's end are the step's values.
"""

import numba
import numpy as np

from softloco.integrate.system import Q_START, derivative
from softloco.spatial.action import compose_into
from softloco.spatial.lie import exp_se3, log_se3


@numba.njit(cache=True)
def step(system, t, anchor, y, f_previous, h, f, y_new):
    """One position-Verlet step of size h (s) from ``(t, y)`` (n,), ``y[:6] = 0`` in the chart
    of ``anchor`` (4, 4), ``f_previous`` (n,) the previous step's midpoint derivative (at the
    start: the derivative at ``(t, y)``): writes the derivative at this step's midpoint into
    ``f`` (n,) and the new state, in the same chart, into ``y_new`` (n,). Returns the
    evaluations made (1). Called, not inlined, as ``driver._radau_step`` (why there)."""
    nq = system.nq
    half = 0.5 * h
    stage = np.empty_like(y)
    for r in range(6):
        stage[r] = half * y[6 + r]
        stage[6 + r] = y[6 + r] + half * f_previous[6 + r]
    for k in range(nq):
        stage[Q_START + k] = y[Q_START + k] + half * y[Q_START + nq + k]
    for i in range(Q_START + nq, y.shape[0]):      # dq and z, predicted at the midpoint
        stage[i] = y[i] + half * f_previous[i]
    derivative(system, t + half, anchor, stage, f)
    for r in range(6, 12):
        y_new[r] = y[r] + h * f[r]
    for i in range(Q_START + nq, y.shape[0]):      # dq and the controller states z
        y_new[i] = y[i] + h * f[i]
    for k in range(nq):
        y_new[Q_START + k] = stage[Q_START + k] + half * y_new[Q_START + nq + k]
    pose = np.empty((4, 4))
    compose_into(exp_se3(stage[0:6]), exp_se3(half * y_new[6:12]), pose)
    y_new[0:6] = log_se3(pose)
    return 1


@numba.njit(cache=True)
def dense_value(nq, y, y_new, h, x, out):
    """State (n,) at the fraction x in [0, 1] of the step of size h (s) from ``y`` to ``y_new``
    (both (n,), the step's chart): positions quadratic, velocities and controller states linear
    (module docstring)."""
    for i in range(y.shape[0]):
        out[i] = y[i] + x * (y_new[i] - y[i])
    for r in range(6):
        out[r] = _quadratic(y[r], y_new[r], h * y[6 + r], x)
    for k in range(nq):
        i = Q_START + k
        out[i] = _quadratic(y[i], y_new[i], h * y[i + nq], x)


@numba.njit(cache=True, inline="always")
def _quadratic(start, end, slope, x):
    """The quadratic of value ``start`` and derivative ``slope`` at x = 0, ``end`` at x = 1."""
    return start + x * slope + x * x * (end - start - slope)
