"""Input checks shared by the model builder, the state and the algorithms.

Each check returns the value as a float64 array and raises an error that names the field.
"""

import math

import numpy as np

from softloco.errors import StateError, field_error


def as_float_array(value, shape, field, error=StateError, copy=True):
    """Return ``value`` as a finite float64 array of ``shape`` or raise ``error`` naming ``field``.

    A float64 array of the right shape is returned as it is when ``copy`` is False (the hot path
    of the dynamics functions, which only read their inputs).
    """
    shape = tuple(shape)
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == shape:
        array = value.copy() if copy else value
    else:
        try:
            array = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise field_error(
                error, field, value, f"must be an array of numbers of shape {shape}"
            ) from None
        if array.shape != shape:
            raise field_error(error, field, value, f"must have shape {shape}, got {array.shape}")
    # the sum is finite whenever every entry is (barring overflow, which the full test clears)
    if not math.isfinite(array.sum()) and not np.all(np.isfinite(array)):
        raise field_error(error, field, value, "must contain finite numbers only")
    return array


def as_rigid_transform(value, field, error=StateError, tolerance=1e-9):
    """Return ``value`` as a (4, 4) rigid transformation or raise ``error`` naming ``field``.

    The rotation block must be orthonormal with determinant +1 to ``tolerance`` and the last row
    must be ``[0, 0, 0, 1]``.
    """
    g = as_float_array(value, (4, 4), field, error)
    rotation = g[:3, :3]
    orthonormality = np.abs(rotation.T @ rotation - np.eye(3)).max()
    if orthonormality > tolerance or np.linalg.det(rotation) < 0.0:
        raise field_error(
            error, field, value,
            f"is not a rigid transformation: |R^T R - I| = {orthonormality:.3g}, "
            f"det R = {np.linalg.det(rotation):.6g}",
        )
    if np.abs(g[3] - (0.0, 0.0, 0.0, 1.0)).max() > 0.0:
        raise field_error(error, field, value, "last row must be [0, 0, 0, 1]")
    return g
