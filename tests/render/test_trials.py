"""`evakit render trials`: manifests -> MP4 stimuli + stimuli.csv."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from click.testing import CliRunner

from evakit.cli import cli
from evakit.render.video import read_video_info, sha256_of

ARGS = ["--width", "96", "--height", "72", "--fps", "10", "--no-progress", "--no-shadows"]
"""Small and without the shadow pass (whose 2048x2048 map costs the same at any image size);
the first test renders with shadows."""


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_render_trials_writes_videos_posters_and_index(study_dir, experiment):
    res = CliRunner().invoke(cli, ["render", "trials", str(study_dir / "study.yaml"),
                                   "-e", str(experiment), *ARGS[:-1]])
    assert res.exit_code == 0, res.output
    out = experiment / "stimuli"
    rows = _rows(out / "stimuli.csv")
    assert list(rows[0]) == ["stimulus", "scenario", "condition", "participant", "file",
                             "sha256", "frames", "fps", "width", "height", "seed"]
    assert [r["stimulus"] for r in rows] == ["mini__baseline", "mini__eva-g"]
    for r in rows:
        info = read_video_info(out / r["file"])
        # 6 manifest frames at 10 fps = 0.6 s -> 6 frames at 10 fps
        assert (info.frames, info.width, info.height) == (int(r["frames"]), 96, 72)
        assert int(r["frames"]) == 6
        assert info.fps == pytest.approx(float(r["fps"]))
        assert sha256_of(out / r["file"]) == r["sha256"]
        assert (out / r["file"].replace(".mp4", ".png")).is_file()
        assert r["seed"] == "3"


def test_parallel_render_gives_the_same_bytes_and_only_merges(study_dir, experiment):
    cfg = str(study_dir / "study.yaml")
    r1 = CliRunner().invoke(cli, ["render", "trials", cfg, "-e", str(experiment), *ARGS])
    assert r1.exit_code == 0, r1.output
    first = {r["stimulus"]: r["sha256"] for r in _rows(experiment / "stimuli" / "stimuli.csv")}
    # two worker processes, each selecting its own backend: same manifests -> same bytes
    r2 = CliRunner().invoke(cli, ["render", "trials", cfg, "-e", str(experiment), *ARGS,
                                  "--jobs", "2"])
    assert r2.exit_code == 0, r2.output
    second = {r["stimulus"]: r["sha256"] for r in _rows(experiment / "stimuli" / "stimuli.csv")}
    assert second == first
    # 20 fps over 0.4 s: frames interpolated between manifest frames; --only keeps other rows
    r3 = CliRunner().invoke(cli, ["render", "trials", cfg, "-e", str(experiment), "--width",
                                  "96", "--height", "72", "--fps", "20", "--duration", "0.4",
                                  "--no-progress", "--no-shadows", "--only", "mini__baseline"])
    assert r3.exit_code == 0, r3.output
    rows = {r["stimulus"]: r for r in _rows(experiment / "stimuli" / "stimuli.csv")}
    assert set(rows) == {"mini__baseline", "mini__eva-g"}
    assert rows["mini__eva-g"]["sha256"] == first["mini__eva-g"]
    assert rows["mini__baseline"]["frames"] == "8"
    info = read_video_info(experiment / "stimuli" / "mini__baseline.mp4")
    assert info.frames == 8 and info.fps == pytest.approx(20.0)


def test_missing_manifests_are_refused_with_the_command_to_run(study_dir, tmp_path):
    res = CliRunner().invoke(cli, ["render", "trials", str(study_dir / "study.yaml"),
                                   "-e", str(tmp_path / "nothing"), *ARGS])
    assert res.exit_code == 2
    assert "evakit simulate trial" in res.output and "mini__baseline.npz" in res.output


def test_broken_manifest_names_the_file_and_field(study_dir, experiment):
    path = experiment / "trials" / "mini__eva-g.npz"
    data = dict(np.load(path))
    data["heading"] = data["heading"][:, :1]
    np.savez(path, **data)
    res = CliRunner().invoke(cli, ["render", "trials", str(study_dir / "study.yaml"),
                                   "-e", str(experiment), *ARGS, "--only", "mini__eva-g"])
    assert res.exit_code == 2
    assert "mini__eva-g.npz" in res.output and "'heading'" in res.output


def test_manifest_of_another_condition_is_refused(study_dir, experiment, manifest_factory):
    manifest_factory(experiment / "trials" / "mini__eva-g.npz", condition="baseline")
    res = CliRunner().invoke(cli, ["render", "trials", str(study_dir / "study.yaml"),
                                   "-e", str(experiment), *ARGS, "--only", "mini__eva-g"])
    assert res.exit_code == 2
    assert "meta.condition" in res.output


def test_bad_options_exit_2(study_dir, experiment):
    cfg = str(study_dir / "study.yaml")
    res = CliRunner().invoke(cli, ["render", "trials", cfg, "-e", str(experiment),
                                   "--width", "97", "--no-progress"])
    assert res.exit_code == 2 and "even" in res.output
    res = CliRunner().invoke(cli, ["render", "trials", cfg, "-e", str(experiment),
                                   "--only", "nope", "--no-progress"])
    assert res.exit_code == 2 and "mini__baseline" in res.output


def test_per_participant_stimuli_are_planned_per_participant(study_dir):
    from evakit.config import load_study
    from evakit.render.trials import plan_trials

    text = (study_dir / "study.yaml").read_text()
    text += "participants: {count: 2}\ncounterbalancing: {per_participant_stimuli: true}\n"
    (study_dir / "pp.yaml").write_text(text)
    jobs = plan_trials(load_study(study_dir / "pp.yaml"), study_dir / "exp")
    assert [j.stimulus for j in jobs] == [
        "mini__baseline__P01", "mini__baseline__P02", "mini__eva-g__P01", "mini__eva-g__P02"
    ]
    assert jobs[0].manifest.name == "mini__baseline__P01.npz"


def test_help_has_an_example():
    for cmd in (["render", "trials"], ["render", "gaits"], ["bench", "render"]):
        res = CliRunner().invoke(cli, [*cmd, "--help"])
        assert res.exit_code == 0 and "Example" in res.output


def test_simulate_missing_makes_manifests_with_the_simulator(eva_config_path, tmp_path):
    """--simulate-missing runs evakit.sim.trial.simulate_trial on the library and gea.csv."""
    import pandas as pd

    from evakit.gait.library import save_library
    from evakit.gait.synth import synthesize_library

    exp = tmp_path / "exp"
    gaits = synthesize_library(16, seed=0)
    save_library(gaits, exp / "gaits")
    pd.DataFrame([
        {"gait_id": g.gait_id, "label": g.meta["intended_emotion"],
         **{f"mean_{e}": 4.0 if e == g.meta["intended_emotion"] else 2.0
            for e in ("happy", "angry", "sad", "neutral")}, "n_ratings": 10}
        for g in gaits
    ]).to_csv(exp / "gea.csv", index=False)
    args = ["render", "trials", str(eva_config_path), "-e", str(exp), "--width", "96",
            "--height", "72", "--fps", "10", "--duration", "0.3", "--no-progress",
            "--no-shadows", "--only", "garden__baseline"]
    refused = CliRunner().invoke(cli, args)
    assert refused.exit_code == 2 and "--simulate-missing" in refused.output
    res = CliRunner().invoke(cli, [*args, "--simulate-missing"])
    assert res.exit_code == 0, res.output
    assert (exp / "trials" / "garden__baseline.npz").is_file()
    rows = _rows(exp / "stimuli" / "stimuli.csv")
    assert [(r["stimulus"], r["frames"]) for r in rows] == [("garden__baseline", "3")]


def test_a_trial_without_agents_still_lasts_its_duration(study_dir, tmp_path):
    from evakit.render.manifest import write_manifest

    exp = tmp_path / "exp"
    for cond in ("baseline", "eva-g"):
        write_manifest(exp / "trials" / f"mini__{cond}.npz", fps=10.0,
                       joints=np.zeros((5, 0, 16, 3)), heading=np.zeros((5, 0)), gender=[],
                       meta={"scenario": "mini", "condition": cond, "seed": 1})
    res = CliRunner().invoke(cli, ["render", "trials", str(study_dir / "study.yaml"), "-e",
                                   str(exp), *ARGS, "--only", "mini__eva-g"])
    assert res.exit_code == 0, res.output
    assert read_video_info(exp / "stimuli" / "mini__eva-g.mp4").frames == 5
