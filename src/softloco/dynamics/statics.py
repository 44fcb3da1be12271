"""Statics and linearization of a tree whose reference body is held fixed.

The holding torque ``tau_hold(q, dq)`` is the actuation each joint needs so that the tree stays
at rest in configuration q (inverse dynamics with zero accelerations, the base clamped):
passive joints are in equilibrium where it vanishes. Its derivatives give the tangent
stiffness and damping; with the joint-space mass matrix they give the natural frequencies.
"""

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from softloco.dynamics.external import sum_loads
from softloco.dynamics.kernels import mixed_dynamics_kernel
from softloco.dynamics.kinematics import body_motion
from softloco.dynamics.mixed import NO_INERTIA, NO_MODAL_INERTIA, NO_WRENCH
from softloco.dynamics.workspace import Workspace, shared_workspace
from softloco.errors import SingularInertiaError, SoftlocoError, StateError, field_error
from softloco.model.data import model_data
from softloco.state import State
from softloco.validation import as_float_array, as_rigid_transform


def _load_wrench(model, t, base_pose, q, dq, loads):
    """Sum of the loads' external wrenches (nb, 6), added inertias, generalized forces (nv,)
    and added modal inertias (empty arrays and zeros without any)."""
    if not loads:
        return NO_WRENCH, NO_INERTIA, np.zeros(model.nv), NO_MODAL_INERTIA
    workspace = shared_workspace(model)
    with workspace.lock:
        poses, twists, _ = body_motion(model.data, workspace.data, base_pose, np.zeros(6), q, dq)
    wrench, added, force, modal = sum_loads(loads, t, model, poses, twists, q, dq)
    return (NO_WRENCH if wrench is None else wrench, NO_INERTIA if added is None else added,
            force, NO_MODAL_INERTIA if modal is None else modal)


def holding_torque(model, q, dq=None, base_pose=None, loads=(), load_factor=1.0,
                   joint_acceleration=None):
    """Actuation torques (nv,) that hold the tree in ``q`` (moving at ``dq``, accelerating at
    ``joint_acceleration``) with the base clamped at ``base_pose``, under gravity and ``loads``
    scaled by ``load_factor``."""
    nv = model.nv
    q = as_float_array(q, (nv,), "q", copy=False)
    dq = np.zeros(nv) if dq is None else as_float_array(dq, (nv,), "dq", copy=False)
    ddq = np.zeros(nv) if joint_acceleration is None else joint_acceleration
    base_pose = np.eye(4) if base_pose is None else base_pose
    wrench, added, force, modal = _load_wrench(model, 0.0, base_pose, q, dq, loads)
    data = model.data if load_factor == 1.0 else model_data(model, load_factor * model.gravity)
    workspace = shared_workspace(model)       # called many times per linearization: no new one
    with workspace.lock:
        mixed_dynamics_kernel(
            data, workspace.data, base_pose, np.zeros(6), q, dq, model.joint_coordinates, ddq,
            load_factor * force, True, np.zeros(6), load_factor * wrench, added, modal, False,
        )
        # the loads' generalized forces act on the coordinates too: the actuation holds the rest
        return workspace.result.joint_torque - load_factor * force


@dataclass(frozen=True)
class StaticsResult:
    """Equilibrium found by :func:`solve_statics`.

    Attributes
    ----------
    q : (nv,) array                   equilibrium joint coordinates.
    state : State                     the equilibrium as a state at rest (base at its pose).
    joint_torque : (nv,) array        actuation holding the imposed joints (zero where free).
    residual : float                  max |torque imbalance| at the free joints, N m (or N).
    iterations : int                  Newton iterations over all load increments.
    """

    q: np.ndarray
    state: State
    joint_torque: np.ndarray
    residual: float
    iterations: int


def solve_statics(model, loads=(), base_pose=None, q0=None, imposed=None, increments=1,
                  tolerance=1e-10, max_iterations=50):
    """Static equilibrium of the free joints, the base clamped at ``base_pose``.

    Newton's method on the free joint coordinates with a finite-difference Jacobian and a
    backtracking line search; gravity and ``loads`` are applied in ``increments`` equal steps
    (load continuation) for large deflections.

    Parameters
    ----------
    loads : sequence of loads (objects with ``wrenches``), applied with gravity.
    q0 : (nv,) array, optional         start (and the value of imposed joints); zeros by default.
    imposed : (nv,) bool array, optional  joints held at ``q0`` (their torque is computed).
    increments : int                   load steps.
    tolerance : float                  on the max torque imbalance, relative to the largest
                                       holding torque of the loads (at least 1e-12 absolute).
    Raises
    ------
    SoftlocoError
        If Newton fails; ``error.partial`` holds the last :class:`StaticsResult`.
    """
    nv = model.nv
    base_pose = np.eye(4) if base_pose is None else as_rigid_transform(base_pose, "base_pose")
    q = np.zeros(nv) if q0 is None else as_float_array(q0, (nv,), "q0")
    free = np.ones(nv, dtype=bool) if imposed is None else ~np.asarray(imposed, dtype=bool)
    if free.shape != (nv,):
        raise field_error(StateError, "imposed", imposed, f"must have shape ({nv},)")
    if not isinstance(increments, int) or increments < 1:
        raise field_error(StateError, "increments", increments, "must be an integer >= 1")
    scale = max(np.abs(holding_torque(model, q, base_pose=base_pose, loads=loads)).max(), 1e-12)
    iterations, residual = 0, np.inf

    def imbalance(q_free, factor):
        trial = q.copy()
        trial[free] = q_free
        return holding_torque(model, trial, base_pose=base_pose, loads=loads,
                              load_factor=factor)[free]

    for step in range(1, increments + 1):
        factor = step / increments
        x = q[free].copy()
        r = imbalance(x, factor)
        for _ in range(max_iterations):
            residual = np.abs(r).max() if r.size else 0.0
            if residual <= tolerance * scale:
                break
            jacobian = _jacobian(lambda y, f=factor: imbalance(y, f), x, r)
            dx = np.linalg.solve(jacobian, -r)
            alpha = 1.0
            while alpha > 1e-4:
                candidate = imbalance(x + alpha * dx, factor)
                if np.abs(candidate).max() < residual:
                    break
                alpha *= 0.5
            x, r = x + alpha * dx, candidate
            iterations += 1
        q[free] = x
        residual = np.abs(r).max() if r.size else 0.0
        if residual > tolerance * scale:
            result = _result(model, q, base_pose, loads, free, residual, iterations)
            error = SoftlocoError(
                f"statics did not converge at load factor {factor:.3g} (increment {step} of "
                f"{increments}): torque imbalance {residual:.3g} after {max_iterations} "
                "iterations; try more increments")
            error.partial = result
            raise error
    return _result(model, q, base_pose, loads, free, residual, iterations)


def _jacobian(function, x, f0, relative_step=1e-7):
    """Forward-difference Jacobian of ``function`` at ``x`` (n,), with f0 = function(x)."""
    jacobian = np.empty((f0.size, x.size))
    for k in range(x.size):
        step = relative_step * max(1.0, abs(x[k]))
        shifted = x.copy()
        shifted[k] += step
        jacobian[:, k] = (function(shifted) - f0) / step
    return jacobian


def _result(model, q, base_pose, loads, free, residual, iterations):
    tau = holding_torque(model, q, base_pose=base_pose, loads=loads)
    tau[free] = 0.0
    state = State(base_pose, np.zeros(6), q.copy(), np.zeros(model.nv))
    return StaticsResult(q.copy(), state, tau, float(residual), iterations)


@dataclass(frozen=True)
class Linearization:
    """Linearized joint-space dynamics ``M ddq + C dq + K q = 0`` about a rest configuration.

    Attributes (all (nv, nv)): ``mass``, ``damping`` (passive damping and velocity-dependent
    loads), ``stiffness`` (elastic plus geometric stiffness of gravity and loads).
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray


def linearize(model, q=None, base_pose=None, loads=(), base="fixed", step=1e-6):
    """Linearize about configuration ``q`` at rest (central differences of the holding torque).

    ``base='fixed'`` clamps the reference body; ``base='free'`` condenses it out (a free-floating
    system with zero momentum: the mass matrix is the Schur complement of the base block).
    Models with floating-frame bodies are linearized from their forward dynamics, which is exact
    about an equilibrium (where the accelerations vanish).
    """
    nv = model.nv
    q = np.zeros(nv) if q is None else as_float_array(q, (nv,), "q")
    base_pose = np.eye(4) if base_pose is None else as_rigid_transform(base_pose, "base_pose")
    if base not in ("fixed", "free"):
        raise field_error(StateError, "base", base, "must be 'fixed' or 'free'")
    if model.modal_bodies:
        return _modal_linearization(model, q, base_pose, loads, base, step)
    mass = _mass_matrix(model, q, base_pose, base)
    stiffness, damping = np.empty((nv, nv)), np.empty((nv, nv))
    for k in range(nv):
        e = np.zeros(nv)
        e[k] = step
        stiffness[:, k] = (holding_torque(model, q + e, base_pose=base_pose, loads=loads)
                           - holding_torque(model, q - e, base_pose=base_pose, loads=loads)) / (2 * step)
        damping[:, k] = (holding_torque(model, q, e, base_pose=base_pose, loads=loads)
                         - holding_torque(model, q, -e, base_pose=base_pose, loads=loads)) / (2 * step)
    return Linearization(mass, damping, stiffness)


def _modal_linearization(model, q, base_pose, loads, base, step):
    """Linearization of a model with modal bodies from its forward dynamics, the base clamped
    (``base='fixed'``) or free: modal coordinates cannot be imposed, so instead of holding
    torques we use ``M ddq + b(q, dq) = tau``: ``M^-1`` has the columns ``ddq(tau = e_k) -
    ddq(0)``, and at an equilibrium ``K = -M d ddq/dq`` and ``C = -M d ddq/d dq``."""
    nv = model.nv
    wrench, added, force, modal = _load_wrench(model, 0.0, base_pose, q, np.zeros(nv), loads)
    free = np.zeros(nv, dtype=np.bool_)
    workspace = Workspace(model)

    def accelerations(q_, dq_, tau):
        try:
            mixed_dynamics_kernel(
                model.data, workspace.data, base_pose, np.zeros(6), q_, dq_, free, np.zeros(nv),
                tau + force, base == "fixed", np.zeros(6), wrench, added, modal, False,
            )
        except SingularInertiaError as error:
            raise error.for_model(model) from None
        return workspace.result.joint_acceleration.copy()

    zero = np.zeros(nv)
    bias = accelerations(q, zero, zero)
    mass = np.linalg.inv(np.column_stack([accelerations(q, zero, unit) - bias
                                          for unit in np.eye(nv)]))
    mass = 0.5 * (mass + mass.T)
    stiffness, damping = np.empty((nv, nv)), np.empty((nv, nv))
    for k in range(nv):
        e = np.zeros(nv)
        e[k] = step
        stiffness[:, k] = -mass @ (accelerations(q + e, zero, zero)
                                   - accelerations(q - e, zero, zero)) / (2 * step)
        damping[:, k] = -mass @ (accelerations(q, e, zero)
                                 - accelerations(q, -e, zero)) / (2 * step)
    return Linearization(mass, damping, stiffness)


def _mass_matrix(model, q, base_pose, base):
    """Joint-space mass matrix (nv, nv), the base clamped or condensed (zero velocities).

    Column k is the generalised force [base wrench; joint torques] of the unit acceleration k
    minus that of zero acceleration (which removes gravity and the passive springs).
    """
    nv = model.nv
    size = 6 + nv
    workspace = Workspace(model)

    def generalized_force(acceleration):
        mixed_dynamics_kernel(
            model.data, workspace.data, base_pose, np.zeros(6), q, np.zeros(nv),
            np.ones(nv, dtype=np.bool_), acceleration[6:], np.zeros(nv), True, acceleration[:6],
            NO_WRENCH, NO_INERTIA, NO_MODAL_INERTIA, False,
        )
        return np.concatenate((workspace.result.body_wrench[0], workspace.result.joint_torque))

    bias = generalized_force(np.zeros(size))
    full = np.column_stack([generalized_force(unit) - bias for unit in np.eye(size)])
    full = 0.5 * (full + full.T)
    if base == "fixed":
        return full[6:, 6:]
    return full[6:, 6:] - full[6:, :6] @ np.linalg.solve(full[:6, :6], full[:6, 6:])


def natural_frequencies(model, q=None, base_pose=None, loads=(), base="fixed", count=None):
    """Undamped natural frequencies (rad/s, ascending) and mode shapes (nv, n) about ``q``.

    With conservative loads the tangent stiffness is symmetric and the frequencies are real
    (``sqrt`` of the generalized eigenvalues, negative ones clipped to 0: divergence). A
    non-conservative load (a follower force) makes it non-symmetric: the eigenproblem is then
    solved as it is and the frequencies are returned as complex numbers, ``sqrt(lambda)``,
    sorted by real part; a non-zero imaginary part means flutter or divergence.
    """
    lin = linearize(model, q, base_pose, loads, base)
    K, M = lin.stiffness, lin.mass
    asymmetry = np.abs(K - K.T).max()
    if asymmetry <= 1e-8 * max(np.abs(K).max(), 1e-300):
        eigenvalues, modes = scipy.linalg.eigh(0.5 * (K + K.T), M)
        frequencies = np.sqrt(np.clip(eigenvalues, 0.0, None))
    else:
        eigenvalues, modes = scipy.linalg.eig(K, M)
        frequencies = np.sqrt(eigenvalues.astype(complex))
    order = np.argsort(frequencies.real, kind="stable")
    frequencies, modes = frequencies[order], modes[:, order]
    if count is not None:
        frequencies, modes = frequencies[:count], modes[:, :count]
    return frequencies, modes
