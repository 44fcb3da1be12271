"""softloco animate: an MP4 of any result, read back by ffmpeg itself (imageio-ffmpeg), with the
frame count and duration asked for; a GIF where ffmpeg is missing."""

import imageio_ffmpeg
import numpy as np
from PIL import Image

from softloco.cli import main
from softloco.viz import animation


def test_animate_writes_a_playable_mp4(short_result, tmp_path, capsys):
    out = tmp_path / "swimmer.mp4"
    assert main(["animate", str(short_result), "--out", str(out), "--frames", "9",
                 "--fps", "6"]) == 0
    assert str(out) in capsys.readouterr().out
    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(out))
    assert frames == 9
    np.testing.assert_allclose(seconds, 9 / 6, atol=1 / 6)
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    first = np.frombuffer(next(reader), dtype=np.uint8).reshape(meta["size"][1], meta["size"][0], 3)
    assert first.std() > 1.0        # a picture, not a blank frame


def test_animate_overwrites_an_earlier_animation(short_result, tmp_path):
    out = tmp_path / "swimmer.mp4"
    for frames in (3, 4):           # '--out' names a file here: an existing one is replaced
        assert main(["animate", str(short_result), "--out", str(out), "--frames", str(frames)]) == 0
        assert imageio_ffmpeg.count_frames_and_secs(str(out))[0] == frames


def test_without_ffmpeg_a_gif(short_result, tmp_path, monkeypatch):
    monkeypatch.setattr(animation, "_ffmpeg_available", lambda: False)
    assert main(["animate", str(short_result), "--out", str(tmp_path / "a.mp4"),
                 "--frames", "5"]) == 0
    with Image.open(tmp_path / "a.gif") as gif:
        assert gif.n_frames == 5
