"""MP4 writing and read-back."""

from __future__ import annotations

import numpy as np
import pytest

from evakit.errors import RenderError
from evakit.render.video import read_frames, read_video_info, sha256_of, write_mp4


def _frames(n=5, w=96, h=72):
    # smooth colour ramps (what renders look like), shifted a little every frame
    y, x = np.mgrid[0:h, 0:w]
    base = np.stack([x * 255 // w, y * 255 // h, (x + y) * 127 // (w + h)], -1).astype(np.uint8)
    return [np.roll(base, 4 * i, axis=1) for i in range(n)]


def test_mp4_has_the_frames_size_and_rate(tmp_path):
    frames = _frames()
    n = write_mp4(iter(frames), tmp_path / "a.mp4", fps=12.0, poster=tmp_path / "a.png",
                  poster_frame=2)
    assert n == 5
    info = read_video_info(tmp_path / "a.mp4")
    assert (info.frames, info.width, info.height) == (5, 96, 72)
    assert info.fps == pytest.approx(12.0)
    import imageio.v3 as iio

    assert np.array_equal(iio.imread(tmp_path / "a.png"), frames[2])
    back = read_frames(tmp_path / "a.mp4")
    # H.264 at crf 18 is lossy but close to the input
    assert np.abs(back.astype(int) - np.stack(frames).astype(int)).mean() < 4


def test_same_frames_give_the_same_bytes(tmp_path):
    write_mp4(iter(_frames()), tmp_path / "a.mp4", fps=10)
    write_mp4(iter(_frames()), tmp_path / "b.mp4", fps=10)
    assert sha256_of(tmp_path / "a.mp4") == sha256_of(tmp_path / "b.mp4")


def test_odd_size_is_refused(tmp_path):
    with pytest.raises(RenderError, match="even"):
        write_mp4(iter(_frames(w=95)), tmp_path / "a.mp4", fps=10)


def test_no_frames_is_an_error(tmp_path):
    with pytest.raises(RenderError, match="no frames"):
        write_mp4(iter([]), tmp_path / "a.mp4", fps=10)
