"""The continuum snake (softloco.scenarios.continuum_snake): its metric against a closed form
and the shipped model file's first second on the ground.

References: for a centre of mass moving at a constant velocity V along z with a lateral
oscillation, PyElastica's projected mean forward velocity is V and the lateral one zero; at
rest on the ground the snake's contact carries its weight; its muscle wave, once in, moves it.
"""

import json
import math

import numpy as np
import pytest

from softloco.cli import main
from softloco.scenarios import continuum_snake as snake


def test_projected_velocity_of_a_steady_crawl_is_its_speed():
    t = np.arange(0.0, 22.02, 1.0 / 60.0)
    V, amplitude, omega = 0.0123, 0.02, math.pi
    position = np.stack([amplitude * np.sin(omega * t), np.zeros_like(t), V * t], axis=1)
    velocity = np.stack([amplitude * omega * np.cos(omega * t), np.zeros_like(t),
                         np.full_like(t, V)], axis=1)
    _, lateral, forward_mean, lateral_mean = snake.projected_velocity(t, position, velocity,
                                                                      2.0)
    assert forward_mean == pytest.approx(V, rel=1e-4)
    assert abs(lateral_mean) < 1e-4 * V
    np.testing.assert_allclose(lateral[:, 0], velocity[:, 0], atol=1e-3 * V)


def test_shipped_snake_holds_its_weight_and_starts_to_crawl():
    run = snake.run(duration=1.0, samples=11)
    assert run.trajectory.status == "completed"
    model, trajectory = run.spec.model, run.trajectory
    weight = model.total_mass * 9.80665
    normal = trajectory.load_reports["snake.normal_force"]
    np.testing.assert_allclose(normal, weight, rtol=2e-2)
    # the muscle wave bends the body in the ground's plane: it moves laterally and stays down
    assert np.ptp(run.com_position[:, 0]) > 1e-3
    assert np.ptp(run.com_position[:, 1]) < 1e-4


def test_a_run_shorter_than_the_post_processing_keeps_its_outputs(tmp_path, capsys):
    """0.2 s (a tenth of a period): the command completes with the result file, the metrics
    (the mean velocities None) and the top views; only the projected-velocity plot is left out."""
    assert main(["run", "continuum-snake", "--periods", "0.1", "--no-animation",
                 "--out", str(tmp_path)]) == 0
    assert "error" not in capsys.readouterr().err
    written = {path.name for path in tmp_path.iterdir()}
    assert {"continuum_snake.h5", "continuum_snake_metrics.json",
            "continuum_snake_snapshots.png"} <= written
    assert "continuum_snake_velocity.png" not in written
    metrics = json.loads((tmp_path / "continuum_snake_metrics.json").read_text())
    assert metrics["mean_forward_velocity_m_s"] is None
    assert metrics["duration_s"] == pytest.approx(0.2)
