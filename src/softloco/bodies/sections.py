"""Cross-sections of a Cosserat beam as functions of the material abscissa X.

A section lies in the plane (n, a) of the cross-section frame (s, n, a), its centroid on the
beam's axis. Sizes are given as numbers, as callables ``X -> size`` (vectorised over X), or as
tabulated ``(X samples, sizes)`` interpolated linearly.
"""

from dataclasses import dataclass

import numpy as np

from softloco.errors import ModelError, field_error


@dataclass(frozen=True)
class ConstantProfile:
    """The size ``value`` (m) at every abscissa; a class rather than a closure, so that models
    pickle (studies send them to worker processes)."""

    value: float

    def __call__(self, X):
        return np.full(np.shape(X), self.value)


@dataclass(frozen=True, eq=False)
class TabulatedProfile:
    """Sizes (m) interpolated linearly between samples at increasing abscissae X (m)."""

    samples: np.ndarray
    sizes: np.ndarray

    def __call__(self, X):
        return np.interp(X, self.samples, self.sizes)


def profile(value, field):
    """A function ``X (array, m) -> size (array, m)`` from a number, a callable or a table."""
    if callable(value):
        return value
    if isinstance(value, int | float | np.number) and not isinstance(value, bool):
        return ConstantProfile(float(value))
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
    return TabulatedProfile(samples, sizes)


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


def _fraction(value, field):
    """A number in (0, 1) (a fraction of a body's length)."""
    if not 0.0 < _positive_size(value, field) < 1.0:
        raise field_error(ModelError, field, value, "must be in (0, 1) (a fraction of length)")
    return float(value)


@dataclass(frozen=True)
class AnguilliformWidth:
    """The half-width (m) of the anguilliform body of Kern and Koumoutsakos (2006, J Exp Biol
    209:4841), at abscissae X (m) along a body of ``length`` L; with ``s = X / L``::

        w(s) / L = sqrt(2 w_h s - s^2)                       0 <= s < w_h   (rounded head)
                 = w_h - (w_h - w_t) ((s - w_h) / (s_t - w_h))^2   w_h <= s < s_t
                 = w_t (1 - s) / (1 - s_t)                    s_t <= s <= 1  (pointed tail)

    ``head`` w_h (the head's half-width and the abscissa where it is reached, fraction of L,
    0.04), ``tail_start`` s_t (0.95), ``tail`` w_t (0.01); sizes below ``tip`` L (0.002) are
    raised to it, so that the nose and the tail tip keep a (small) section.
    """

    length: float
    head: float = 0.04
    tail_start: float = 0.95
    tail: float = 0.01
    tip: float = 0.002

    def __post_init__(self):
        _positive_size(self.length, "length")
        head, start = _fraction(self.head, "head"), _fraction(self.tail_start, "tail_start")
        _fraction(self.tip, "tip")
        if not head < start or not 0.0 < _fraction(self.tail, "tail") < head:
            raise field_error(ModelError, "head, tail_start, tail",
                              (self.head, self.tail_start, self.tail),
                              "must satisfy head < tail_start and 0 < tail < head")

    def __call__(self, X):
        s = np.clip(np.asarray(X, dtype=float) / self.length, 0.0, 1.0)
        wh, st, wt = self.head, self.tail_start, self.tail
        head = np.sqrt(np.maximum(2.0 * wh * s - s * s, 0.0))
        body = wh - (wh - wt) * ((s - wh) / (st - wh)) ** 2
        tail = wt * (1.0 - s) / (1.0 - st)
        size = np.where(s < wh, head, np.where(s < st, body, tail))
        return self.length * np.maximum(size, self.tip)


@dataclass(frozen=True)
class AnguilliformHeight:
    """The half-height (m) of the anguilliform body of Kern and Koumoutsakos (2006): an
    ellipse ``h(s) / L = peak sqrt(1 - ((s - centre) / centre)^2)``, s = X / L, ``peak`` 0.08
    and ``centre`` 0.51 (fractions of ``length`` L): ``peak`` L at ``centre`` L, 0.022 L at
    the tail (a continuous dorsal and ventral fin), raised to ``tip`` L (0.002) near the nose,
    so that the nose keeps a (small) section."""

    length: float
    peak: float = 0.08
    centre: float = 0.51
    tip: float = 0.002

    def __post_init__(self):
        _positive_size(self.length, "length")
        _fraction(self.peak, "peak")
        _fraction(self.tip, "tip")
        if not 0.5 <= _fraction(self.centre, "centre"):
            raise field_error(ModelError, "centre", self.centre,
                              "must be in [0.5, 1) (the ellipse must span the body)")

    def __call__(self, X):
        s = np.clip(np.asarray(X, dtype=float) / self.length, 0.0, 1.0)
        u = (s - self.centre) / self.centre
        size = self.peak * np.sqrt(np.maximum(1.0 - u * u, 0.0))
        return self.length * np.maximum(size, self.tip)
