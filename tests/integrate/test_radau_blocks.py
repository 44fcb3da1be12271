"""Radau's Newton matrices factored by blocks solve what a dense solve of ``gamma I - J`` does."""

import numpy as np
import pytest

from softloco.integrate.carry import new_workspace
from softloco.integrate.radau import factor_newton_matrices, newton_solve
from softloco.integrate.system import Q_START
from softloco.integrate.tableaus import RADAU_MU_COMPLEX, RADAU_MU_REAL
from softloco.spatial.lie import ad


def structured_jacobian(rng, nq, nz, imposed):
    """A Jacobian (n, n) with the kinematic rows the Radau Jacobian writes (theta_dot =
    -ad(eta) theta / 2 + eta at theta = 0, q_dot = dq on free coordinates, nothing on imposed
    ones) and random dynamic rows (imposed columns zero)."""
    n = Q_START + 2 * nq + nz
    jac = np.zeros((n, n))
    eta = rng.normal(size=6)
    jac[0:6, 0:6] = -0.5 * ad(eta)
    jac[0:6, 6:12] = np.eye(6)
    dynamic = np.r_[6:12, Q_START + nq:n]
    jac[dynamic, :] = rng.normal(scale=30.0, size=(dynamic.size, n))
    for k in range(nq):
        if imposed[k]:
            jac[:, Q_START + k] = jac[:, Q_START + nq + k] = 0.0
        else:
            jac[Q_START + k, Q_START + nq + k] = 1.0
    return jac


@pytest.mark.parametrize("nq, nz, n_imposed", [(0, 0, 0), (1, 0, 0), (7, 0, 2), (12, 3, 1)])
def test_block_factors_solve_the_dense_newton_systems(nq, nz, n_imposed):
    rng = np.random.default_rng(nq + 10 * nz)
    imposed = np.zeros(nq, dtype=bool)
    imposed[rng.permutation(nq)[:n_imposed]] = True
    jac = structured_jacobian(rng, nq, nz, imposed)
    n = jac.shape[0]
    h = 2.3e-3
    work = new_workspace(n, nq, True)
    counters = np.zeros(11, dtype=np.int64)
    assert factor_newton_matrices(jac, nq, h, work, counters)
    for gamma, lu, pivots, block, dtype in (
            (RADAU_MU_REAL / h, work.lu_real, work.pivots_real, work.block_real, float),
            (RADAU_MU_COMPLEX / h, work.lu_complex, work.pivots_complex, work.block_complex,
             complex)):
        b = rng.normal(size=n).astype(dtype)
        if dtype is complex:
            b += 1j * rng.normal(size=n)
        expected = np.linalg.solve(gamma * np.eye(n) - jac, b)
        x = b.copy()
        newton_solve(jac, nq, gamma, lu, pivots, block, x)
        assert np.abs(x - expected).max() < 1e-13 * np.abs(expected).max()
