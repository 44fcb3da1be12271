"""The shipped model files of the paper's two applications, and of the MAV under its hover
controller, give the Python scenarios' runs (the same command-line defaults) to 1e-10, on
short durations."""

import numpy as np

from softloco.io.modelfile import load_model_file
from softloco.scenarios import dead_fish_kvs, mav_hovering
from softloco.scenarios.files import scenario_file
from softloco.scenarios.mav_control import HoverControl

SERIES = ("base_pose", "base_twist", "q", "dq", "ddq", "joint_torque", "body_wrench")


def assert_same_run(trajectory, reference, rtol=1e-10):
    """Every series and load report of ``trajectory`` within ``rtol`` of ``reference``'s
    largest entry."""
    assert np.array_equal(trajectory.time, reference.time)
    pairs = [(getattr(trajectory, name), getattr(reference, name), name) for name in SERIES]
    pairs += [(trajectory.load_reports[name], array, name)
              for name, array in reference.load_reports.items()]
    assert sorted(trajectory.load_reports) == sorted(reference.load_reports)
    for got, expected, name in pairs:
        scale = max(np.abs(expected).max(), 1e-300)
        assert np.abs(got - expected).max() <= rtol * scale, name


def test_mav_file_is_the_calibrated_scenario():
    duration = 0.02
    reference = mav_hovering.run("calibrated", duration=duration, atol=1e-8, progress=False)
    samples = len(reference.trajectory)
    trajectory = load_model_file(scenario_file("mav-hovering")).simulate(
        duration=duration, samples=samples, progress=False)
    assert trajectory.statistics.steps == reference.trajectory.statistics.steps
    assert_same_run(trajectory, reference.trajectory)


def test_fish_file_is_the_scenario():
    duration = 0.01
    reference = dead_fish_kvs.run(duration=duration, samples_per_period=1000, progress=False)
    samples = len(reference.trajectory)
    trajectory = load_model_file(scenario_file("dead-fish-kvs")).simulate(
        duration=duration, samples=samples, progress=False)
    assert trajectory.statistics.steps == reference.trajectory.statistics.steps
    assert_same_run(trajectory, reference.trajectory)


def test_controlled_mav_file_is_the_hover_controller_scenario():
    """The shipped controlled MAV (its WingbeatControl in [motions]) against the Python run of
    the 'controlled' parameters under HoverControl's defaults, through the ramp and half a
    cycle of controlled flight."""
    duration = 0.06
    reference = mav_hovering.run("controlled", duration=duration, atol=1e-8, progress=False,
                                 control=HoverControl())
    samples = len(reference.trajectory)
    trajectory = load_model_file(scenario_file("mav-hovering-controlled")).simulate(
        duration=duration, samples=samples, progress=False)
    assert trajectory.statistics.steps == reference.trajectory.statistics.steps
    assert_same_run(trajectory, reference.trajectory)
