"""Round trip through the forward and inverse dynamics with multi-DoF joints at realistic sizes.

The reference is the inverse dynamics itself: with every joint acceleration imposed, the mixed
algorithm never forms a joint-space inertia ``D = S^T M^A S``, its inverse or the reduction
``M^A - U D^-1 U^T`` (the articulated inertias are plain sums of body inertias; only the
free base's 6x6 composite inertia is inverted). It is the recursive Newton-Euler algorithm, a
computation independent of the forward pass's articulated-body reduction, which is what loses
digits with multi-DoF joints in long chains unless its inertias stay exactly symmetric
(docs/design.md). So: forward dynamics with torques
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
* the transmitted wrench seen through the joint basis (``transmitted_scale``):
  ``|b_lin| |F| + |b_ang| (|C| + R |F|)`` for the wrench (F, C) the joint transmits and the
  extent R of the system. Each torque is the projection ``S^T f`` of that wrench, whose other
  components (a Reissner beam's stretch and shear forces; an inextensible beam's constraint
  forces; a twist torque 25 times smaller than the bending moments) and the moves of wrenches
  over the arms between bodies set the rounding floor of any recursive evaluation. Measured:
  iterating the forward solution to convergence (correcting it by the forward dynamics of the
  residual) does not lower the round-trip error below ~1e-12 of this scale, and without the
  ``R |F|`` term the floor of a 0.4 m, 64-segment Reissner beam is 2e-11 of the bending torques,
  for a dense solve as much as for the forward dynamics.

States are smooth (``beam_state``); the random torques are those of the inverse dynamics of
moderate random accelerations. A strain field jumping at random from joint to joint, or torques
of the size of the largest bias at every joint, give the light distal bodies accelerations of
1e9 /s^2 and more, and a round trip that no method, a dense solve included, keeps to 1e-11.

Before that fix 184 of the 210 cases fail (1e-9 .. O(1), and
ZeroDivisionError from 48 ball joints on); those that pass are the 8-segment (Reissner and
4 m inextensible Reissner) beams and the chains of 6 and some of 12 balls.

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
    strain_magnitude,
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
    sources = (tau, bias.joint_torque, transmitted_scale(model, inverse.body_wrench, inverse.body_pose))
    torque_error = grouped_error(inverse.joint_torque, tau, sources, torque_groups(model))
    if base is not None:
        return torque_error, 0.0
    base_error = (np.linalg.norm(inverse.base_acceleration - forward.base_acceleration)
                  / np.linalg.norm(forward.base_acceleration))
    return torque_error, base_error


def inverse_torque(model, state, base, ddq):
    kwargs = {} if base is None else {"base_acceleration": base}
    return softloco.inverse_dynamics(model, state, joint_acceleration=ddq, **kwargs).joint_torque


def check(model, state, base, ddq, zero_torque=True):
    """Zero torques (the motion that the beam's elasticity, gravity and the velocities drive),
    then the random nonzero torques that produce the random accelerations ``ddq``: both round
    trips within TOL.

    Random torques of the size of the largest bias at every joint would give the light distal
    bodies accelerations ~1e9 times larger than the others and measure nothing but that;
    torques made by the inverse dynamics of moderate random accelerations are the ones a
    controller commands.
    """
    torques = [inverse_torque(model, state, base, ddq)]
    if zero_torque:
        torques.insert(0, np.zeros(model.nv))
    for tau in torques:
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
    # smooth random strain accelerations, 10/s^2 times the strains
    ddq = smooth_field(rng, model.beams["rod"].joint_abscissae, length,
                       model.joint_dof[1], 10.0 * strain_magnitude(strains, length)).ravel()
    check(model, state, BASES[base], ddq)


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
    check(model, state, BASES[base], rng.normal(size=model.nv))


@pytest.mark.parametrize("base", list(BASES))
def test_chain_at_rest(base):
    """At rest (no velocity terms) only gravity and the torques drive the longest chain, at the
    smaller scale. Free-floating with zero torques it falls as a whole (every torque zero to
    round-off: nothing to measure), so only the random torques are checked there."""
    model = ball_chain(200, 0.01, True)
    rng = np.random.default_rng(3)
    state = ball_state(model, 0.01, rng, moving=False)
    check(model, state, BASES[base], rng.normal(size=model.nv), zero_torque=base == "clamped")
