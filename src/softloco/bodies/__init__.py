"""Soft bodies: Cosserat beams, their cross-sections and discretizations, and beam readouts."""

from softloco.bodies.beam import STRAIN_NAMES, STRAIN_PRESETS, Beam
from softloco.bodies.ffa import FloatingFrame
from softloco.bodies.gea import BeamLayout, GeometricallyExact
from softloco.bodies.modes import CantileverModes, RitzPolynomials, TabulatedModes
from softloco.bodies.numerical_modes import NumericalModes
from softloco.bodies.readout import (
    BeamShape,
    beam_length,
    beam_root_frame,
    beam_shape,
    beam_shape_series,
    beam_strains,
    elastic_energy,
    internal_wrench,
)
from softloco.bodies.sections import (
    AnguilliformHeight,
    AnguilliformWidth,
    BluntProfile,
    CircularSection,
    EllipticProfile,
    EllipticSection,
)
from softloco.model.builder import ModelBuilder

# each discretization adds itself to the builder (the model layer imports none of them)
ModelBuilder.default_discretization = GeometricallyExact

__all__ = [
    "AnguilliformHeight", "AnguilliformWidth", "STRAIN_NAMES", "STRAIN_PRESETS", "Beam",
    "BeamLayout", "BeamShape", "BluntProfile",
    "EllipticProfile", "CantileverModes",
    "CircularSection", "EllipticSection", "FloatingFrame", "GeometricallyExact", "NumericalModes",
    "RitzPolynomials", "TabulatedModes", "beam_length", "beam_root_frame", "beam_shape",
    "beam_shape_series", "beam_strains", "elastic_energy",
    "internal_wrench",
]
