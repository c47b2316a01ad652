"""`evakit render gaits`: one clip per gait and a contact sheet."""

from __future__ import annotations

import csv

import numpy as np
from click.testing import CliRunner
from walker import procedural_walk

from evakit.cli import cli
from evakit.gait.library import Gait, save_library
from evakit.render.video import read_video_info


def test_gait_clips_and_contact_sheet(tmp_path):
    gaits = [
        Gait("w01", procedural_walk(12, 30.0), 30.0,
             {"source": "test", "gender": "male", "intended_emotion": "happy"}),
        Gait("w02", procedural_walk(12, 30.0, speed=0.9, height=1.62), 30.0,
             {"source": "test", "gender": "female", "intended_emotion": "sad"}),
        Gait("w03", procedural_walk(12, 30.0), 30.0, {"source": "test", "gender": "male"}),
    ]
    save_library(gaits, tmp_path / "gaits")
    lib = tmp_path / "gaits"
    out = tmp_path / "clips"
    res = CliRunner().invoke(cli, ["render", "gaits", str(lib), "-o", str(out), "--limit", "2",
                                   "--width", "64", "--height", "80", "--fps", "15",
                                   "--no-progress", "--no-shadows"])
    assert res.exit_code == 0, res.output
    with open(out / "gait_clips.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["gait_id"] for r in rows] == ["w01", "w02"]
    for r in rows:
        info = read_video_info(out / r["file"])
        # 12 frames at 30 fps = 0.4 s -> 6 frames at 15 fps
        assert (info.frames, info.width, info.height) == (6, 64, 80)
    import imageio.v3 as iio

    sheet = iio.imread(out / "contact_sheet.png")
    assert sheet.ndim == 3 and sheet.shape[0] > 80
    poster = iio.imread(out / "w01.png")
    # the walker fills the middle of the frame: centre column differs from the corner colour
    centre = poster[20:60, 28:36].astype(int)
    assert np.abs(centre - poster[2, 2].astype(int)).max() > 40


def test_odd_size_is_refused(tmp_path):
    save_library([Gait("w01", procedural_walk(4, 30.0), 30.0, {"gender": "male"})],
                 tmp_path / "gaits")
    res = CliRunner().invoke(cli, ["render", "gaits", str(tmp_path / "gaits"), "--width", "63"])
    assert res.exit_code == 2 and "even" in res.output
