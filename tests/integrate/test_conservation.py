"""Free-floating undamped systems: momentum and energy drift, rotation orthonormality."""

import numpy as np
import pytest

import softloco
from softloco.scenarios.floating_chain import floating_chain_model
from tests.integrate.systems import symmetric_top, top_state


def chain_state(model, seed=0):
    rng = np.random.default_rng(seed)
    return softloco.State(np.eye(4), rng.normal(0.0, 0.5, 6), rng.normal(0.0, 0.5, model.nq),
                          rng.normal(0.0, 2.0, model.nv))


def drifts(trajectory):
    """Max relative drift of the spatial momentum and of the kinetic energy over the run."""
    h, energy = trajectory.spatial_momentum, trajectory.kinetic_energy
    return (np.abs(h - h[0]).max() / np.abs(h[0]).max(),
            np.abs(energy - energy[0]).max() / energy[0])


@pytest.mark.parametrize("method", ["dop853", "dopri5", "radau"])
def test_drift_bounded_and_decreasing_with_tolerance(method):
    """9 free rigid links over 20 s (tens of joint oscillation periods): without gravity, load or
    damping, momentum and energy are invariants; their drift shrinks as the tolerance does."""
    model = floating_chain_model()
    state = chain_state(model)
    results = [drifts(softloco.simulate(model, state, 20.0, method=method, rtol=rtol,
                                        atol=rtol * 1e-2, samples=401))
               for rtol in (1e-5, 1e-7, 1e-9)]
    momentum, energy = np.array(results).T
    assert np.all(np.diff(momentum) < 0) and np.all(np.diff(energy) < 0), results
    # bounded: at the tightest tolerance the invariants hold to better than 1e-6 relative
    assert momentum[-1] < 1e-6 and energy[-1] < 1e-6, results


def test_rotation_stays_orthonormal_over_a_long_run():
    """A fast-spinning top over 2e4 RK4 steps: R^T R = I to 1e-12 at every sample (the chart is
    re-anchored and re-orthonormalised every step)."""
    trajectory = softloco.simulate(symmetric_top(), top_state(), 20.0, method="rk4", dt=1e-3,
                                   samples=2001)
    R = trajectory.base_pose[:, :3, :3]
    defect = np.abs(np.einsum("nji,njk->nik", R, R) - np.eye(3)).max()
    assert defect < 1e-12, defect
    assert np.allclose(np.linalg.det(R), 1.0, atol=1e-12)
    assert np.all(trajectory.base_pose[:, 3] == (0.0, 0.0, 0.0, 1.0))
