"""A gait id that evakit's spreadsheet-safe CSVs would change is refused, not written.

Found in a walkthrough: ``evakit gait import -- -walk_sad_001.bvh`` wrote an ``index.csv`` whose
``gait_id`` cell was ``'-walk_sad_001`` (formula-neutralised), so every later stage read the
library as naming ``'-walk_sad_001.npz`` and stopped: ``gimp/'-sad_walk_sad_001.npz: no such
gait file``.
"""

from __future__ import annotations

import dataclasses

import pytest
from click.testing import CliRunner

from evakit.cli import cli
from evakit.errors import GaitError
from evakit.gait.bvh.export import write_bvh
from evakit.gait.bvh.ingest import import_bvh_files
from evakit.gait.library import gait_id_problem, load_library, save_library
from evakit.gait.synth import synthesize_library


@pytest.fixture(scope="module")
def gait():
    return synthesize_library(1, seed=0)[0]


@pytest.mark.parametrize("bad", ["-walk", "=HYPERLINK", "+x", "@x", "a/b", "", ".hidden"])
def test_bad_gait_ids(bad):
    assert gait_id_problem(bad) is not None


@pytest.mark.parametrize("good", ["syn001", "_walk", "131_01", "dataset-1_walk_happy_001"])
def test_good_gait_ids(good):
    assert gait_id_problem(good) is None


def test_save_library_refuses_an_id_it_could_not_read_back(tmp_path, gait):
    with pytest.raises(GaitError, match=r"the gait id '-walk' starts with '-'"):
        save_library([dataclasses.replace(gait, gait_id="-walk")], tmp_path / "gaits")
    assert not (tmp_path / "gaits" / "index.csv").exists()


def test_import_refuses_the_file_and_keeps_the_others(tmp_path, gait):
    write_bvh(gait, tmp_path / "-walk_sad_001.bvh")
    write_bvh(gait, tmp_path / "walk_sad_002.bvh")
    result = import_bvh_files([tmp_path / "-walk_sad_001.bvh", tmp_path / "walk_sad_002.bvh"],
                              skeleton="evakit", allow_irregular=True)
    assert [g.gait_id for g in result.gaits] == ["walk_sad_002"]
    assert len(result.refused) == 1
    assert "starts with '-'" in result.refused[0].reason
    assert "rename the file" in result.refused[0].reason


def test_cli_import_then_features_reads_its_own_library(tmp_path, gait):
    write_bvh(gait, tmp_path / "-walk_sad_001.bvh")
    write_bvh(gait, tmp_path / "walk_sad_002.bvh")
    out = tmp_path / "lib"
    result = CliRunner().invoke(cli, [
        "gait", "import", "--skeleton", "evakit", "--allow-irregular", "-o", str(out),
        "--", str(tmp_path / "-walk_sad_001.bvh"), str(tmp_path / "walk_sad_002.bvh"),
    ])
    assert result.exit_code == 0, result.output
    assert "refused" in result.output
    assert [g.gait_id for g in load_library(out)] == ["walk_sad_002"]
