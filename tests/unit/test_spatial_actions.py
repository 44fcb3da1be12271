"""Allocation-free forms of the SE(3) exponential and tangent (3x3 blocks) used by the
exponential-joint kernel, against the matrix forms of ``softloco.spatial.lie`` (themselves checked against
series and finite differences in test_spatial.py) and against finite differences of the
tangent along the joint's velocity, at angles from the series region to near 2 pi."""

import numpy as np
import pytest

from softloco.spatial.lie import (
    exp_se3,
    exp_se3_into,
    exp_se3_with_into,
    exponential_coefficients,
    tangent_se3,
    tangent_se3_columns_into,
    tangent_se3_dot,
    tangent_se3_inv,
    tangent_se3_inv_into,
    tangent_se3_rate_blocks_into,
)

ANGLES = [0.0, 1e-9, 1e-4, 0.05, 0.5, 1.0, 2.0, 3.0, 5.0]


def twist(rng, angle):
    xi = rng.normal(size=6)
    norm = np.linalg.norm(xi[3:])
    xi[3:] *= angle / norm
    return xi


@pytest.mark.parametrize("angle", ANGLES)
def test_block_forms_equal_the_matrices(angle):
    """The exponential joint's pose, its motion subspace T(xi) B (3x3 blocks, a full 6x6 basis
    and a 3-column one) and the rate term, from one set of coefficients."""
    rng = np.random.default_rng(int(angle * 1000) + 1)
    for _ in range(20):
        xi, xi_dot = twist(rng, angle), rng.normal(size=6)
        B = rng.normal(size=(6, 6))
        abc, a, b = exponential_coefficients(float(xi[3:] @ xi[3:]))
        g, columns, rate = np.empty((4, 4)), np.full((6, 6), np.nan), np.empty(6)
        exp_se3_into(xi, g)
        np.testing.assert_allclose(g, exp_se3(xi), rtol=0, atol=2e-15 * (1 + np.abs(xi).max()))
        exp_se3_with_into(xi, abc, g)
        np.testing.assert_allclose(g, exp_se3(xi), rtol=0, atol=2e-15 * (1 + np.abs(xi).max()))
        tangent_se3_columns_into(xi, a, B, 6, columns)
        np.testing.assert_allclose(columns, tangent_se3(xi) @ B, rtol=0,
                                   atol=1e-14 * np.abs(B).max() * (1 + angle) ** 2)
        partial = np.full((6, 6), np.nan)
        tangent_se3_columns_into(xi, a, B, 3, partial)
        np.testing.assert_array_equal(partial[:, :3], columns[:, :3])
        assert np.isnan(partial[:, 3:]).all()          # columns beyond d untouched
        tangent_se3_rate_blocks_into(xi, xi_dot, a, b, rate)
        reference = tangent_se3_dot(xi, xi_dot) @ xi_dot
        np.testing.assert_allclose(rate, reference, rtol=0,
                                   atol=1e-13 * np.abs(xi_dot).max() ** 2 * (1 + angle) ** 2)


@pytest.mark.parametrize("angle", [1e-3, 0.7, 2.5])
def test_rate_is_the_derivative_of_the_tangent_along_the_velocity(angle):
    """(d/dt T(xi + t xi_dot)) xi_dot by central differences (step 1e-5, error ~1e-10)."""
    rng = np.random.default_rng(7)
    xi, xi_dot = twist(rng, angle), rng.normal(size=6)
    h = 1e-5
    finite = (tangent_se3(xi + h * xi_dot) - tangent_se3(xi - h * xi_dot)) @ xi_dot / (2 * h)
    out = np.empty(6)
    _, a, b = exponential_coefficients(float(xi[3:] @ xi[3:]))
    tangent_se3_rate_blocks_into(xi, xi_dot, a, b, out)
    np.testing.assert_allclose(out, finite, atol=1e-8 * np.abs(finite).max())


@pytest.mark.parametrize("angle", ANGLES[:-1] + [6.0])
def test_inverse_tangent_on_a_vector_equals_the_matrix(angle):
    """The chart rate ``T(theta)^-1 eta`` of the integrators (|w| < 2 pi)."""
    rng = np.random.default_rng(int(angle * 1000) + 3)
    out = np.empty(6)
    for _ in range(20):
        xi, x = twist(rng, angle), rng.normal(size=6)
        tangent_se3_inv_into(xi, x, out, np.empty((2, 6)))
        reference = tangent_se3_inv(xi) @ x
        np.testing.assert_allclose(out, reference, rtol=0,
                                   atol=1e-14 * np.abs(reference).max() * (1 + angle) ** 4)
