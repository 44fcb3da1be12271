"""Input checks shared by the model builder, the state and the algorithms.

Each check returns the value as a float64 array and raises an error that names the field.
"""

import math
import numbers

import numpy as np

from softloco.errors import StateError, field_error

#: largest block of memory (bytes) a request may make softloco allocate (samples of a run, a
#: dataset of a result file); larger requests are refused before allocating
MEMORY_LIMIT = 4 * 2**30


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


def as_number(value, field, error=StateError, minimum=None, inclusive=False, allow_inf=False):
    """Return ``value`` as a float or raise ``error`` naming ``field``.

    The number must be a real number (not a bool, not a string), finite (``+inf`` too if
    ``allow_inf``) and, given a ``minimum``, above it (at least it if ``inclusive``).
    """
    real = isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)
    number = float(value) if real else math.nan
    finite = math.isfinite(number) or (allow_inf and number == math.inf)
    if minimum is None:
        if not finite:
            raise field_error(error, field, value, "must be a finite number")
        return number
    if not finite or number < minimum or (number == minimum and not inclusive):
        relation = ">=" if inclusive else ">"
        raise field_error(error, field, value, f"must be a finite number {relation} {minimum:g}")
    return number


def number_or_text(text):
    """``text`` (a string read from a command line or a CSV cell) as a float if it reads as
    one, else as it is, for a later check to name the field."""
    try:
        return float(text)
    except ValueError:
        return text


def as_flag(value, field, error=StateError):
    """Return ``value`` as a bool or raise ``error`` naming ``field`` unless it is True or False."""
    if not isinstance(value, bool | np.bool_):
        raise field_error(error, field, value, "must be True or False")
    return bool(value)


def as_unit_vector(value, field, error=StateError):
    """Return ``value`` (3,) normalised or raise ``error`` naming ``field`` (finite, non-zero)."""
    vector = as_float_array(value, (3,), field, error)
    norm = np.linalg.norm(vector)
    if norm == 0.0:
        raise field_error(error, field, value, "must be a non-zero vector")
    return vector / norm


def check_allocation(nbytes, field, value, error=StateError):
    """Raise ``error`` naming ``field`` if ``nbytes`` exceeds :data:`MEMORY_LIMIT`."""
    if nbytes > MEMORY_LIMIT:
        raise field_error(error, field, value,
                          f"would allocate {nbytes / 2**30:.3g} GiB, more than the limit "
                          f"softloco.validation.MEMORY_LIMIT = {MEMORY_LIMIT / 2**30:.3g} GiB")
