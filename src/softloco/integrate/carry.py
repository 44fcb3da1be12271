"""What an integration carries from step to step: the arrays a checkpoint saves.

Everything the compiled driver needs to continue a run is in a :class:`Carry` (checkpointed,
so that a resumed run takes exactly the steps the uninterrupted one takes) and a
:class:`Workspace` (recomputed on resume: LU factors, rebuilt from the saved Jacobian and step).
"""

from typing import NamedTuple

import numpy as np

# scalars (float64)
S_TIME = 0          # t, s
S_STEP = 1          # |h| to try next, s
S_STEP_OLD = 2      # Radau: |h| proposed at the previous step (NaN: none), s
S_ERROR_OLD = 3     # Radau: error norm of the previous step (NaN: none)
S_STEP_PREV = 4     # Radau: size of the last accepted step (for the Newton starting guess), s
S_VALUE = 5         # the offending value when a run diverged
S_MAX_ENERGY = 6    # energy limit in force, J (settings.max_energy, or set from E(0))
N_SCALARS = 7

# counters (int64)
C_STEPS = 0         # accepted steps
C_REJECTED = 1      # rejected step attempts
C_NFEV = 2          # right-hand-side evaluations (Jacobian columns included)
C_NJEV = 3          # Jacobian evaluations
C_NLU = 4           # LU decompositions (pairs: one real and one complex)
C_STATUS = 5        # STATUS_* code
C_DETAIL = 6        # index of the offending state component when a run diverged
C_SAMPLE = 7        # index of the next sample to write
C_JAC_CURRENT = 8   # Radau: radau.JAC_* (the Jacobian computed at the current state: whole, in part)
C_HAVE_SOL = 9      # Radau: a collocation polynomial of the last step exists
C_STARTED = 10      # the start (first evaluation, first step size, first samples) is done
N_COUNTERS = 11

STATUS_RUNNING = 0
STATUS_FINISHED = 1
STATUS_NONFINITE = 2
STATUS_STEP_SIZE = 3
STATUS_ENERGY = 4
STATUS_STRAIN = 5
STATUS_NEWTON = 6


class Carry(NamedTuple):
    """State of an integration between two steps (all arrays, updated in place).

    anchor : (4, 4)     base pose at the current time (the chart origin).
    y : (n,)            state vector in the chart (``theta = y[:6]`` is zero between steps).
    f : (n,)            dy/dt at (t, y); position Verlet: at the last step's midpoint (its
                        one evaluation; at (t, y) before the first step), from which the
                        next step predicts its midpoint velocities.
    scalars : (7,)      ``S_*`` entries.
    counters : (11,)    ``C_*`` entries, int64.
    jac : (n, n)        Radau: Jacobian of the right-hand side ((1, 1) for explicit methods).
    sol : (n, 3)        Radau: collocation polynomial of the last step, ``y(t + x h) - y(t) =
                        sol @ [x, x^2, x^3]``, x relative to the last step.
    """

    anchor: np.ndarray
    y: np.ndarray
    f: np.ndarray
    scalars: np.ndarray
    counters: np.ndarray
    jac: np.ndarray
    sol: np.ndarray


class Workspace(NamedTuple):
    """Radau's Newton matrices ``gamma I - J`` (``gamma = mu_real / h`` and ``mu_complex / h``)
    factored by blocks (:func:`softloco.integrate.radau.factor_newton_matrices`): the LU factors
    of the Schur complement on the m = n - 6 - nq velocity rows, and the inverse of the 6 x 6
    base-rotation block.

    lu_real, lu_complex : (m, m)            float64 / complex128 LU factors.
    pivots_real, pivots_complex : (m,)      int64 row swaps.
    block_real, block_complex : (6, 6)      ``(gamma I - J[:6, :6])^-1``.
    valid : (1,) int64  1 while the factors match the current Jacobian and step.
    """

    lu_real: np.ndarray
    pivots_real: np.ndarray
    lu_complex: np.ndarray
    pivots_complex: np.ndarray
    block_real: np.ndarray
    block_complex: np.ndarray
    valid: np.ndarray


def new_carry(n, implicit):
    """A zeroed :class:`Carry` for a state of size n (a Jacobian only if ``implicit``)."""
    m = n if implicit else 1
    scalars = np.zeros(N_SCALARS)
    scalars[S_STEP_OLD] = scalars[S_ERROR_OLD] = np.nan
    return Carry(np.eye(4), np.zeros(n), np.zeros(n), scalars,
                 np.zeros(N_COUNTERS, dtype=np.int64), np.zeros((m, m)), np.zeros((n, 3)))


def new_workspace(n, nq, implicit):
    """A :class:`Workspace` with no valid factors for a state of size n with nq joint
    coordinates (sized (1, 1) for explicit methods)."""
    m = n - 6 - nq if implicit else 1
    return Workspace(np.zeros((m, m)), np.zeros(m, dtype=np.int64),
                     np.zeros((m, m), dtype=np.complex128), np.zeros(m, dtype=np.int64),
                     np.zeros((6, 6)), np.zeros((6, 6), dtype=np.complex128),
                     np.zeros(1, dtype=np.int64))
