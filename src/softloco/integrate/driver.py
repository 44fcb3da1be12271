"""The compiled integration loop: step-size control, samples, change of chart, divergence.

:func:`advance` runs the one compiled entry point of the run's method family
(:func:`advance_explicit`, :func:`advance_radau` or :func:`advance_verlet`). It takes at most
``max_steps`` steps and returns; the Python driver calls it in chunks (progress bar, Ctrl-C,
checkpoints between chunks). The steps depend only on the
:class:`~softloco.integrate.carry.Carry`, never on where a chunk ends, so a run split in chunks
or resumed from a checkpoint takes exactly the steps of an uninterrupted one.

Step-size control (explicit pairs, as in Hairer-Norsett-Wanner I, II.4 and SciPy):
``h_new = h min(10, max(0.2, 0.9 err^(-1/(p+1))))`` with no increase right after a
rejection; Radau uses Gustafsson's predictive controller and keeps h (and the LU factors) when
the change would be below 20 %. After every step the base pose is moved into the new chart,
``anchor <- anchor exp(theta^)``, and its rotation is re-orthonormalised (one Newton step of
the polar decomposition, a change at round-off level that keeps ``R^T R = I`` to ~1e-15 over
any number of steps).
"""

import math
from typing import NamedTuple

import numba
import numpy as np

from softloco.integrate import explicit, radau, verlet
from softloco.integrate.carry import (
    C_DETAIL,
    C_HAVE_SOL,
    C_JAC_CURRENT,
    C_NFEV,
    C_REJECTED,
    C_SAMPLE,
    C_STARTED,
    C_STATUS,
    C_STEPS,
    S_ERROR_OLD,
    S_MAX_ENERGY,
    S_STEP,
    S_STEP_OLD,
    S_STEP_PREV,
    S_TIME,
    S_VALUE,
    STATUS_ENERGY,
    STATUS_FINISHED,
    STATUS_NEWTON,
    STATUS_NONFINITE,
    STATUS_RUNNING,
    STATUS_STEP_SIZE,
    STATUS_STRAIN,
)
from softloco.integrate.system import (
    Q_START,
    chart_pose,
    controller_start,
    derivative,
    energies,
    evaluate,
    joint_inputs,
)
from softloco.integrate.tableaus import METHOD_RADAU, METHOD_VERLET

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
#: position Verlet checks the energy limit every this many steps (and at the end): the
#: invariants of the whole tree cost 15-20 % of a one-evaluation step, as much per evaluation
#: as RK4's check after every step of four
VERLET_ENERGY_EVERY = 4


class Settings(NamedTuple):
    """Integrator settings, read-only in the compiled loop.

    method : int            ``METHOD_*`` code.
    order : int             order of the error estimate (sets the first step size).
    adaptive : bool         False: constant steps of ``dt`` (always so for RK4 and Verlet).
    dt : float              fixed step (s); for adaptive methods, the first step (0: automatic).
    rtol : float            relative tolerance.
    atol : (n,) array       absolute tolerances, units of each state component.
    max_step, min_step      bounds on |h| (s); a step below ``min_step`` is a divergence.
    t_end : float           end time (s).
    max_energy : float      |kinetic + potential + elastic energy| above this (J) diverges;
                            NaN: ``1e6 (|E(0)| + 1 J)``.
    max_strain : float      ``|q_k| * strain_length[k]`` above this diverges.
    strain_length : (nv,)   per coordinate, the length L_k (m) over which a beam strain joint's
                            strain acts (so that |q| L is the rotation, rad, or the stretch or
                            shear, m, over its node); 1 for other joints with a passive
                            stiffness; 0 where ``max_strain`` does not apply.
    """

    method: int
    order: int
    adaptive: bool
    dt: float
    rtol: float
    atol: np.ndarray
    max_step: float
    min_step: float
    t_end: float
    max_energy: float
    max_strain: float
    strain_length: np.ndarray


class Samples(NamedTuple):
    """Output times (ns,) s and the states written there: base poses (ns, 4, 4) and state
    vectors (ns, n) (``theta`` zero)."""

    times: np.ndarray
    pose: np.ndarray
    y: np.ndarray


class Records(NamedTuple):
    """Per-sample outputs, preallocated for all samples (units: trajectory.SERIES)."""

    base_acceleration: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    joint_torque: np.ndarray
    body_wrench: np.ndarray
    spatial_momentum: np.ndarray
    kinetic_energy: np.ndarray
    potential_energy: np.ndarray
    elastic_energy: np.ndarray


def new_records(ns, nb, nq, nv):
    """Zeroed :class:`Records` for ``ns`` samples."""
    return Records(np.zeros((ns, 6)), np.zeros((ns, nq)), np.zeros((ns, nv)),
                   np.zeros((ns, nv)), np.zeros((ns, nv)), np.zeros((ns, nb, 6)),
                   np.zeros((ns, 6)), np.zeros(ns), np.zeros(ns), np.zeros(ns))


@numba.njit(cache=True)
def _sample(system, anchor, value, index, samples, records):
    """Write the state ``value`` (n,) (chart of ``anchor``) as sample ``index`` and record the
    dynamics' outputs and invariants there."""
    nq, zs = system.nq, controller_start(system)
    pose = chart_pose(anchor, value[0:6])
    samples.pose[index] = pose
    samples.y[index] = value
    samples.y[index, 0:6] = 0.0
    twist = value[6:12]
    q_eff, dq_eff, base_acc, ddq, tau, body_wrench, _, _ = evaluate(
        system, samples.times[index], pose, twist, value[Q_START:Q_START + nq],
        value[Q_START + nq:zs], value[zs:], np.empty(system.nc), True, False)
    records.base_acceleration[index] = base_acc      # (views into the workspace: copied now)
    records.q[index] = q_eff
    records.dq[index] = dq_eff
    records.ddq[index] = ddq
    records.joint_torque[index] = tau
    records.body_wrench[index] = body_wrench
    momentum, kinetic, potential, elastic = energies(system, pose, twist, q_eff, dq_eff)
    records.spatial_momentum[index] = momentum
    records.kinetic_energy[index] = kinetic
    records.potential_energy[index] = potential
    records.elastic_energy[index] = elastic


@numba.njit(cache=True)
def _first_nonfinite(x):
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return i
    return -1


@numba.njit(cache=True, inline="always")     # inlined: its literal status codes would each
def _diverge(carry, status, detail, value):   # compile a specialization
    carry.counters[C_STATUS] = status
    carry.counters[C_DETAIL] = detail
    carry.scalars[S_VALUE] = value


@numba.njit(cache=True)
def _min_step(settings, t):
    return max(settings.min_step, 10.0 * abs(np.nextafter(t, math.inf) - t))


@numba.njit(cache=True, inline="always")
def _initial_step(system, settings, t, anchor, y, f, counters):
    """Hairer's starting step size (Hairer-Norsett-Wanner I, II.4), as SciPy computes it."""
    n = y.shape[0]
    scale = np.empty(n)
    for i in range(n):
        scale[i] = settings.atol[i] + settings.rtol * abs(y[i])
    d0 = explicit.rms_norm(y, scale)
    d1 = explicit.rms_norm(f, scale)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, settings.t_end - t)
    f1 = np.empty(n)
    derivative(system, t + h0, anchor, y + h0 * f, f1)
    counters[C_NFEV] += 1
    d2 = explicit.rms_norm(f1 - f, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (settings.order + 1))
    return min(100.0 * h0, h1, settings.t_end - t, settings.max_step)


@numba.njit(cache=True, inline="always")
def _start(system, settings, carry, samples, records, implicit):
    """Impose the laws on the initial state, evaluate f, set the energy limit and the first
    step, compute Radau's first Jacobian (``implicit``), write the samples at the start time."""
    t, nq, zs = carry.scalars[S_TIME], system.nq, controller_start(system)
    y = carry.y
    q, dq, _, _ = joint_inputs(system, t, chart_pose(carry.anchor, y[0:6]), y[6:12],
                               y[Q_START:Q_START + nq], y[Q_START + nq:zs], y[zs:],
                               np.empty(system.nc))
    y[Q_START:Q_START + nq] = q
    y[Q_START + nq:zs] = dq
    _, kinetic, potential, elastic = energies(system, carry.anchor, y[6:12], q, dq)
    carry.scalars[S_MAX_ENERGY] = settings.max_energy
    if math.isnan(settings.max_energy):
        carry.scalars[S_MAX_ENERGY] = 1e6 * (abs(kinetic + potential + elastic) + 1.0)
    derivative(system, t, carry.anchor, y, carry.f)
    carry.counters[C_NFEV] += 1
    carry.counters[C_STARTED] = 1
    if not np.all(np.isfinite(carry.f)):
        _diverge(carry, STATUS_NONFINITE, _first_nonfinite(carry.f), math.nan)
        return
    if settings.dt > 0.0:
        carry.scalars[S_STEP] = settings.dt
    else:
        carry.scalars[S_STEP] = _initial_step(system, settings, t, carry.anchor, y,
                                              carry.f, carry.counters)
    if implicit:
        radau.jacobian(system, t, carry.anchor, y, carry.f, settings.rtol,
                       settings.atol, carry.jac, carry.counters)
    i = carry.counters[C_SAMPLE]
    while i < samples.times.shape[0] and samples.times[i] <= t:
        _sample(system, carry.anchor, y, i, samples, records)
        i += 1
        carry.counters[C_SAMPLE] = i


@numba.njit(cache=True, inline="always")
def _explicit_step(system, settings, tab, carry, K, y_new):
    """One accepted explicit step from carry's (t, y); returns its size h, or 0 on failure."""
    t = carry.scalars[S_TIME]
    fixed = not settings.adaptive
    h = min(carry.scalars[S_STEP], settings.max_step)
    rejected, nonfinite = False, False
    while True:
        if not fixed and h < _min_step(settings, t):
            if nonfinite:
                _diverge(carry, STATUS_NONFINITE, _first_nonfinite(y_new), h)
            else:
                _diverge(carry, STATUS_STEP_SIZE, -1, h)
            return 0.0
        h = min(h, settings.t_end - t)
        carry.counters[C_NFEV] += explicit.erk_attempt(system, tab, t, carry.anchor,
                                                       carry.y, carry.f, h, K, y_new)
        if fixed:
            carry.scalars[S_STEP] = settings.dt
            return h
        error = explicit.error_norm(settings.method, tab, K, h, carry.y, y_new, settings.rtol,
                                    settings.atol)
        if error < 1.0:
            factor = MAX_FACTOR if error == 0.0 else min(
                MAX_FACTOR, SAFETY * error ** tab.error_exponent)
            carry.scalars[S_STEP] = h * (min(1.0, factor) if rejected else factor)
            return h
        carry.counters[C_REJECTED] += 1
        rejected = True
        nonfinite = not math.isfinite(error)
        # a non-finite trial (the state blew up inside the step) is retried 5 times shorter
        h *= MIN_FACTOR if nonfinite else max(MIN_FACTOR, SAFETY * error ** tab.error_exponent)


@numba.njit(cache=True, inline="always")
def _solve_stages(system, settings, carry, work, h, Z, scale, newton_tol):
    """Newton on the collocation system at step h, refreshing the Jacobian once if needed.

    Returns (converged, iterations, rate)."""
    counters = carry.counters
    radau.starting_guess(carry.sol, counters[C_HAVE_SOL] == 1, h, carry.scalars[S_STEP_PREV], Z)
    while True:
        if work.valid[0] == 0:
            radau.factor_newton_matrices(carry.jac, system.nq, h, work, counters)
        converged, iterations, rate = radau.solve_collocation(
            system, carry.scalars[S_TIME], carry.anchor, carry.y, h, Z, scale,
            newton_tol, carry.jac, work, counters)
        if converged or counters[C_JAC_CURRENT] == radau.JAC_FULL:
            return converged, iterations, rate
        radau.jacobian(system, carry.scalars[S_TIME], carry.anchor, carry.y,
                       carry.f, settings.rtol, settings.atol, carry.jac, counters)
        work.valid[0] = 0
        radau.starting_guess(carry.sol, counters[C_HAVE_SOL] == 1, h,
                             carry.scalars[S_STEP_PREV], Z)


@numba.njit(cache=True)
def _radau_step(system, settings, carry, work, Z, y_new):
    """One accepted Radau step from carry's (t, y) (Radau IIA, as in SciPy's ``Radau``);
    returns (h, refresh), h = 0 on failure, ``refresh`` the part of the Jacobian to recompute
    at the step's end (``radau.JAC_STALE``: none). ``Z`` (3, n) gets the stages.

    The Jacobian is refreshed when Newton took more than 2 iterations at a rate above 1e-3
    (SciPy's criterion): its velocity columns first; the whole of it if the step that used
    freshly refreshed velocity columns still converged slowly, or if Newton fails to converge
    with a Jacobian not wholly computed at the step's start (:func:`_solve_stages`).

    Called, not inlined: Numba inlines before it prunes the branches of the other method
    families, so an inlined step would be inlined, typed and then discarded in the explicit
    loop (docs/design.md, compilation time)."""
    t, y, counters = carry.scalars[S_TIME], carry.y, carry.counters
    n = y.shape[0]
    rtol, atol = settings.rtol, settings.atol
    newton_tol = radau.newton_tolerance(rtol)
    h_abs = carry.scalars[S_STEP]
    h_abs_old, error_old = carry.scalars[S_STEP_OLD], carry.scalars[S_ERROR_OLD]
    if h_abs > settings.max_step:
        h_abs, h_abs_old, error_old = settings.max_step, math.nan, math.nan
        work.valid[0] = 0
    scale = np.empty(n)
    for r in range(n):
        scale[r] = atol[r] + rtol * abs(y[r])
    rejected = False
    while True:
        if settings.adaptive and h_abs < _min_step(settings, t):
            _diverge(carry, STATUS_STEP_SIZE, -1, h_abs)
            return 0.0, False
        h = min(h_abs, settings.t_end - t)
        if h != h_abs:
            work.valid[0] = 0
        h_abs = h
        converged, iterations, rate = _solve_stages(system, settings, carry, work, h,
                                                    Z, scale, newton_tol)
        if not converged:
            if not settings.adaptive:
                _diverge(carry, STATUS_NEWTON, -1, h)
                return 0.0, False
            counters[C_REJECTED] += 1
            h_abs *= 0.5
            work.valid[0] = 0
            continue
        for r in range(n):
            y_new[r] = y[r] + Z[2, r]
        if not settings.adaptive:
            carry.scalars[S_STEP] = settings.dt
            return h, False
        error = radau.error_estimate(system, t, carry.anchor, y, carry.f, Z, h,
                                     y_new, rtol, atol, rejected, carry.jac, work, counters)
        safety = SAFETY * (2 * radau.NEWTON_MAXITER + 1) / (2 * radau.NEWTON_MAXITER + iterations)
        if not error <= 1.0:
            factor = radau.predict_factor(h_abs, h_abs_old, error, error_old)
            h_abs *= max(MIN_FACTOR, safety * factor) if math.isfinite(error) else MIN_FACTOR
            work.valid[0] = 0
            rejected = True
            counters[C_REJECTED] += 1
            continue
        refresh = radau.JAC_STALE
        if iterations > 2 and rate > 1e-3:
            refresh = (radau.JAC_FULL if counters[C_JAC_CURRENT] == radau.JAC_VELOCITIES
                       else radau.JAC_VELOCITIES)
        factor = min(MAX_FACTOR, safety * radau.predict_factor(h_abs, h_abs_old, error,
                                                                 error_old))
        if refresh == radau.JAC_STALE and factor < 1.2:
            factor = 1.0
        else:
            work.valid[0] = 0
        carry.scalars[S_STEP_OLD] = carry.scalars[S_STEP]
        carry.scalars[S_ERROR_OLD] = error
        carry.scalars[S_STEP] = h_abs * factor
        return h, refresh


@numba.njit(cache=True)
def _orthonormalize(g):
    """One Newton step of the polar decomposition on the rotation of g: R <- R (3 I - R^T R) / 2."""
    R = g[:3, :3].copy()
    E = R.T @ R
    for r in range(3):
        for col in range(3):
            acc = 0.0
            for k in range(3):
                acc += R[r, k] * ((3.0 if k == col else 0.0) - E[k, col])
            g[r, col] = 0.5 * acc


@numba.njit(cache=True, inline="always")
def _check_state(system, settings, carry, leapfrog):
    """Divergence checks on the accepted state: strain and energy limits (position Verlet,
    ``leapfrog``: the energy every :data:`VERLET_ENERGY_EVERY` steps and at the end)."""
    y = carry.y
    nq = system.nq
    for k in range(system.nv):
        if abs(y[Q_START + k]) * settings.strain_length[k] > settings.max_strain:
            _diverge(carry, STATUS_STRAIN, Q_START + k, y[Q_START + k])
            return
    limit = carry.scalars[S_MAX_ENERGY]
    if leapfrog and (carry.counters[C_STEPS] % VERLET_ENERGY_EVERY != 0
                     and carry.scalars[S_TIME] < settings.t_end):
        return
    if math.isfinite(limit):
        _, kinetic, potential, elastic = energies(system, carry.anchor, y[6:12],
                                                  y[Q_START:Q_START + nq],
                                                  y[Q_START + nq:controller_start(system)])
        energy = kinetic + potential + elastic
        if not abs(energy) <= limit:
            _diverge(carry, STATUS_ENERGY, -1, energy)


@numba.njit(cache=True, inline="always")
def _write_samples(system, settings, tab, carry, t, h, t_new, K, Z, y_new, dense,
                   value, samples, records, implicit, leapfrog):
    """Write the samples in (t, t_new] from the step's dense output (Radau, ``implicit``: also
    keep its collocation polynomial for the next step's Newton guess; position Verlet,
    ``leapfrog``: its interpolant from the step's ends)."""
    if implicit:
        radau.dense_coefficients(Z, carry.sol)
    i = carry.counters[C_SAMPLE]
    if i >= samples.times.shape[0] or samples.times[i] > t_new:
        return
    if implicit:         # (positive tests on the literals: Numba prunes the dead branches)
        pass
    elif leapfrog:
        pass
    else:
        carry.counters[C_NFEV] += explicit.prepare_dense(
            system, settings.method, tab, t, carry.anchor, carry.y, y_new, h, K, dense)
    while i < samples.times.shape[0] and samples.times[i] <= t_new:
        x = (samples.times[i] - t) / h
        if samples.times[i] == t_new:
            value[:] = y_new
        elif leapfrog:
            verlet.dense_value(system.nq, carry.y, y_new, h, x, value)
        elif implicit:
            radau.dense_value(carry.sol, carry.y, x, value)
        else:
            explicit.dense_value(settings.method, dense, carry.y, x, value)
        _sample(system, carry.anchor, value, i, samples, records)
        i += 1
        carry.counters[C_SAMPLE] = i


def advance(system, settings, tab, carry, work, samples, records, max_steps):
    """Take up to ``max_steps`` steps towards ``settings.t_end``, writing (and recording) the
    samples passed. Starts the run first if ``carry`` is fresh.

    Calls the compiled loop of the run's method family, :func:`advance_radau`,
    :func:`advance_verlet` or :func:`advance_explicit`: each compiles the steps of its own
    family only (literal flags of the inlined loop :func:`_advance` prune the others'
    branches), so an explicit run does not compile the Radau iteration, its Jacobian and its
    complex LU, nor a Radau or Verlet run the explicit stages.

    ``carry.counters[C_STATUS]`` tells why it returned: still running (max_steps reached),
    finished, or a ``STATUS_*`` divergence code with ``C_DETAIL``/``S_VALUE`` naming it.

    ``carry.counters[C_SAMPLE]`` counts the samples written so far, updated after each one, so
    that when a Python load or law raises inside a step, the samples written before it are
    known. The rest of the carry is then half-updated: the caller restores the copy it took
    before the call (:func:`softloco.integrate.runner._integrate`).
    """
    loop = {METHOD_RADAU: advance_radau, METHOD_VERLET: advance_verlet}.get(settings.method,
                                                                           advance_explicit)
    loop(system, settings, tab, carry, work, samples, records, max_steps)


@numba.njit(cache=True)
def advance_explicit(system, settings, tab, carry, work, samples, records, max_steps):
    """:func:`advance` of RK4, DOPRI5 and DOP853 runs."""
    _advance(system, settings, tab, carry, work, samples, records, max_steps, False, False)


@numba.njit(cache=True)
def advance_radau(system, settings, tab, carry, work, samples, records, max_steps):
    """:func:`advance` of Radau IIA runs."""
    _advance(system, settings, tab, carry, work, samples, records, max_steps, True, False)


@numba.njit(cache=True)
def advance_verlet(system, settings, tab, carry, work, samples, records, max_steps):
    """:func:`advance` of position-Verlet runs (:mod:`softloco.integrate.verlet`)."""
    _advance(system, settings, tab, carry, work, samples, records, max_steps, False, True)


@numba.njit(cache=True, inline="always")
def _advance(system, settings, tab, carry, work, samples, records, max_steps, implicit,
             leapfrog):
    """The step loop of :func:`advance`; ``implicit`` (a literal: True for Radau) and
    ``leapfrog`` (a literal: True for position Verlet) select the method family at compile
    time."""
    if carry.counters[C_STARTED] == 0:
        _start(system, settings, carry, samples, records, implicit)
    n = carry.y.shape[0]
    K = np.empty((tab.b.shape[0] + 4, n))
    dense = np.empty((7, n))
    Z = np.empty((3, n))
    y_new = np.empty(n)
    value = np.empty(n)
    for _ in range(max_steps):
        t = carry.scalars[S_TIME]
        if t >= settings.t_end or carry.counters[C_STATUS] != STATUS_RUNNING:
            break
        if leapfrog:
            h = min(carry.scalars[S_STEP], settings.t_end - t)
            carry.counters[C_NFEV] += verlet.step(system, t, carry.anchor, carry.y, carry.f, h,
                                                  K[0], y_new)
            refresh = radau.JAC_STALE
        elif implicit:
            h, refresh = _radau_step(system, settings, carry, work, Z, y_new)
        else:
            h = _explicit_step(system, settings, tab, carry, K, y_new)
            refresh = radau.JAC_STALE
        if h == 0.0:
            break
        bad = _first_nonfinite(y_new)
        if bad >= 0:
            _diverge(carry, STATUS_NONFINITE, bad, y_new[bad])
            break
        # the last step ends exactly at t_end (fixed steps: up to the round-off of t + k dt)
        t_new = settings.t_end if settings.t_end - (t + h) <= 1e-7 * h else t + h
        _write_samples(system, settings, tab, carry, t, h, t_new, K, Z, y_new, dense,
                       value, samples, records, implicit, leapfrog)
        # the new point becomes the origin of the next chart
        new_anchor = chart_pose(carry.anchor, y_new[0:6])
        _orthonormalize(new_anchor)
        y_new[0:6] = 0.0
        if leapfrog:        # no evaluation at the step's end: f is the midpoint's
            carry.f[:] = K[0]
        elif implicit:
            derivative(system, t_new, new_anchor, y_new, value)
            carry.counters[C_NFEV] += 1
            carry.f[:] = value
            carry.counters[C_HAVE_SOL] = 1
            carry.scalars[S_STEP_PREV] = h
            carry.counters[C_JAC_CURRENT] = radau.JAC_STALE
        else:
            carry.f[:] = K[tab.b.shape[0]]
            carry.f[0:6] = y_new[6:12]   # d theta/dt = eta_0 at theta = 0
        carry.anchor[:, :] = new_anchor
        carry.y[:] = y_new
        carry.scalars[S_TIME] = t_new
        carry.counters[C_STEPS] += 1
        _check_state(system, settings, carry, leapfrog)
        if implicit and refresh != radau.JAC_STALE and \
                carry.counters[C_STATUS] == STATUS_RUNNING:
            radau.jacobian(system, t_new, carry.anchor, carry.y, carry.f, settings.rtol,
                           settings.atol, carry.jac, carry.counters,
                           refresh == radau.JAC_VELOCITIES)
        if t_new >= settings.t_end and carry.counters[C_STATUS] == STATUS_RUNNING:
            carry.counters[C_STATUS] = STATUS_FINISHED
