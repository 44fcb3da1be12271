"""Headless Debian Chromium driven by playwright, for the viewer tests: the system browser
(/usr/bin/chromium, nothing downloaded), a fresh profile, no network of its own. Where the
browser cannot be had the test fails, saying so (the README's test command installs it)."""

import contextlib
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
VIEWPORT = {"width": 1024, "height": 768}
#: the CI artifacts folder (screenshots), out/ci-artifacts at the repository's root
ARTIFACTS = Path(__file__).resolve().parents[2] / "out" / "ci-artifacts"


@contextlib.contextmanager
def chromium_page():
    """A new page of a headless Chromium (fresh user-data folder); fails the test when the
    browser or playwright is missing."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.fail("the viewer tests need playwright (pip install -e '.[test]')")
    if not (os.access(CHROMIUM, os.X_OK) or shutil.which("chromium")):
        pytest.fail(f"no Chromium at {CHROMIUM}: install Debian's chromium package "
                    "(apt-get install chromium); the README's test command does")
    executable = CHROMIUM if os.access(CHROMIUM, os.X_OK) else shutil.which("chromium")
    with sync_playwright() as playwright, tempfile.TemporaryDirectory() as profile:
        try:
            context = playwright.chromium.launch_persistent_context(
                profile, executable_path=executable, args=ARGS, headless=True,
                viewport=VIEWPORT)
        except Exception as error:  # noqa: BLE001 (any launch failure is the same failure)
            pytest.fail(f"Chromium ({executable}) could not be started: {error}")
        try:
            yield context.new_page()
        finally:
            context.close()


def screenshot(page, path):
    """The page's screenshot written to ``path`` and read back as an (h, w, 3) uint8 array."""
    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(path))
    return np.asarray(Image.open(path).convert("RGB"))


def settled_screenshot(page, path, unlike=None, timeout=60.0):
    """A screenshot (as :func:`screenshot`) once the page has stopped changing (two shots 0.5 s
    apart alike) and, if ``unlike`` (an image) is given, differs from it: the browser has
    drawn what it was last sent. Fails the test after ``timeout`` s."""
    start, previous = time.monotonic(), None
    while time.monotonic() - start < timeout:
        image = screenshot(page, path)
        if previous is not None and np.array_equal(image, previous) and (
                unlike is None or not np.array_equal(image, unlike)):
            return image
        previous = image
        time.sleep(0.5)
    pytest.fail(f"the page did not settle{'' if unlike is None else ' on a new view'} within "
                f"{timeout:g} s")


def project(points, position, wxyz, fov, width, height):
    """Pixel coordinates (n, 2) of world points (n, 3) seen by a pinhole camera at
    ``position`` with orientation ``wxyz`` (camera to world, OpenCV axes: z forward, y down)
    and vertical field of view ``fov`` (rad) on a width x height image; and their depths (n,)."""
    w, x, y, z = wxyz
    rotation = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    camera = (np.asarray(points) - position) @ rotation     # rows: R^T (p - c)
    focal = 0.5 * height / np.tan(0.5 * fov)
    pixels = focal * camera[:, :2] / camera[:, 2:3] + (0.5 * width, 0.5 * height)
    return pixels, camera[:, 2]
