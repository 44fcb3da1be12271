"""Modal bases of the Floating Frame Approach (the paper's eqs. 15-16).

A basis gives, at abscissae X (n,), the translational shapes ``Phi_d`` (n, 3, ne) and the
rotational shapes ``Phi_r`` (n, 3, ne) of its ``ne`` modes in the floating (cantilever) frame,
and their X-derivatives (for the strains). Component order is (s, n, a). A mode must vanish at
the clamp: ``Phi_d(0) = Phi_r(0) = 0``.

- :class:`CantileverModes`: analytic clamped-free modes of a uniform beam: torsion
  ``sin((2k-1) pi X / 2l)``, axial likewise, Euler-Bernoulli bending in both planes.
- :class:`RitzPolynomials`: polynomial Rayleigh-Ritz functions ``(X/l)^k``.
- :class:`NumericalModes`: eigenmodes of the geometrically exact discretization of the same
  beam, clamped and linearized about rest, so that non-uniform beams get a modal model with
  no hand derivation (the paper names this a limitation of the FFA).
"""

import numpy as np

from softloco.errors import ModelError, field_error

#: (shape component of Phi_d, of Phi_r, sign of the rotation) per deformation kind
_AXIAL, _TORSION = "axial", "torsion"
_BEND_N, _BEND_A = "bending_n", "bending_a"   # deflection along n (plane (s, n)), along a
KINDS = (_AXIAL, _TORSION, _BEND_N, _BEND_A)

# Euler-Bernoulli clamped-free roots beta_k l
_CANTILEVER_ROOTS = (1.8751040687119611, 4.6940911329741746, 7.8547574382376126,
                     10.995540734875467, 14.137168391046471, 17.278759532088237)


class ModalBasis:
    """Base class: ``evaluate(X) -> (Phi_d, Phi_r, dPhi_d, dPhi_r)``, each (n, 3, ne)."""

    names: tuple = ()

    @property
    def count(self):
        return len(self.names)

    def evaluate(self, X):  # pragma: no cover - interface
        raise NotImplementedError

    def check(self, length):
        """Raise :class:`ModelError` unless the basis is non-empty and clamped at X = 0."""
        if self.count == 0:
            raise field_error(ModelError, "basis", self.names, "must hold at least one mode")
        span = getattr(self, "span", None)
        if span is not None and (span[0] > 1e-12 * length or span[1] < (1 - 1e-9) * length):
            raise field_error(ModelError, "basis", f"X in [{span[0]:.6g}, {span[1]:.6g}]",
                              f"the table must cover the beam's span [0, {length:.6g}] m")
        own = getattr(self, "length", None)
        if own is not None and abs(own - length) > 1e-9 * length:
            raise field_error(ModelError, "basis", f"length {own:.6g} m",
                              f"must be built for the beam's length {length:.6g} m")
        d, r, _, _ = self.evaluate(np.array([0.0, 0.5 * length, length]))
        scale = max(np.abs(d).max(), np.abs(r).max() * length, 1e-300)
        at_root = max(np.abs(d[0]).max(), np.abs(r[0]).max() * length)
        if at_root > 1e-9 * scale:
            k = int(np.argmax(np.abs(d[0]).max(axis=0) + np.abs(r[0]).max(axis=0) * length))
            raise field_error(ModelError, "basis", self.names[k],
                              f"mode does not satisfy the clamped condition at X = 0 "
                              f"(|Phi(0)| = {at_root:.3g})")
        return self


def _place(kind, value, slope, curvature, out_d, out_r, out_dd, out_dr, k):
    """Write a scalar shape of ``kind`` into the translational/rotational shape arrays."""
    if kind == _AXIAL:
        out_d[:, 0, k], out_dd[:, 0, k] = value, slope
    elif kind == _TORSION:
        out_r[:, 0, k], out_dr[:, 0, k] = value, slope
    elif kind == _BEND_N:   # deflection along n, rotation about a: +w'
        out_d[:, 1, k], out_dd[:, 1, k] = value, slope
        out_r[:, 2, k], out_dr[:, 2, k] = slope, curvature
    else:                   # deflection along a, rotation about n: -w'
        out_d[:, 2, k], out_dd[:, 2, k] = value, slope
        out_r[:, 1, k], out_dr[:, 1, k] = -slope, -curvature


class _ScalarShapes(ModalBasis):
    """Modes given as scalar functions per kind: subclasses define ``_shape(kind, k, X)``
    returning (value, slope, curvature) arrays."""

    def __init__(self, length, **counts):
        #: the constructor's arguments, as given (what a description of the basis records)
        self.arguments = {"length": length, **counts}
        self.length = float(length)
        self.modes = []
        for kind in KINDS:
            count = counts.get(kind, 0)
            if not isinstance(count, int | np.integer) or count < 0:
                raise field_error(ModelError, kind, count, "must be an integer >= 0")
            self.modes += [(kind, k) for k in range(count)]
        self.names = tuple(f"{kind}{k + 1}" for kind, k in self.modes)

    def evaluate(self, X):
        X = np.atleast_1d(np.asarray(X, dtype=float))
        shape = (X.size, 3, len(self.modes))
        d, r, dd, dr = (np.zeros(shape) for _ in range(4))
        for k, (kind, index) in enumerate(self.modes):
            _place(kind, *self._shape(kind, index, X), d, r, dd, dr, k)
        return d, r, dd, dr


class CantileverModes(_ScalarShapes):
    """Analytic clamped-free modes of a uniform beam of ``length`` (m): ``torsion``,
    ``axial``, ``bending_n`` (deflection along n) and ``bending_a`` counts. Bending modes are
    normalised to a unit tip deflection; torsion and axial modes to a unit tip value."""

    def __init__(self, length, torsion=0, axial=0, bending_n=0, bending_a=0):
        super().__init__(length, torsion=torsion, axial=axial, bending_n=bending_n,
                         bending_a=bending_a)
        for kind, k in self.modes:
            if kind in (_BEND_N, _BEND_A) and k >= len(_CANTILEVER_ROOTS):
                raise field_error(ModelError, kind, k + 1,
                                  f"at most {len(_CANTILEVER_ROOTS)} bending modes")

    def _shape(self, kind, k, X):
        l = self.length
        if kind in (_AXIAL, _TORSION):
            c = (2 * k + 1) * np.pi / (2 * l)
            return np.sin(c * X), c * np.cos(c * X), -c * c * np.sin(c * X)
        b = _CANTILEVER_ROOTS[k] / l
        s = (np.cosh(b * l) + np.cos(b * l)) / (np.sinh(b * l) + np.sin(b * l))
        x = b * X
        value = np.cosh(x) - np.cos(x) - s * (np.sinh(x) - np.sin(x))
        slope = b * (np.sinh(x) + np.sin(x) - s * (np.cosh(x) - np.cos(x)))
        curvature = b * b * (np.cosh(x) + np.cos(x) - s * (np.sinh(x) + np.sin(x)))
        tip = np.cosh(b * l) - np.cos(b * l) - s * (np.sinh(b * l) - np.sin(b * l))
        return value / tip, slope / tip, curvature / tip


class RitzPolynomials(_ScalarShapes):
    """Rayleigh-Ritz polynomials: ``(X/l)^k``, k = 1.. for torsion and axial, k = 2.. for
    bending (so that the slope vanishes at the clamp too)."""

    def __init__(self, length, torsion=0, axial=0, bending_n=0, bending_a=0):
        super().__init__(length, torsion=torsion, axial=axial, bending_n=bending_n,
                         bending_a=bending_a)

    def _shape(self, kind, k, X):
        l = self.length
        p = k + (2 if kind in (_BEND_N, _BEND_A) else 1)
        u = X / l
        return u**p, p * u ** (p - 1) / l, p * (p - 1) * u ** max(p - 2, 0) / l**2


class TabulatedModes(ModalBasis):
    """Modes tabulated at abscissae ``X`` (m, increasing): ``Phi_d``, ``Phi_r`` (m, 3, ne),
    interpolated by cubic splines (derivatives from the splines)."""

    def __init__(self, X, Phi_d, Phi_r, names=None):
        from scipy.interpolate import CubicSpline

        self.arguments = {"X": X, "Phi_d": Phi_d, "Phi_r": Phi_r, "names": names}
        X = np.asarray(X, dtype=float)
        Phi_d, Phi_r = np.asarray(Phi_d, dtype=float), np.asarray(Phi_r, dtype=float)
        if X.ndim != 1 or Phi_d.shape != Phi_r.shape or Phi_d.shape[:2] != (X.size, 3):
            raise field_error(ModelError, "Phi_d", Phi_d.shape,
                              "tabulated modes need shapes (m, 3, ne) matching X (m,)")
        if X.size < 2 or not np.all(np.isfinite(X)) or np.any(np.diff(X) <= 0):
            raise field_error(ModelError, "X", X.tolist()[:8], "must be finite and increasing")
        for name, table in (("Phi_d", Phi_d), ("Phi_r", Phi_r)):
            if not np.all(np.isfinite(table)):
                raise field_error(ModelError, name, "non-finite entries", "must be finite")
        self.span = (float(X[0]), float(X[-1]))
        self._d = CubicSpline(X, Phi_d, axis=0)
        self._r = CubicSpline(X, Phi_r, axis=0)
        count = Phi_d.shape[2]
        self.names = tuple(names) if names is not None else tuple(f"mode{k + 1}" for k in range(count))

    def evaluate(self, X):
        X = np.atleast_1d(np.asarray(X, dtype=float))
        return self._d(X), self._r(X), self._d(X, 1), self._r(X, 1)
