"""Cross-sections of a Cosserat beam as functions of the material abscissa X.

A section lies in the plane (n, a) of the cross-section frame (s, n, a), its centroid on the
beam's axis. Sizes are given as numbers, as callables ``X -> size`` (vectorised over X), or as
tabulated ``(X samples, sizes)`` interpolated linearly.
"""

from dataclasses import dataclass

import numpy as np

from softloco.errors import ModelError, field_error


def profile(value, field):
    """A function ``X (array, m) -> size (array, m)`` from a number, a callable or a table."""
    if callable(value):
        return value
    if isinstance(value, int | float | np.number) and not isinstance(value, bool):
        number = float(value)
        return lambda X: np.full(np.shape(X), number)
    try:
        if isinstance(value, str):
            raise TypeError
        samples, sizes = (np.asarray(part, dtype=float) for part in value)
    except (TypeError, ValueError):
        raise field_error(ModelError, field, value,
                          "must be a number, a callable X -> size or a table (X, sizes)") from None
    if samples.ndim != 1 or samples.shape != sizes.shape or samples.size < 2 or np.any(
            np.diff(samples) <= 0):
        raise field_error(ModelError, field, value,
                          "a table needs increasing X samples and as many sizes")
    return lambda X: np.interp(X, samples, sizes)


def check_sizes(sizes, X, field):
    """Raise unless all ``sizes`` (at abscissae X) are finite and > 0."""
    sizes = np.asarray(sizes, dtype=float)
    bad = ~np.isfinite(sizes) | (sizes <= 0.0)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise field_error(ModelError, field, float(sizes[k]),
                          f"must be finite and > 0 along the beam (at X = {float(X[k]):.6g} m)")
    return sizes


@dataclass(frozen=True)
class SectionProperties:
    """Geometric properties of the sections at abscissae X (arrays of the shape of X).

    area (m^2); second moments ``I_n = int a^2 dA`` (about n, bending K2 in the plane (s, a)) and
    ``I_a = int n^2 dA`` (about a, bending K3 in the plane (s, n)) in m^4; ``torsion`` the
    torsion constant J_t (m^4) so that the twist stiffness is G J_t; ``half_width`` (along n)
    and ``half_height`` (along a), m.
    """

    area: np.ndarray
    I_n: np.ndarray
    I_a: np.ndarray
    torsion: np.ndarray
    half_width: np.ndarray
    half_height: np.ndarray

    @property
    def polar(self):
        """Polar second moment I_n + I_a (m^4): the section's rotational inertia per density."""
        return self.I_n + self.I_a


class EllipticSection:
    """Elliptic section of half-width ``a(X)`` along n and half-height ``b(X)`` along a (m)."""

    def __init__(self, half_width, half_height):
        self.half_width = profile(half_width, "half_width")
        self.half_height = profile(half_height, "half_height")

    def properties(self, X):
        """:class:`SectionProperties` at abscissae ``X`` (array, m)."""
        X = np.asarray(X, dtype=float)
        a = check_sizes(self.half_width(X), X, "half_width")
        b = check_sizes(self.half_height(X), X, "half_height")
        return SectionProperties(
            area=np.pi * a * b,
            I_n=np.pi * a * b**3 / 4.0,
            I_a=np.pi * a**3 * b / 4.0,
            torsion=np.pi * a**3 * b**3 / (a**2 + b**2),
            half_width=a,
            half_height=b,
        )


class CircularSection(EllipticSection):
    """Circular section of radius ``r(X)`` (m)."""

    def __init__(self, radius):
        super().__init__(radius, radius)
