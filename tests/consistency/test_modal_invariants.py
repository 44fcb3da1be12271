"""Invariants of models with floating-frame (modal) bodies.

One compiled implementation (``softloco.dynamics.kinematics.system_invariants``) gives
``softloco.invariants``, the series a run records and its energy divergence check. Checked here
against independent references: the recorded series against ``invariants`` at every sample of a
run of the hovering MAV (whose wings are modal bodies, and whose recorded energies once treated
them as rigid); the elastic energy of analytic cantilever modes against the closed-form strain
energy of the continuous beam; and, for a damped free-floating modal body, the loss of
mechanical energy against the dissipation ``dr^T D dr`` integrated over the run.
"""

import math

import numpy as np
import pytest
from scipy.integrate import simpson

import softloco
from softloco.bodies import Beam, CantileverModes, CircularSection, FloatingFrame
from softloco.scenarios import mav_hovering as mav

LENGTH, RADIUS, DENSITY, YOUNG, SHEAR = 0.3, 0.01, 1000.0, 2e6, 8e5
BETA_1 = 1.875104068711961          # first clamped-free root of cos b cosh b = -1


def modal_beam_model(damping=(0.0,) * 6, gravity=(0.0, 0.0, 0.0)):
    """A free rigid base carrying a circular beam as a floating-frame body with one torsion and
    one bending mode (analytic cantilever modes, unit tip value)."""
    b = softloco.ModelBuilder(gravity=gravity)
    b.add_base("base", softloco.RigidInertia(0.05, rotational_inertia=np.diag([2e-5, 3e-5, 4e-5])))
    beam = Beam(LENGTH, CircularSection(RADIUS), DENSITY, young_modulus=YOUNG, shear_modulus=SHEAR,
                damping=damping)
    b.add_beam("fin", beam, parent="base",
               discretization=FloatingFrame(CantileverModes(LENGTH, torsion=1, bending_n=1)))
    return b.build()


def test_recorded_series_equal_invariants_on_the_mav():
    """Every recorded energy and the momentum equal ``invariants`` at the recorded state, to
    1e-12 of their range, and the wings' torsion does store energy."""
    run = mav.run(duration=0.006, samples_per_cycle=200, progress=False)
    trajectory, model = run.trajectory, run.model
    references = [softloco.invariants(model, trajectory.state(i)) for i in range(len(trajectory))]
    for name in ("kinetic_energy", "potential_energy", "elastic_energy"):
        recorded = getattr(trajectory, name)
        expected = np.array([getattr(r, name) for r in references])
        assert np.abs(recorded - expected).max() <= 1e-12 * np.abs(expected).max(), name
    momentum = np.array([r.spatial_momentum for r in references])
    scale = np.abs(momentum).max(axis=0)
    assert np.all(np.abs(trajectory.spatial_momentum - momentum) <= 1e-12 * scale)
    torsion = trajectory.q[:, model.joint_slice("right_wing.modes")][:, 0]
    assert np.abs(torsion).max() > 1e-4
    assert trajectory.elastic_energy.max() > 0.0


def test_elastic_energy_of_cantilever_modes_matches_the_continuous_beam():
    """Strain energy of theta(X) = r sin(pi X / 2l) in torsion, 1/2 GJ (pi / 2l)^2 (l / 2) r^2,
    plus that of the first bending mode w(X) = r phi(X) (phi(l) = 1), 1/2 EI beta^4 (l / 4) r^2."""
    model = modal_beam_model()
    r = 0.07
    state = softloco.State(np.eye(4), np.zeros(6), np.full(model.nq, r), np.zeros(model.nv))
    polar, second_moment = math.pi * RADIUS**4 / 2, math.pi * RADIUS**4 / 4
    torsion = 0.5 * SHEAR * polar * (math.pi / (2 * LENGTH)) ** 2 * (LENGTH / 2) * r * r
    bending = 0.5 * YOUNG * second_moment * (BETA_1 / LENGTH) ** 4 * (LENGTH / 4) * r * r
    energy = softloco.invariants(model, state).elastic_energy
    assert energy == pytest.approx(torsion + bending, rel=1e-10)
    assert softloco.bodies.elastic_energy(model, state) == energy


def test_damped_free_modal_body_loses_the_energy_it_dissipates():
    """Free-floating, no gravity: E(0) - E(t) = integral of dr^T D dr (D the modal damping)
    over the run (Simpson's rule on 16001 samples), to 1e-7 of the energy lost; the momentum
    stays constant. (Undamped, the same run keeps its energy to 2e-12.)"""
    model = modal_beam_model(damping=(0.0, 0.0, 0.0, 1e-3, 5e-3, 5e-3))
    j = model.body_index("fin")
    ne = model.modal_index[j, 0]
    D = model.modal_damping[j, :ne, :ne]
    modes = model.joint_slice("fin.modes")
    rng = np.random.default_rng(4)
    state = softloco.State(np.eye(4), rng.normal(0, 0.02, 6), rng.normal(0, 0.05, model.nq),
                           rng.normal(0, 2.0, model.nv))
    trajectory = softloco.simulate(model, state, 0.2, method="dop853", rtol=1e-11, atol=1e-13,
                                   samples=16001, progress=False)
    energy = trajectory.kinetic_energy + trajectory.elastic_energy
    rates = trajectory.dq[:, modes]
    power = np.einsum("ta,ab,tb->t", rates, D, rates)
    dissipated = simpson(power, x=trajectory.time)
    lost = energy[0] - energy[-1]
    assert lost > 0.05 * energy[0]
    assert abs(lost - dissipated) <= 1e-7 * lost
    drift = np.abs(trajectory.spatial_momentum - trajectory.spatial_momentum[0]).max()
    assert drift <= 1e-9 * np.abs(trajectory.spatial_momentum[0]).max()
