"""Time integration of a mobile multibody system: base pose on SE(3), joints in R^n.

``simulate(model, initial_state, duration, ...)`` returns a :class:`Trajectory`. Methods: adaptive
DOP853 and DOPRI5, Radau IIA for stiff systems, fixed-step RK4, all Lie-group (Munthe-Kaas)
integrators with compiled loops; joint laws in :mod:`softloco.integrate.laws`. See
docs/integration.md.
"""

from softloco.integrate.beam_laws import (
    BSplineEnvelope,
    CurvatureWave,
    PolynomialEnvelope,
    TabulatedEnvelope,
    TabulatedStrainField,
    TorqueWave,
)
from softloco.integrate.laws import (
    PD,
    BasePD,
    BeamLaw,
    BeamTorqueLaw,
    Constant,
    Damper,
    Harmonic,
    Spring,
    Tabulated,
    TimeLaw,
    TorqueLaw,
    TorqueProfile,
    UserMotion,
    UserTorque,
    coordinate_names,
)
from softloco.integrate.runner import DivergenceError, simulate
from softloco.integrate.trajectory import Statistics, Trajectory
from softloco.integrate.wingbeat import WingbeatControl

__all__ = [
    "PD", "BSplineEnvelope", "BasePD", "BeamLaw", "BeamTorqueLaw", "Constant", "CurvatureWave",
    "Damper", "DivergenceError",
    "Harmonic", "PolynomialEnvelope", "Spring", "Statistics", "Tabulated", "TabulatedEnvelope",
    "TabulatedStrainField", "TimeLaw", "TorqueLaw", "TorqueProfile", "TorqueWave", "Trajectory",
    "UserMotion", "UserTorque", "WingbeatControl", "coordinate_names", "simulate",
]
