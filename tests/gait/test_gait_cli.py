"""``evakit gait import`` and ``evakit gait export`` through click's CliRunner."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from evakit.cli import cli
from evakit.gait.bvh import read_bvh
from evakit.gait.library import INDEX_COLUMNS, load_library

FILES = ["dataset-1_walk_angry_001.bvh", "dataset-1_walk_happy_001.bvh",
         "dataset-1_walk_normal_001.bvh", "dataset-1_walk_sad_001.bvh"]


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


@pytest.fixture()
def library(mocap_dir, tmp_path):
    out = tmp_path / "gaits"
    result = invoke("gait", "import", *[mocap_dir / f for f in FILES], "-o", out)
    assert result.exit_code == 0, result.output
    return out


def test_import_writes_a_library(library):
    index = pd.read_csv(library / "index.csv")
    assert list(index.columns[: len(INDEX_COLUMNS)]) == list(INDEX_COLUMNS)
    assert list(index["intended_emotion"]) == ["angry", "happy", "neutral", "sad"]
    assert set(index["source"]) == {"bvh"} and set(index["gender"]) == {"unknown"}
    assert list(index["frames"]) == [143, 213, 195, 347]  # the shared README's frame counts
    speeds = dict(zip(index["intended_emotion"], index["speed_mps"], strict=True))
    assert speeds["angry"] > speeds["happy"] > speeds["neutral"] > speeds["sad"]
    assert index["cycle_s"].between(0.6, 2.0).all() and index["stride_m"].between(0.3, 1.2).all()
    gaits = load_library(library)
    assert gaits[0].positions.shape == (143, 16, 3)


def test_import_options_and_append(mocap_dir, library):
    result = invoke("gait", "import", mocap_dir / FILES[3], "-o", library, "--append",
                    "--gender", "Female", "--emotion", "happy", "--subject", "actor1")
    assert result.exit_code == 2
    assert "gait id dataset-1_walk_sad_001 is already in the library" in result.output
    copy = library.parent / "sad_copy.bvh"
    copy.write_bytes((mocap_dir / FILES[3]).read_bytes())
    result = invoke("gait", "import", copy, "-o", library, "--append", "--gender", "Female",
                    "--emotion", "happy", "--subject", "actor1")
    assert result.exit_code == 0, result.output
    index = pd.read_csv(library / "index.csv")
    assert len(index) == 5
    row = index.iloc[-1]
    assert (row["gait_id"], row["gender"], row["intended_emotion"], row["subject"]) == (
        "sad_copy", "female", "happy", "actor1")


def test_export_then_import_round_trip(library, tmp_path):
    out = tmp_path / "bvh"
    result = invoke("gait", "export", library, "--format", "bvh", "-o", out)
    assert result.exit_code == 0, result.output
    assert "wrote 4 BVH file(s)" in result.output
    originals = {g.gait_id: g for g in load_library(library)}
    for gait_id, gait in originals.items():
        back = read_bvh(out / f"{gait_id}.bvh")
        assert np.max(np.abs(back.positions - gait.positions)) < 1e-4
    again = tmp_path / "again"
    assert invoke("gait", "import", *sorted(out.glob("*.bvh")), "-o", again).exit_code == 0
    index = pd.read_csv(again / "index.csv")
    assert set(index["skeleton"]) == {"evakit"}
    np.testing.assert_allclose(index["speed_mps"],
                               pd.read_csv(library / "index.csv")["speed_mps"], rtol=1e-4)


def test_export_selected_gait(library, tmp_path):
    result = invoke("gait", "export", library, "-o", tmp_path / "one", "--gait",
                    "dataset-1_walk_sad_001")
    assert result.exit_code == 0
    assert sorted(p.name for p in (tmp_path / "one").iterdir()) == [
        ".evakit-outputs.json", "dataset-1_walk_sad_001.bvh", "gaits.csv"]  # + evakit's record
    result = invoke("gait", "export", library, "-o", tmp_path / "x", "--gait", "nobody")
    assert result.exit_code == 2 and "no gait nobody in index.csv" in result.output


def test_export_of_a_folder_that_is_no_library(tmp_path):
    result = invoke("gait", "export", tmp_path, "-o", tmp_path / "out")
    assert result.exit_code == 2 and "not a gait library (no index.csv)" in result.output


def test_import_errors_are_clean(tmp_path, mocap_dir):
    bad = tmp_path / "bad.bvh"
    lines = (mocap_dir / FILES[0]).read_text().splitlines()
    bad.write_text("\n".join(lines[:-10]) + "\n")
    result = invoke("gait", "import", bad, "-o", tmp_path / "lib")
    assert result.exit_code == 2
    assert "bad.bvh:267: MOTION block truncated: 'Frames: 143' (line 133)" in result.output
    assert "Traceback" not in result.output
    result = invoke("gait", "import", mocap_dir / FILES[0], "--skeleton", "vicon")
    assert result.exit_code == 2 and "unknown skeleton preset 'vicon'" in result.output
    result = invoke("gait", "import", mocap_dir / FILES[0], "--skeleton",
                    tmp_path / "missing.yaml")
    assert result.exit_code == 2 and "cannot read mapping file" in result.output


def test_too_short_clip_is_refused(tmp_path, mocap_dir):
    lines = (mocap_dir / FILES[0]).read_text().splitlines()
    start = lines.index("MOTION")
    short = lines[: start + 1] + ["Frames: 15"] + lines[start + 2: start + 3 + 15]
    path = tmp_path / "short.bvh"
    path.write_text("\n".join(short) + "\n")
    result = invoke("gait", "import", path, "-o", tmp_path / "lib")
    assert result.exit_code == 2
    assert "short.bvh: the clip (15 frames, 0.50 s at 30 fps) holds no complete stride" in (
        result.output)


@pytest.mark.parametrize("command", ["import", "export"])
def test_help_has_an_example(command):
    result = invoke("gait", command, "--help")
    assert result.exit_code == 0 and "Example:" in result.output


def test_synth_negative_seed_is_bad_input(tmp_path):
    result = CliRunner().invoke(cli, ["gait", "synth", "--n", "2", "--seed", "-1",
                                      "-o", str(tmp_path / "g")])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert "'--seed': -1 is not in the range x>=0" in result.output


def test_export_import_keeps_subject_gender_and_emotion(tmp_path):
    # BVH has no place for them: they used to come back as unknown / "" (synthetic gaits'
    # names carry no emotion word); export now writes gaits.csv and import reads it
    from evakit.gait.library import read_index

    runner = CliRunner()
    lib, out = tmp_path / "lib", tmp_path / "bvh"
    assert runner.invoke(cli, ["gait", "synth", "--n", "4", "--seed", "2", "-o", str(lib)],
                         catch_exceptions=False).exit_code == 0
    result = runner.invoke(cli, ["gait", "export", str(lib), "-o", str(out)])
    assert result.exit_code == 0 and "gaits.csv" in result.output
    files = sorted(str(p) for p in out.glob("*.bvh"))
    back = tmp_path / "back"
    assert runner.invoke(cli, ["gait", "import", *files, "-o", str(back)]).exit_code == 0
    cols = ["gait_id", "subject", "gender", "intended_emotion"]
    before = read_index(lib)[cols].fillna("")
    after = read_index(back)[cols].fillna("")
    assert before.to_dict("records") == after.to_dict("records")
    assert set(after["gender"]) <= {"female", "male"} and all(after["intended_emotion"])
    # options still win over the sidecar
    one = tmp_path / "one"
    assert runner.invoke(cli, ["gait", "import", files[0], "--gender", "male", "--emotion",
                               "sad", "-o", str(one)]).exit_code == 0
    row = read_index(one).iloc[0]
    assert (row["gender"], row["intended_emotion"]) == ("male", "sad")
    # a bad sidecar value is bad input naming file, line and column
    text = (out / "gaits.csv").read_text().splitlines()
    text[2] = ",".join([text[2].split(",")[0], "s1", "robot", "happy"])
    (out / "gaits.csv").write_text("\n".join(text) + "\n")
    result = runner.invoke(cli, ["gait", "import", *files, "-o", str(tmp_path / "bad")])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert "gaits.csv:3: column 'gender': 'robot'; expected one of female, male, unknown" in (
        result.output)
