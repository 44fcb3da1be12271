"""The viewer's timeline without a browser: a run is shown at its last sample at or before the
time asked; 'play' advances the time at the speed asked, and stops at the end or loops; several
runs stand side by side, 1.5 model sizes apart."""

import time

import numpy as np

from softloco.dynamics.kinematics import forward_kinematics
from softloco.io.results import load_result
from softloco.viz.viewer import Viewer, default_speed, load_scenes


def test_a_time_between_samples_shows_the_sample_before(short_result):
    trajectory = load_result(short_result)
    with Viewer(load_scenes(short_result), port=0) as viewer:
        for k in (0, 4, len(trajectory) - 1):
            t = trajectory.time[k] + 0.4 * (trajectory.time[1] - trajectory.time[0])
            pose = forward_kinematics(trajectory.model, trajectory.state(k)).body_pose
            np.testing.assert_allclose(viewer.body_positions(t)["run0/hub"],
                                       pose[trajectory.model.body_index("hub"), :3, 3],
                                       atol=1e-12)


def test_play_advances_at_the_speed_and_stops_at_the_end(short_result):
    scenes = load_scenes(short_result)
    assert default_speed(scenes) == 0.01           # the 0.1 s run in 10 s
    with Viewer(scenes, port=0, speed=0.05) as viewer:
        viewer.loop.value = False
        start = time.monotonic()
        viewer.playing.value = True
        time.sleep(0.5)
        shown, elapsed = viewer.time, time.monotonic() - start
        assert 0.0 < shown <= 0.05 * elapsed + 1e-9
        assert viewer.slider.value == viewer.time
        deadline = time.monotonic() + 20.0
        while viewer.playing.value and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not viewer.playing.value and viewer.time == viewer.end == 0.1


def test_with_loop_the_time_starts_again(short_result):
    with Viewer(load_scenes(short_result), port=0, speed=1.0) as viewer:
        viewer.playing.value = True
        time.sleep(1.0)                 # ten times the run
        assert viewer.playing.value and 0.0 <= viewer.time <= viewer.end


def test_runs_stand_side_by_side(short_result):
    scenes = load_scenes([short_result, short_result])
    with Viewer(scenes, port=0) as viewer:
        step = 1.5 * scenes[0].size()
        np.testing.assert_allclose(viewer.offsets, [[0, 0, 0], [0, step, 0]])
        positions = viewer.body_positions()
        np.testing.assert_allclose(positions["run1/head"] - positions["run0/head"], [0, step, 0],
                                   atol=1e-15)
        assert viewer.node_count() == 8
