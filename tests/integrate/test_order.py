"""Order of accuracy of each integrator, fitted from a log-log slope against exact solutions."""

import numpy as np
import pytest

import softloco
from softloco.integrate.tableaus import ORDERS
from tests.integrate.systems import (
    OSC_AMPLITUDE,
    oscillator_exact,
    symmetric_top,
    top_exact,
    top_state,
    two_mass_oscillator,
)

DURATION = 2.0
# steps per run (top, oscillator), in each method's asymptotic range and above round-off
STEPS = {"rk4": ((40, 80, 160), (160, 320, 640)), "dopri5": ((40, 80, 160), (160, 320, 640)),
         "radau": ((40, 80, 160), (160, 320, 640)), "dop853": ((18, 27, 40), (24, 36, 54)),
         "verlet": ((400, 800, 1600), (160, 320, 640))}


def fitted_order(errors, steps):
    """Slope of -log(error) against log(steps) (least squares)."""
    return -np.polyfit(np.log(steps), np.log(errors), 1)[0]


def top_error(method, n):
    model, state = symmetric_top(), top_state()
    trajectory = softloco.simulate(model, state, DURATION, method=method, dt=DURATION / n,
                                   adaptive=False, samples=2)
    pose, twist = top_exact(state, DURATION)
    return max(np.abs(trajectory.base_pose[-1] - pose).max(),
               np.abs(trajectory.base_twist[-1] - twist).max())


def oscillator_error(method, n):
    model = two_mass_oscillator()
    state = softloco.State(np.eye(4), np.zeros(6), np.array([OSC_AMPLITUDE]), np.zeros(1))
    trajectory = softloco.simulate(model, state, DURATION, method=method, dt=DURATION / n,
                                   adaptive=False, samples=2)
    q, dq, base_x = oscillator_exact(DURATION)
    return max(abs(trajectory.q[-1, 0] - q), abs(trajectory.dq[-1, 0] - dq) / 10.0,
               abs(trajectory.base_pose[-1, 0, 3] - base_x))


@pytest.mark.parametrize("method", sorted(ORDERS))
@pytest.mark.parametrize("problem", [0, 1], ids=["top", "oscillator"])
def test_order_of_accuracy(method, problem):
    """Free symmetric top on SE(3) (closed-form motion) and a free-floating two-mass spring:
    the global error at t = 2 s falls like dt^p with p within 0.3 of the method's order."""
    steps = np.array(STEPS[method][problem])
    error = (top_error, oscillator_error)[problem]
    errors = np.array([error(method, n) for n in steps])
    assert errors[-1] > 1e-13, "errors at round-off level: the fit would be meaningless"
    assert abs(fitted_order(errors, steps) - ORDERS[method]) < 0.3, errors
