"""H.264 MP4 writing (imageio-ffmpeg's bundled ffmpeg), posters, read-back.

Videos are yuv420p H.264 (plays everywhere, including browsers and survey tools), encoded with
one x264 thread and bit-exact flags so the same frames give the same file bytes (the sha256 in
``stimuli.csv`` is then a check that a stimulus is the one rendered).
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from evakit.errors import RenderError


@dataclass(frozen=True)
class VideoInfo:
    """What a video file holds."""

    frames: int
    fps: float
    width: int
    height: int


def write_mp4(
    frames: Iterable[np.ndarray],
    path: str | Path,
    *,
    fps: float,
    crf: int = 18,
    poster: str | Path | None = None,
    poster_frame: int = 0,
) -> int:
    """Encode RGB frames to an H.264 MP4.

    Parameters
    ----------
    frames : iterable of ndarray, uint8 (height, width, 3)
        The frames, all the same size; width and height must be even (yuv420p).
    path : str or Path
        Output ``.mp4``.
    fps : float
        Frame rate.
    crf : int, default 18
        x264 quality (lower is better; 18 is visually lossless).
    poster : str or Path, optional
        Also write frame ``poster_frame`` as a PNG here.
    poster_frame : int, default 0
        Which frame becomes the poster (clipped to the last frame).

    Returns
    -------
    int
        Number of frames written.
    """
    import imageio.v2 as imageio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    n = 0
    last = None
    writer = None
    try:
        for frame in frames:
            if writer is None:
                h, w = frame.shape[:2]
                if h % 2 or w % 2:
                    raise RenderError(f"video size {w}x{h} must be even (H.264 yuv420p)",
                                      bad_input=True)
                writer = imageio.get_writer(
                    str(path), format="FFMPEG", mode="I", fps=fps, codec="libx264",
                    pixelformat="yuv420p", macro_block_size=1, ffmpeg_log_level="error",
                    output_params=["-crf", str(crf), "-threads", "1", "-flags", "+bitexact",
                                   "-fflags", "+bitexact", "-map_metadata", "-1"],
                )
            writer.append_data(np.ascontiguousarray(frame, dtype=np.uint8))
            if poster is not None and n <= poster_frame:
                last = frame
            n += 1
    finally:
        if writer is not None:
            writer.close()
    if n == 0:
        raise RenderError(f"{path}: no frames to write")
    if poster is not None:
        write_png(last, poster)
    return n


def write_png(image: np.ndarray, path: str | Path) -> None:
    """Write an RGB image as PNG."""
    import imageio.v3 as iio

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    iio.imwrite(str(path), np.asarray(image, dtype=np.uint8))


def read_video_info(path: str | Path) -> VideoInfo:
    """Frame count (decoded, not the container's estimate), fps and size of a video."""
    import imageio.v2 as imageio

    path = Path(path)
    if not path.is_file():
        raise RenderError(f"{path}: video not found", bad_input=True)
    reader = imageio.get_reader(str(path), format="FFMPEG")
    try:
        meta = reader.get_meta_data()
        n = 0
        for _ in reader:
            n += 1
        w, h = meta["size"]
        return VideoInfo(frames=n, fps=float(meta["fps"]), width=int(w), height=int(h))
    finally:
        reader.close()


def read_frames(path: str | Path) -> np.ndarray:
    """All frames of a video, uint8 ``(T, height, width, 3)``."""
    import imageio.v2 as imageio

    reader = imageio.get_reader(str(path), format="FFMPEG")
    try:
        frames = []
        for frame in reader:  # list(reader) would trust the reader's infinite length hint
            frames.append(frame)
        return np.stack(frames)
    finally:
        reader.close()


def sha256_of(path: str | Path) -> str:
    """Hex SHA-256 of a file."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
