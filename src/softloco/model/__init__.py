"""Description of a mobile multibody system and its compiled form."""

from softloco.model.builder import ModelBuilder, translation
from softloco.model.inertia import RigidInertia
from softloco.model.joints import (
    ExponentialJoint,
    FixedJoint,
    Joint,
    PrismaticJoint,
    RevoluteJoint,
)
from softloco.model.model import Model

__all__ = [
    "ExponentialJoint", "FixedJoint", "Joint", "Model", "ModelBuilder", "PrismaticJoint",
    "RevoluteJoint", "RigidInertia", "translation",
]
