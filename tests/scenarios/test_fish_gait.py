"""The dead fish's Karman-gait metric (dead_fish_kvs.karman_gait) on nose motions of known
frequency and excursion."""

import math

import numpy as np
import pytest

from softloco.scenarios import dead_fish_kvs as fish

P = fish.FishParameters()
TIME = np.linspace(0.0, 5 * 2 * math.pi / P.passage_frequency, 401)


def nose(y):
    return np.column_stack((np.zeros_like(y), y, np.zeros_like(y)))


def test_oscillation_at_the_passage_frequency_between_the_rows_is_the_gait():
    """y = 20 mm sin(omega_s t): locked (frequency ratio 1 within the spectrum's resolution),
    most of the lateral power at omega_s, between the rows at +-35 mm: the Karman gait."""
    m = fish.karman_gait(P, TIME, nose(0.02 * np.sin(P.passage_frequency * TIME)), 0.0)
    assert m["gait_frequency_ratio"] == pytest.approx(1.0, abs=0.02)
    assert m["gait_power_share_at_passage"] > 0.99
    assert m["gait_nose_wander_m"] == pytest.approx(0.02, rel=1e-3)
    assert m["gait_locked"] and m["gait_between_rows"] and m["karman_gait"]


def test_slow_wide_wandering_is_not_the_gait():
    """The model's default run today: a wander at about 3 rad/s reaching 0.1 m off the
    centreline, with a small ripple at omega_s: neither locked nor between the rows."""
    y = 0.1 * np.sin(3.0 * TIME) + 0.005 * np.sin(P.passage_frequency * TIME)
    m = fish.karman_gait(P, TIME, nose(y), 0.145)
    assert m["gait_lateral_frequency_rad_s"] == pytest.approx(3.0, rel=0.25)
    assert m["gait_encounter_frequency_rad_s"] == pytest.approx(
        2 * math.pi * (P.vortex_speed + 0.145) / P.spacing)
    assert m["gait_power_share_at_passage"] < 0.1
    assert not (m["gait_locked"] or m["gait_between_rows"] or m["karman_gait"])
