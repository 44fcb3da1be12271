"""The mixed Newton-Euler algorithm, kinematics, energy and momentum."""

from softloco.dynamics.kinematics import (
    Invariants,
    Kinematics,
    center_of_mass,
    forward_kinematics,
    invariants,
    kinetic_energy,
    potential_energy,
    spatial_momentum,
)
from softloco.dynamics.mixed import (
    DynamicsResult,
    forward_dynamics,
    inverse_dynamics,
    mixed_dynamics,
)
from softloco.dynamics.workspace import Workspace

__all__ = [
    "DynamicsResult", "Invariants", "Kinematics", "center_of_mass", "forward_dynamics",
    "forward_kinematics", "invariants", "inverse_dynamics", "kinetic_energy", "mixed_dynamics",
    "potential_energy", "spatial_momentum", "Workspace",
]
