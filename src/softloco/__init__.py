"""softloco: locomotion dynamics of bio-inspired robots with soft appendages.

A free-floating reference body carries a tree of rigid bodies and Cosserat beams on SE(3); one
recursive mixed Newton-Euler algorithm (Boyer, Porez, Morsli and Morel 2016, Appendix 3) gives
the locomotion acceleration, the accelerations of torque-driven joints and the torques of
motion-driven joints.
"""

# first: softloco's optimisation level, clears a stale Numba cache; then the one line said while
# kernels compile (terminal)
from softloco import _compile_level, _compile_notice, _numba_cache  # noqa: F401
from softloco.dynamics import (
    DynamicsResult,
    Invariants,
    Kinematics,
    Workspace,
    center_of_mass,
    forward_dynamics,
    forward_kinematics,
    invariants,
    inverse_dynamics,
    kinetic_energy,
    mixed_dynamics,
    potential_energy,
    spatial_momentum,
)
from softloco.errors import ModelError, OutputError, SoftlocoError, StateError
from softloco.integrate import DivergenceError, Trajectory, laws, simulate
from softloco.io.modelfile import load_model_file
from softloco.io.results import load_result
from softloco.io.urdf import load_urdf, loads_urdf, urdf_builder
from softloco.model import (
    ElongatedBody,
    ExponentialJoint,
    FixedJoint,
    Joint,
    LiftingSurface,
    Model,
    ModelBuilder,
    PointCloud,
    PrismaticJoint,
    RevoluteJoint,
    RigidInertia,
    translation,
)
from softloco.state import State

__version__ = "0.1.0"

_compile_notice.install_default()

__all__ = [
    "DynamicsResult", "ExponentialJoint", "FixedJoint", "Invariants", "Joint", "Kinematics",
    "Model", "ModelBuilder", "ModelError", "PrismaticJoint", "RevoluteJoint", "RigidInertia",
    "SoftlocoError", "State", "StateError", "center_of_mass", "forward_dynamics",
    "forward_kinematics", "invariants", "inverse_dynamics", "kinetic_energy", "load_urdf", "loads_urdf",
    "mixed_dynamics", "potential_energy", "spatial_momentum", "translation",
]
__all__ += ["DivergenceError", "OutputError", "Trajectory", "laws", "load_result", "simulate"]
__all__ += ["ElongatedBody", "LiftingSurface", "PointCloud", "Workspace", "load_model_file",
            "urdf_builder"]
