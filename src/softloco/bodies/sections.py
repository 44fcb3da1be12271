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
        #: the constructor's arguments, as given (what a description of the section records)
        self.arguments = {"half_width": half_width, "half_height": half_height}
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
        self.arguments = {"radius": radius}


def _positive_size(value, field):
    number = float(value) if isinstance(value, int | float) and not isinstance(value, bool) else None
    if number is None or not np.isfinite(number) or number <= 0.0:
        raise field_error(ModelError, field, value, "must be a finite number > 0")
    return number


@dataclass(frozen=True)
class EllipticProfile:
    """The size ``peak sqrt(1 - (X / length)^2)`` (m) at abscissae X (m, clipped to
    [0, length]): the chord of an elliptic wing (eq. 36), a half-ellipse outline."""

    peak: float
    length: float

    def __post_init__(self):
        _positive_size(self.peak, "peak")
        _positive_size(self.length, "length")

    def __call__(self, X):
        u = np.clip(np.asarray(X, dtype=float) / self.length, 0.0, 1.0)
        return self.peak * np.sqrt(1.0 - u * u)


@dataclass(frozen=True)
class BluntProfile:
    """A blunt-nosed body outline (m) at abscissae X (m) along a body of ``length``.

    From ``nose_ratio * peak`` at X = 0 the size rises elliptically to ``peak`` at
    ``peak_at * length``: ``peak sqrt(1 - (1 - nose_ratio^2) (1 - X / (peak_at length))^2)``;
    then it runs linearly through the ``stations`` ``(at, ratio)``: ``ratio * peak`` at
    ``at * length`` (``at`` increasing in (peak_at, 1]), and holds the last size beyond them.
    """

    length: float
    peak: float
    peak_at: float
    nose_ratio: float
    stations: tuple

    def __post_init__(self):
        _positive_size(self.length, "length")
        _positive_size(self.peak, "peak")
        _positive_size(self.nose_ratio, "nose_ratio")
        if not 0.0 < _positive_size(self.peak_at, "peak_at") < 1.0:
            raise field_error(ModelError, "peak_at", self.peak_at, "must be in (0, 1)")
        try:
            stations = np.array(self.stations, dtype=float)
        except (TypeError, ValueError):
            stations = np.zeros((0, 0))
        at = stations[:, 0] if stations.ndim == 2 and stations.shape[1:] == (2,) else None
        if at is None or at.size == 0 or not np.all(np.isfinite(stations)) \
                or np.any(np.diff(np.concatenate(([self.peak_at], at))) <= 0) or at[-1] > 1.0:
            raise field_error(ModelError, "stations", self.stations,
                              "must be (at, ratio) pairs, at increasing in (peak_at, 1]")
        object.__setattr__(self, "stations", tuple(map(tuple, stations.tolist())))

    def __call__(self, X):
        X = np.asarray(X, dtype=float)
        x1 = self.peak_at * self.length
        u = np.clip(X / x1, 0.0, 1.0)
        rise = self.peak * np.sqrt(1.0 - (1.0 - self.nose_ratio**2) * (1.0 - u) ** 2)
        at = [x1] + [a * self.length for a, _ in self.stations]
        size = [self.peak] + [r * self.peak for _, r in self.stations]
        return np.where(X <= x1, rise, np.interp(X, at, size))
