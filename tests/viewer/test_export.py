"""softloco view --export: one HTML page that plays the run offline. The page is opened from
disk in headless Chromium with every network request refused and recorded: it asks for
nothing but itself, and it draws the model (against the same page with the model hidden); its
inline recording lasts the run's duration over the speed and moves the bodies at every
frame."""

import base64
import re

import msgspec
import numpy as np
import pytest
import zstandard

from softloco.cli import main
from softloco.io.results import load_result
from softloco.viz.viewer import Viewer, load_scenes
from tests.viewer.browser import ARTIFACTS, VIEWPORT, chromium_page, settled_screenshot


def _recording(page_text):
    """The viser recording inlined in an exported page: its msgpack payload as a dict."""
    data = re.search(r'window.__VISER_EMBED_DATA__="([A-Za-z0-9+/=]+)"', page_text).group(1)
    raw = base64.b64decode(data)
    inner = zstandard.ZstdDecompressor().decompress(raw[8:], max_output_size=int.from_bytes(
        raw[:8], "little"))
    length = int.from_bytes(inner[:8], "little")
    return msgspec.msgpack.decode(inner[8:8 + length])


def _pause(page):
    """Click the player's play / pause button, the first of the bottom bar (the page then
    settles: the scene stops moving once it has faded in)."""
    buttons = page.locator("button")
    for k in range(buttons.count()):
        box = buttons.nth(k).bounding_box()
        if box and box["y"] > VIEWPORT["height"] - 80 and box["x"] < 80:
            buttons.nth(k).click()
            return
    pytest.fail("the exported page shows no player")


def test_the_export_plays_offline(short_result, tmp_path, capsys):
    target = tmp_path / "shared" / "swimmer.html"
    assert main(["view", str(short_result), "--export", str(target), "--speed", "0.01"]) == 0
    assert str(target) in capsys.readouterr().out
    text = target.read_text(encoding="utf-8")
    recording = _recording(text)
    trajectory = load_result(short_result)
    # at 0.01 simulated s per s the 0.1 s run lasts 10 s, then 1 s of rest at the end
    np.testing.assert_allclose(recording["durationSeconds"], trajectory.time[-1] / 0.01 + 1.0,
                               rtol=1e-12)
    stamps = sorted({t for t, message in recording["messages"]
                     if message.get("type") == "SetPositionMessage"
                     and message.get("name", "").endswith("/head")})
    assert len(stamps) >= len(trajectory) - 1
    empty = tmp_path / "empty.html"             # the same page, the model hidden
    with Viewer(load_scenes(short_result), port=0, speed=0.01) as viewer:
        viewer.set_visible(False)
        empty.write_text(viewer.recording(0.01), encoding="utf-8")
    requests = []
    images = {}
    with chromium_page() as page:
        def refuse(route):
            requests.append(route.request.url)
            if route.request.url.startswith(("file:", "data:", "blob:")):
                route.continue_()
            else:
                route.abort()

        page.route("**/*", refuse)
        page.on("websocket", lambda socket: requests.append(socket.url))
        for name, page_path in (("drawn", target), ("empty", empty)):
            page.goto(page_path.as_uri())
            page.wait_for_selector("canvas", timeout=60_000)
            _pause(page)
            images[name] = settled_screenshot(page, ARTIFACTS / f"viewer-export-{name}.png")
    outside = [url for url in requests if not url.startswith(("file:", "data:", "blob:"))]
    assert not outside, f"the exported page fetched {outside}"
    changed = np.abs(images["drawn"].astype(int) - images["empty"].astype(int)).sum(axis=2) > 30
    assert changed.mean() > 0.002, "the exported page does not draw the model"


def test_a_folder_export_holds_index_html(short_result, tmp_path):
    assert main(["view", str(short_result), "--export", str(tmp_path / "page")]) == 0
    assert "__VISER_EMBED_DATA__" in (tmp_path / "page" / "index.html").read_text()
