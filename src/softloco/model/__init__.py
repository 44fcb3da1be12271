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
from softloco.model.points import ElongatedBody, LiftingSurface, PointCloud

__all__ = [
    "ElongatedBody", "ExponentialJoint", "FixedJoint", "Joint", "LiftingSurface", "Model",
    "ModelBuilder", "PointCloud", "PrismaticJoint", "RevoluteJoint", "RigidInertia", "translation",
]
