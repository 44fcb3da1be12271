"""A stiff beam: Radau and DOP853 agree, and Radau takes far fewer steps."""

import numpy as np

import softloco
from tests.integrate.systems import cantilever

LENGTH = 0.5


def test_implicit_and_explicit_agree_on_a_stiff_beam_with_far_fewer_implicit_steps():
    """Cantilever of 20 rigid segments (E = 1 GPa, Kelvin-Voigt damping: the first mode is
    lightly damped, the mesh modes up to ~4e4 rad/s strongly), released bent: DOP853 is held to
    steps ~1/|lambda_max| by stability, Radau only by the accuracy of the slow modes. The beam
    starts from its static shape under a tip force P (joint j at x_j: k_j q_j = P (l - x_j)),
    so the mesh modes are barely excited."""
    model, EI, mu = cantilever(segments=20, length=LENGTH, youngs_modulus=1e9, damping=2e-3)
    omega1 = 1.875104**2 * np.sqrt(EI / (mu * LENGTH**4))
    h = LENGTH / 20
    joints = np.arange(20) * h
    stiffness = np.where(joints == 0.0, 2.0, 1.0) * EI / h
    q0 = 0.2 * (LENGTH - joints) / stiffness
    state = softloco.State(np.eye(4), np.zeros(6), q0, np.zeros(model.nv))
    duration = 2.0 * np.pi / omega1
    runs = {method: softloco.simulate(model, state, duration, method=method, rtol=1e-5,
                                      atol=1e-8, fixed_base=True, samples=21)
            for method in ("dop853", "radau")}
    explicit, implicit = runs["dop853"], runs["radau"]
    scale = np.abs(explicit.q).max()
    assert np.abs(implicit.q - explicit.q).max() < 100 * 1e-5 * scale   # 100 rtol: the error of either run
    assert np.abs(implicit.joint_torque).max() == 0.0   # all joints passive
    assert implicit.statistics.steps * 10 < explicit.statistics.steps, (
        implicit.statistics, explicit.statistics)
    assert implicit.statistics.jacobians >= 1 and implicit.statistics.lu_decompositions >= 1
