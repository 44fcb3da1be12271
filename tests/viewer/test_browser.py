"""The viewer in a real browser: a short run served by softloco.viz.view, opened in headless
Chromium. The scene reports its nodes and the poses of its bodies; projected through the
browser's own camera, every body lands on pixels that differ from the same view with the model
hidden; with 'follow the base' the browser's camera looks at the base. The screenshot is kept
in out/ci-artifacts/viewer.png."""

import socket
import time

import numpy as np
import pytest

from softloco.dynamics.kinematics import forward_kinematics
from softloco.io.results import load_result
from softloco.viz.viewer import view
from tests.viewer.browser import ARTIFACTS, chromium_page, project, settled_screenshot


def _wait(condition, timeout=60.0, what="the condition"):
    start = time.monotonic()
    while not condition():
        if time.monotonic() - start > timeout:
            pytest.fail(f"{what} did not happen within {timeout:g} s")
        time.sleep(0.2)


def test_the_browser_draws_the_bodies_where_the_scene_puts_them(short_result, capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        busy = taken.getsockname()[1]
        viewer = view(short_result, port=busy, block=False)
        try:
            assert viewer.port != busy
            out = capsys.readouterr().out
            assert f"port {busy} is in use" in out and f":{viewer.port}" in out
            _check_in_browser(viewer, short_result)
        finally:
            viewer.close()


def _check_in_browser(viewer, path):
    trajectory = load_result(path)
    # the scene: head and hub as solids, the tail as a tube, the stream as arrows
    assert viewer.node_count() == 4
    last = trajectory.time[-1]
    viewer.show(last)
    poses = forward_kinematics(trajectory.model, trajectory.state(len(trajectory) - 1)).body_pose
    positions = viewer.body_positions()
    for name in ("head", "hub"):
        np.testing.assert_allclose(positions[f"run0/{name}"],
                                   poses[trajectory.model.body_index(name), :3, 3], atol=1e-12)
    with chromium_page() as page:
        page.goto(f"http://localhost:{viewer.port}")
        _wait(lambda: viewer.server.get_clients(), what="the browser's connection")
        client = next(iter(viewer.server.get_clients().values()))
        _wait(lambda: client.camera.image_width > 0, what="the browser's camera report")
        first = settled_screenshot(page, ARTIFACTS / "viewer.png")
        viewer.set_visible(False)
        viewer.server.flush()
        empty = settled_screenshot(page, ARTIFACTS / "viewer-empty.png", unlike=first)
        viewer.set_visible(True)
        viewer.server.flush()
        drawn = settled_screenshot(page, ARTIFACTS / "viewer.png", unlike=empty)
        camera = client.camera
        pixels, depth = project(np.array(list(positions.values())), camera.position,
                                camera.wxyz, camera.fov, camera.image_width,
                                camera.image_height)
        _check_follow(viewer, client, trajectory)
    assert np.all(depth > 0), "the bodies are behind the camera"
    scale = drawn.shape[1] / camera.image_width
    changed = np.abs(drawn.astype(int) - empty.astype(int)).sum(axis=2) > 30
    for (u, v), name in zip(pixels * scale, positions, strict=True):
        u, v = int(round(u)), int(round(v))
        assert 0 <= u < drawn.shape[1] and 0 <= v < drawn.shape[0], f"{name} is off screen"
        patch = changed[max(v - 3, 0):v + 4, max(u - 3, 0):u + 4]
        assert patch.mean() > 0.5, f"{name} is not drawn at pixel ({u}, {v})"
    assert changed.mean() > 0.002, "the model covers almost nothing of the view"


def _check_follow(viewer, client, trajectory):
    """'follow the base': the browser's camera looks at the base, keeping its offset."""
    offset = client.camera.position - client.camera.look_at
    viewer.follow.value = True
    k = len(trajectory) // 2
    viewer.show(trajectory.time[k])
    base = trajectory.base_pose[k, :3, 3]
    _wait(lambda: np.allclose(client.camera.look_at, base, rtol=0.0, atol=1e-6),
          what="the camera's move onto the base")
    np.testing.assert_allclose(client.camera.position - client.camera.look_at, offset, atol=1e-6)


def test_without_the_browser_the_test_fails_saying_what_to_install(monkeypatch):
    from tests.viewer import browser

    monkeypatch.setattr(browser, "CHROMIUM", "/nonexistent/chromium")
    monkeypatch.setattr(browser.shutil, "which", lambda name: None)
    with pytest.raises(pytest.fail.Exception, match="install Debian's chromium package"):
        with browser.chromium_page():
            pass
