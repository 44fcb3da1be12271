"""Writing animations: MP4 through the ffmpeg that the ``imageio-ffmpeg`` package ships (or an
ffmpeg on the PATH), otherwise an animated GIF (Pillow, which Matplotlib depends on, so a GIF
can always be written)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation  # noqa: E402


def save_figure(fig, path):
    """Write ``fig`` to ``path`` (PNG at 120 dpi, the resolution of every softloco figure) and
    close it; returns ``path``."""
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def frame_samples(samples, frames):
    """Indices of at most ``frames`` evenly spaced samples among ``samples``."""
    return np.linspace(0, samples - 1, min(frames, samples)).astype(int)


def _ffmpeg_available():
    """Whether Matplotlib can write MP4: pointed at imageio-ffmpeg's binary when installed."""
    try:
        import imageio_ffmpeg

        matplotlib.rcParams["animation.ffmpeg_path"] = imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError):     # not installed, or no binary for this platform
        pass
    return animation.writers.is_available("ffmpeg")


def save_animation(fig, update, frames, path, fps=20):
    """Render ``update(k)`` for k in range(frames) on ``fig`` to ``path``; the suffix is
    replaced by .mp4 or .gif according to the writer available; closes ``fig``. Returns the path
    written."""
    path = Path(path)
    if _ffmpeg_available():
        path, writer = path.with_suffix(".mp4"), animation.FFMpegWriter(fps=fps)
    else:
        path, writer = path.with_suffix(".gif"), animation.PillowWriter(fps=fps)
    try:
        animation.FuncAnimation(fig, update, frames=frames, blit=False).save(path, writer=writer, dpi=90)
    finally:
        plt.close(fig)
    return path
