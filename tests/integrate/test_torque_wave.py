"""The torque-wave law (softloco.integrate.beam_laws.TorqueWave) against PyElastica's own
MuscleTorques, the peer code whose continuum snake it reproduces.

Reference: on a straight rod of 50 elements, PyElastica's ``compute_muscle_torques`` adds +T
to element k and -T to element k-1 for the couple T at node k (k = 1..49); summing its
element torques from the tip recovers the node couples, which must equal our strain joints'
torques divided by the lengths L_k their nodes stand for (generalized force tau L_k), at
times inside and after the (linear) ramp, to 1e-12 of the largest (round-off: the wave is one
linearly ramped Harmonic per joint, the closed form).
"""

import math

import numpy as np
import pytest
from elastica.external_forces import MuscleTorques

import softloco
from softloco.bodies import Beam, CircularSection, GeometricallyExact
from softloco.errors import ModelError
from softloco.integrate import BSplineEnvelope, CurvatureWave, Harmonic, TorqueWave
from softloco.integrate.laws import (
    _harmonic,
    compile_laws,
    time_law_values,
    torque_law_values,
)

SPLINE, PERIOD, WAVELENGTH, ELEMENTS = np.array([17.4, 48.5, 5.4, 14.7]), 2.0, 0.97, 50


def snake_model():
    beam = Beam(1.0, CircularSection(0.025), density=1000.0, young_modulus=1e7,
                shear_modulus=1e7 / 1.5, strains="planar-bending")
    builder = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    builder.add_beam("snake", beam, discretization=GeometricallyExact(segments=ELEMENTS))
    return builder.build()


def generalized_torques(model, law, t):
    compiled = compile_laws(model, torques={"snake": law})
    table = compiled.table
    values = np.zeros((table.law_kind.shape[0], 3))
    time_law_values(table, np.zeros((0, 3)), t, values)
    tau = np.zeros(model.nv)
    states = np.zeros(compiled.controller_states)
    torque_law_values(table, values, np.zeros(model.nv), np.zeros(model.nv), states, tau,
                      states.copy())
    return tau


def pyelastica_node_couples(t):
    """The couples (49,) about the direction at the nodes 1..49 of PyElastica's muscle torques
    on a straight rod (directors the identity), recovered from its element torques."""
    rest = np.full(ELEMENTS, 1.0 / ELEMENTS)
    direction = np.array([0.0, 1.0, 0.0])
    muscles = MuscleTorques(1.0, SPLINE, PERIOD, 2.0 * np.pi / WAVELENGTH, 0.0, direction,
                            rest, PERIOD, with_spline=True)
    torques = np.zeros((3, ELEMENTS))
    muscles.compute_muscle_torques(t, muscles.my_spline, muscles.s, muscles.angular_frequency,
                                   muscles.wave_number, muscles.phase_shift,
                                   muscles.ramp_up_time, muscles.direction,
                                   np.tile(np.eye(3)[:, :, None], (1, 1, ELEMENTS)), torques)
    return np.cumsum(torques[1, ::-1])[::-1][1:]


@pytest.mark.parametrize("t", [0.3, 1.37, 2.0, 5.55])
def test_torque_wave_is_pyelastica_muscle_torques(t):
    model = snake_model()
    law = TorqueWave(BSplineEnvelope(SPLINE), 1.0 / PERIOD, WAVELENGTH, ramp=PERIOD,
                     from_tip=True)
    layout = model.beams["snake"]
    dofs = [model.joint_slice(name).start for name in layout.joint_names]
    ours = generalized_torques(model, law, t)[dofs] / np.array(layout.joint_lengths)
    reference = pyelastica_node_couples(t)
    np.testing.assert_allclose(ours, reference, rtol=0.0, atol=1e-12 * np.abs(reference).max())


def test_torque_wave_is_refused_in_motions_and_curvature_wave_in_torques():
    model = snake_model()
    wave = TorqueWave(1.0, 0.5, 1.0)
    with pytest.raises(ModelError, match="torques"):
        compile_laws(model, motions={"snake": wave})
    with pytest.raises(ModelError, match=r"^torques = "):
        compile_laws(model, torques={"snake": CurvatureWave(1.0, 0.5, 1.0)})
    with pytest.raises(ModelError, match=r"^coefficients = "):
        BSplineEnvelope((1.0, 2.0, 3.0))
    with pytest.raises(ModelError, match=r"^wavelength = "):
        TorqueWave(1.0, 0.5, -1.0)
    assert math.isfinite(generalized_torques(model, wave, 0.1).sum())


@pytest.mark.parametrize("t", [-0.1, 0.0, 0.3, 1.37, 2.0, 5.55])
def test_linear_ramp_harmonic_is_its_closed_form(t):
    """``Harmonic(ramp_shape="linear")``: r = min(1, max(0, t / T)) A cos(w t + p) + offset and
    its two time derivatives (piecewise: the ramp's slope 1 / T inside (0, T), none outside)."""
    amplitude, omega, phase, offset, ramp = 0.7, math.pi, 0.4, 0.05, 2.0
    law = Harmonic(amplitude, omega / (2.0 * math.pi), phase, offset, ramp, ramp_shape="linear")
    model = snake_model()
    compiled = compile_laws(model, torques={model.beams["snake"].joint_names[3]: law})
    values = np.zeros((1, 3))
    time_law_values(compiled.table, np.zeros((0, 3)), t, values)
    s, ds = (t / ramp, 1.0 / ramp) if 0.0 < t < ramp else (float(t >= ramp), 0.0)
    c, sn = math.cos(omega * t + phase), math.sin(omega * t + phase)
    expected = (offset + s * amplitude * c, amplitude * (ds * c - s * omega * sn),
                amplitude * (-2.0 * ds * omega * sn - s * omega**2 * c))
    np.testing.assert_allclose(values[0], expected, rtol=1e-14, atol=1e-14)
    assert _harmonic(compiled.table.law_param[0], t, True) == tuple(values[0])


def test_harmonic_ramp_shape_is_checked():
    with pytest.raises(ModelError, match=r"^ramp_shape = 'cubic'"):
        Harmonic(1.0, 1.0, ramp=1.0, ramp_shape="cubic")
