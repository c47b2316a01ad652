"""``evakit render gaits`` writes fixed names (``<gait_id>.mp4``/``.png``, ``gait_clips.csv``,
``contact_sheet.png``) into ``gait_clips/`` beside the library by default: a user's file of
such a name is refused before anything is rendered unless ``--force``; evakit's own clips are
replaced by a re-run."""

from __future__ import annotations

import hashlib

import pytest
from click.testing import CliRunner
from walker import procedural_walk

from evakit.cli import cli
from evakit.gait.library import Gait, save_library

MINE = b"my clip notes\n"


@pytest.fixture
def library(tmp_path):
    save_library([Gait("w01", procedural_walk(4, 30.0), 30.0, {"gender": "male"})],
                 tmp_path / "gaits")
    return tmp_path / "gaits"


def _render(library, *more):
    return CliRunner().invoke(cli, ["render", "gaits", str(library), "--width", "32",
                                    "--height", "32", "--fps", "15", "--no-progress",
                                    "--no-shadows", *more])


def _snapshot(root):
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("name", ["w01.mp4", "gait_clips.csv", "contact_sheet.png"])
def test_a_user_s_file_is_refused_then_forced(library, name):
    clips = library.parent / "gait_clips"
    clips.mkdir()
    mine = clips / name
    mine.write_bytes(MINE)
    before = _snapshot(library.parent)
    refused = _render(library)
    assert refused.exit_code == 2, refused.output
    assert str(mine) in refused.output and "--force" in refused.output
    assert _snapshot(library.parent) == before  # nothing rendered, nothing written

    forced = _render(library, "--force")
    assert forced.exit_code == 0, forced.output
    assert mine.read_bytes() != MINE


def test_evakit_s_own_clips_are_replaced(library):
    clips = library.parent / "gait_clips"
    assert _render(library).exit_code == 0
    inodes = {p.name: p.stat().st_ino for p in clips.iterdir()}
    assert {"w01.mp4", "w01.png", "gait_clips.csv", "contact_sheet.png"} <= set(inodes)
    again = _render(library)
    assert again.exit_code == 0, again.output
    for name in ("w01.mp4", "w01.png", "gait_clips.csv", "contact_sheet.png"):
        assert (clips / name).stat().st_ino != inodes[name], name
    assert sorted(p.name for p in clips.iterdir() if p.name.startswith(".")) == [
        ".evakit-outputs.json"]  # no staging folder left behind
