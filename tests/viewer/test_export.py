"""softloco view --export: one HTML page that plays the run offline. The page is opened from
disk in headless Chromium with every network request refused and recorded: it asks for
nothing but itself, and it draws; its inline recording holds one pose update per frame."""

import base64
import re
import time

import msgspec
import numpy as np
import zstandard

from softloco.cli import main
from softloco.io.results import load_result
from tests.viewer.browser import ARTIFACTS, chromium_page, screenshot


def _recording(page_text):
    """The viser recording inlined in an exported page: its msgpack payload as a dict."""
    data = re.search(r'window.__VISER_EMBED_DATA__="([A-Za-z0-9+/=]+)"', page_text).group(1)
    raw = base64.b64decode(data)
    inner = zstandard.ZstdDecompressor().decompress(raw[8:], max_output_size=int.from_bytes(
        raw[:8], "little"))
    length = int.from_bytes(inner[:8], "little")
    return msgspec.msgpack.decode(inner[8:8 + length])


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
    requests = []
    with chromium_page() as page:
        def refuse(route):
            requests.append(route.request.url)
            if route.request.url.startswith(("file:", "data:", "blob:")):
                route.continue_()
            else:
                route.abort()

        page.route("**/*", refuse)
        page.goto(target.as_uri())
        page.wait_for_selector("canvas", timeout=60_000)
        time.sleep(3.0)
        image = screenshot(page, ARTIFACTS / "viewer-export.png")
    outside = [url for url in requests if not url.startswith(("file:", "data:", "blob:"))]
    assert not outside, f"the exported page fetched {outside}"
    centre = image[image.shape[0] // 4: 3 * image.shape[0] // 4,
                   image.shape[1] // 4: 3 * image.shape[1] // 4].reshape(-1, 3)
    assert len(np.unique(centre, axis=0)) > 20, "the exported page shows an empty view"


def test_a_folder_export_holds_index_html(short_result, tmp_path):
    assert main(["view", str(short_result), "--export", str(tmp_path / "page")]) == 0
    assert "__VISER_EMBED_DATA__" in (tmp_path / "page" / "index.html").read_text()
