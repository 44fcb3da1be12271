"""External loads acting on bodies and beams (the interface is in :mod:`softloco.loads.interface`).

Gravity belongs to the model (``ModelBuilder(gravity=...)``) and is not a load object.
"""

from softloco.loads.aerodynamics import QuasiSteadyAerodynamics, force_coefficients
from softloco.loads.beam_loads import DistributedLoad, TipLoad
from softloco.loads.contact import GroundContact
from softloco.loads.drag import ResistiveDrag
from softloco.loads.flows import (
    AmbientFlow,
    CallableFlow,
    FlowSample,
    GriddedFlow,
    KarmanVortexStreet,
    UniformFlow,
)
from softloco.loads.hydrodynamics import ElongatedBodyHydrodynamics, elliptic_added_mass
from softloco.loads.interface import sum_loads

__all__ = ["AmbientFlow", "CallableFlow", "DistributedLoad", "ElongatedBodyHydrodynamics",
           "FlowSample", "GriddedFlow", "GroundContact", "KarmanVortexStreet", "QuasiSteadyAerodynamics",
           "ResistiveDrag", "TipLoad", "UniformFlow", "elliptic_added_mass", "force_coefficients",
           "sum_loads"]
