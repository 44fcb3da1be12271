"""Physical description of a Cosserat beam, independent of how it is discretized.

Strain twist ``xi = (g^-1 dg/dX)^vee`` with components (docs/physics.md#conventions)
``0`` stretch, ``1`` shear along n, ``2`` shear along a, ``3`` twist K1, ``4`` bending K2 (in
the plane (s, a), about n), ``5`` bending K3 (in the plane (s, n), about a). A straight beam at
rest has ``xi0 = (1, 0, 0, 0, 0, 0)``. The rheology (eq. 4 with eq. 39 generalised to every free
component) is ``Lambda = K (xi - xi_rest) + C d xi/dt`` with diagonal section stiffness
``K = diag(E A, k G A, k G A, G J_t, E I_n, E I_a)`` and viscous constants ``C``.
"""

from dataclasses import dataclass, field

import numpy as np

from softloco.bodies.sections import EllipticSection
from softloco.errors import ModelError, field_error
from softloco.validation import as_float_array, as_number

#: named sets of free strain components (True = governed by the rheology, False = constrained)
STRAIN_PRESETS = {
    "reissner": (True, True, True, True, True, True),
    "inextensible-reissner": (False, True, True, True, True, True),
    "kirchhoff": (True, False, False, True, True, True),
    "inextensible-kirchhoff": (False, False, False, True, True, True),
    "planar-bending": (False, False, False, False, False, True),
    "torsion": (False, False, False, True, False, False),
}

STRAIN_NAMES = ("stretch", "shear_n", "shear_a", "twist", "bending_n", "bending_a")
STRAIGHT = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])


def _positive(value, field_name):
    return as_number(value, field_name, ModelError, minimum=0.0)


@dataclass(frozen=True, eq=False)
class _ConstantField:
    """X (n,) -> the (n, 6) rows of one constant 6-vector (a class, so that beams pickle)."""

    constant: np.ndarray

    def __call__(self, X):
        return np.broadcast_to(self.constant, (np.size(X), 6)).copy()


def _field6(value, field_name, allow_zero=True):
    """A function X -> (n, 6) from a (6,) constant or a callable; checked at use."""
    if callable(value):
        return value
    constant = as_float_array(value, (6,), field_name, ModelError)
    if np.any(constant < 0.0) or (not allow_zero and np.any(constant <= 0.0)):
        raise field_error(ModelError, field_name, constant.tolist(), "must be >= 0")
    return _ConstantField(constant)


@dataclass(frozen=True)
class Beam:
    """A Cosserat beam: geometry, material, rheology, kinematic constraints and rest shape.

    Parameters
    ----------
    length : float
        Rest length l, m.
    section : EllipticSection or CircularSection
        Cross-section along X.
    density : float
        kg/m^3.
    young_modulus, shear_modulus : float, optional
        E and G, Pa; used for the section stiffness unless ``stiffness`` is given.
    stiffness : (6,) array or callable X -> (n, 6), optional
        Section stiffness ``(EA, GA_n, GA_a, GJ, EI_n, EI_a)`` directly (N, N, N, N m^2, N m^2,
        N m^2); overrides the moduli.
    damping : (6,) array or callable X -> (n, 6)
        Viscous constants per strain component (e.g. ``f_F`` of eq. 39 in N m^2 s); zero default.
    strains : str or (6,) bools
        Free strain components: a key of :data:`STRAIN_PRESETS` or a mask.
    rest_strain : (6,) array or callable X -> (n, 6)
        ``xi_rest``; straight beam ``(1, 0, 0, 0, 0, 0)`` by default. Constrained components
        keep their rest value; free ones deviate from it under load.
    shear_coefficient : float
        Timoshenko factor k in ``k G A``.
    """

    length: float
    section: EllipticSection
    density: float
    young_modulus: float | None = None
    shear_modulus: float | None = None
    stiffness: object = None
    damping: object = (0.0,) * 6
    strains: object = "kirchhoff"
    rest_strain: object = field(default_factory=lambda: STRAIGHT.copy())
    shear_coefficient: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "length", _positive(self.length, "length"))
        object.__setattr__(self, "density", _positive(self.density, "density"))
        if not hasattr(self.section, "properties"):
            raise field_error(ModelError, "section", self.section,
                              "must be an EllipticSection or CircularSection")
        if self.stiffness is None:
            if self.young_modulus is None or self.shear_modulus is None:
                raise field_error(ModelError, "stiffness", None,
                                  "give young_modulus and shear_modulus, or the section stiffness")
            _positive(self.young_modulus, "young_modulus")
            _positive(self.shear_modulus, "shear_modulus")
        mask = self.strains
        if isinstance(mask, str):
            if mask not in STRAIN_PRESETS:
                raise field_error(ModelError, "strains", mask, f"must be one of {list(STRAIN_PRESETS)}")
            mask = STRAIN_PRESETS[mask]
        mask = np.array(mask)
        if mask.shape != (6,) or mask.dtype != np.bool_:
            raise field_error(ModelError, "strains", self.strains, "must be a preset name or 6 bools")
        if not mask.any():
            raise field_error(ModelError, "strains", mask.tolist(), "must free at least one component")
        object.__setattr__(self, "free_strains", mask)
        object.__setattr__(self, "_damping", _field6(self.damping, "damping"))
        rest = self.rest_strain
        if not callable(rest):
            rest = _ConstantField(as_float_array(rest, (6,), "rest_strain", ModelError))
        object.__setattr__(self, "_rest", rest)
        if self.stiffness is not None:
            object.__setattr__(self, "_stiffness", _field6(self.stiffness, "stiffness"))
        _positive(self.shear_coefficient, "shear_coefficient")
        # evaluate once along the beam so that bad profiles fail here, naming the field
        X = np.linspace(0.0, self.length, 33)
        self.section.properties(X)
        for name, values in (("stiffness", self.section_stiffness(X)),
                             ("damping", self.section_damping(X))):
            if values.shape != (X.size, 6) or not np.all(np.isfinite(values)) or np.any(values < 0):
                raise field_error(ModelError, name, values[:1].tolist(),
                                  "must give finite values >= 0 of shape (n, 6)")
        if np.any(self.section_stiffness(X)[:, mask] <= 0.0):
            raise field_error(ModelError, "stiffness", self.section_stiffness(X)[0].tolist(),
                              "must be > 0 for every free strain component")
        rest = self.rest_strain_at(X)
        if rest.shape != (X.size, 6) or not np.all(np.isfinite(rest)) or np.any(rest[:, 0] <= 0):
            raise field_error(ModelError, "rest_strain", rest[:1].tolist(),
                              "must give finite values of shape (n, 6) with a stretch "
                              "xi_rest[0] > 0 (a beam of positive length)")

    def mass_per_length(self, X):
        """rho A(X), kg/m."""
        return self.density * self.section.properties(X).area

    def section_stiffness(self, X):
        """Diagonal section stiffness (n, 6) at abscissae X: ``(EA, kGA, kGA, GJ_t, EI_n, EI_a)``."""
        if self.stiffness is not None:
            return np.asarray(self._stiffness(np.asarray(X, dtype=float)), dtype=float)
        p = self.section.properties(X)
        E, G, k = float(self.young_modulus), float(self.shear_modulus), self.shear_coefficient
        return np.stack([E * p.area, k * G * p.area, k * G * p.area, G * p.torsion,
                         E * p.I_n, E * p.I_a], axis=-1)

    def section_damping(self, X):
        """Viscous constants (n, 6) at abscissae X."""
        return np.asarray(self._damping(np.asarray(X, dtype=float)), dtype=float)

    def rest_strain_at(self, X):
        """xi_rest (n, 6) at abscissae X."""
        return np.asarray(self._rest(np.asarray(X, dtype=float)), dtype=float)
