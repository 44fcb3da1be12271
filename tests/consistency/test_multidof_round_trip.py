"""Round trip through the forward and inverse dynamics with multi-DoF joints at realistic sizes.

The reference is the inverse dynamics itself: with every joint acceleration imposed, the mixed
algorithm never forms a joint-space inertia ``D = S^T M^A S``, its inverse or the reduction
``M^A - U D^-1 U^T`` (the articulated inertias are plain sums of body inertias; only the
free base's 6x6 composite inertia is inverted). It is the recursive Newton-Euler algorithm, a
computation independent of the forward pass's articulated-body reduction, which is what loses
digits with multi-DoF joints in long chains (issue 18). So: forward dynamics with torques
``tau`` gives accelerations ``ddq`` (and, free-floating, a base acceleration ``A``); the inverse
dynamics of ``ddq`` must give back ``tau`` (and the same ``A``).

Models (``multidof_models``): a hub carrying a geometrically exact Cosserat beam of every 3-D
strain preset and a custom bending-only mask, 8 to 64 segments, 0.4 m and (geometrically
similar) 4 m, in a large smooth 3-D deformation; chains of 6 to 200 rigid links on ball joints,
links 0.1 m and 0.01 m with masses ~ link^3 and inertias ~ link^5. Free-floating and clamped
(imposed zero base acceleration), with and without gravity, zero and random nonzero torques.

Torque scale. The error of coordinate k is ``|tau_back_k - tau_k|``; it is divided by the
largest, over the coordinates of the same kind as k (same index within their joint: every
joint of a model has the same layout, so the same units and physics, see ``torque_groups``),
of

* ``|tau|``: the applied torques;
* ``|bias|``: the torques of the inverse dynamics at zero joint acceleration at this state
  (gravity, Coriolis and centrifugal terms, the beam's elastic and viscous forces; for a free
  base with the base moving as it must): the torques the dynamics is made of;
* the transmitted wrench seen through the joint basis (``transmitted_scale``): each torque is
  the projection ``S^T f`` of the wrench the joint transmits, whose other components (a
  Reissner beam's stretch and shear forces, ~1e5 times its bending moments times lengths;
  an inextensible beam's constraint forces) set the rounding floor of any evaluation.

The base acceleration is compared in norm, relative to its own norm.
"""

import numpy as np
import pytest

import softloco

from .multidof_models import (
    BEAM_STRAINS,
    ball_chain,
    ball_state,
    beam_model,
    beam_state,
    grouped_error,
    smooth_field,
    torque_groups,
    transmitted_scale,
)

TOL = 1e-11
BASES = {"free": None, "clamped": np.zeros(6)}


def round_trip(model, state, tau, base):
    """Torque error (module docstring) and base-acceleration error of forward -> inverse."""
    kwargs = {} if base is None else {"base_acceleration": base}
    forward = softloco.forward_dynamics(model, state, joint_torque=tau, **kwargs)
    assert np.all(np.isfinite(forward.joint_acceleration))
    inverse = softloco.inverse_dynamics(model, state, joint_acceleration=forward.joint_acceleration,
                                        **kwargs)
    bias = softloco.inverse_dynamics(model, state, joint_acceleration=np.zeros(model.nv), **kwargs)
    sources = (tau, bias.joint_torque, transmitted_scale(model, inverse.body_wrench))
    torque_error = grouped_error(inverse.joint_torque, tau, sources, torque_groups(model))
    if base is not None:
        return torque_error, 0.0
    base_error = (np.linalg.norm(inverse.base_acceleration - forward.base_acceleration)
                  / np.linalg.norm(forward.base_acceleration))
    return torque_error, base_error


def bias_torque(model, state, base):
    kwargs = {} if base is None else {"base_acceleration": base}
    return softloco.inverse_dynamics(model, state, joint_acceleration=np.zeros(model.nv),
                                     **kwargs).joint_torque


def check(model, state, base, random_torque):
    """Zero torques (the motion the beam's elasticity, gravity and the velocities drive), then
    ``random_torque``; both round trips within TOL."""
    for tau in (np.zeros(model.nv), random_torque):
        torque_error, base_error = round_trip(model, state, tau, base)
        assert torque_error < TOL, (torque_error, np.abs(tau).max())
        if base is None:
            assert base_error < TOL, base_error


# --------------------------------------------------------------------------------------------
# Cosserat beams
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("gravity", [True, False], ids=["gravity", "no-gravity"])
@pytest.mark.parametrize("base", list(BASES))
@pytest.mark.parametrize("length", [0.4, 4.0])
@pytest.mark.parametrize("segments", [8, 16, 32, 64])
@pytest.mark.parametrize("strains", list(BEAM_STRAINS))
def test_beam_round_trip(strains, segments, length, base, gravity):
    model = beam_model(strains, segments, length, gravity)
    rng = np.random.default_rng(segments + int(10 * length))
    state = beam_state(model, strains, length, rng)
    groups = torque_groups(model)
    bias = bias_torque(model, state, BASES[base])
    # smooth random actuation of the size of the bias torques of each kind
    X = model.beams["rod"].joint_abscissae
    tau = smooth_field(rng, X, length, groups.max() + 1, 1.0).ravel()
    for g in range(groups.max() + 1):
        tau[groups == g] *= np.abs(bias[groups == g]).max()
    check(model, state, BASES[base], tau)


# --------------------------------------------------------------------------------------------
# Ball-joint chains of rigid bodies
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("gravity", [True, False], ids=["gravity", "no-gravity"])
@pytest.mark.parametrize("base", list(BASES))
@pytest.mark.parametrize("link", [0.1, 0.01])
@pytest.mark.parametrize("bodies", [6, 12, 24, 48, 100, 200])
def test_ball_chain_round_trip(bodies, link, base, gravity):
    model = ball_chain(bodies, link, gravity)
    rng = np.random.default_rng(bodies)
    state = ball_state(model, link, rng)
    bias = bias_torque(model, state, BASES[base])
    tau = rng.normal(size=model.nv) * np.abs(bias).max()
    check(model, state, BASES[base], tau)


def test_zero_velocity_round_trip_long_chain():
    """At rest (no velocity terms) only gravity and the torques drive the chain: the longest
    chain at the smaller scale, free-floating."""
    model = ball_chain(200, 0.01, True)
    rng = np.random.default_rng(3)
    state = ball_state(model, 0.01, rng, moving=False)
    bias = bias_torque(model, state, None)
    check(model, state, None, rng.normal(size=model.nv) * np.abs(bias).max())
