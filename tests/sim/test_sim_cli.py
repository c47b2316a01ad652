"""``evakit simulate trial`` and ``evakit bench sim`` through the root CLI."""

from __future__ import annotations

import json
import shutil

from click.testing import CliRunner

from evakit.cli import cli
from evakit.sim.trial import load_trial


def experiment(tmp_path, library):
    lib, gea = library
    exp = tmp_path / "exp"
    shutil.copytree(lib, exp / "gaits")
    shutil.copy(gea, exp / "gea.csv")
    return exp


def run(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def test_trial_defaults_to_the_experiment_dir(eva_config_path, library, tmp_path):
    exp = experiment(tmp_path, library)
    r = run(
        "simulate",
        "trial",
        str(eva_config_path),
        "--scenario",
        "garden",
        "--condition",
        "eva-g",
        "-e",
        str(exp),
        "--duration",
        "1",
        "--seed",
        "3",
    )
    assert r.exit_code == 0, r.output
    path = exp / "trials" / "garden__eva-g.npz"
    assert str(path) in r.output and "4 agents, 30 frames at 30 fps, seed 3" in r.output
    t = load_trial(path)
    assert t.num_agents == 4 and t.meta["seed"] == 3


def test_trial_output_library_gea_and_fps_options(eva_config_path, library, tmp_path):
    lib, gea = library
    out = tmp_path / "one.npz"
    r = run(
        "simulate",
        "trial",
        str(eva_config_path),
        "--scenario",
        "scifi",
        "--condition",
        "baseline",
        "--library",
        str(lib),
        "--gea",
        str(gea),
        "-o",
        str(out),
        "--duration",
        "0.5",
        "--fps",
        "20",
    )
    assert r.exit_code == 0, r.output
    t = load_trial(out)
    assert (t.num_frames, t.fps) == (10, 20.0)


def test_trial_all(eva_config_path, library, tmp_path):
    exp = experiment(tmp_path, library)
    r = run("simulate", "trial", str(eva_config_path), "--all", "-e", str(exp), "--duration", "0.2")
    assert r.exit_code == 0, r.output
    names = sorted(p.name for p in (exp / "trials").glob("*.npz"))
    assert len(names) == 12 and "crossing__baseline.npz" in names and "scifi__eva-g.npz" in names


def test_trial_usage_errors(eva_config_path, library, tmp_path):
    exp = experiment(tmp_path, library)
    r = run("simulate", "trial", str(eva_config_path), "--scenario", "garden", "-e", str(exp))
    assert r.exit_code == 2 and "missing --condition" in r.output
    r = run("simulate", "trial", str(eva_config_path), "--all", "-o", "x.npz", "-e", str(exp))
    assert r.exit_code == 2 and "--all writes every trial" in r.output
    r = run(
        "simulate",
        "trial",
        str(eva_config_path),
        "--scenario",
        "gardn",
        "--condition",
        "eva-g",
        "-e",
        str(exp),
    )
    assert r.exit_code == 2 and "unknown scenario 'gardn'" in r.output
    r = run(
        "simulate",
        "trial",
        str(eva_config_path),
        "--scenario",
        "garden",
        "--condition",
        "eva-g",
        "-e",
        str(tmp_path / "empty"),
    )
    assert r.exit_code == 2 and "not a gait library" in r.output
    r = run("simulate", "trial", str(tmp_path / "none.yaml"), "--all")
    assert r.exit_code == 2 and "no such file" in r.output


def test_trial_help_has_an_example():
    r = run("simulate", "trial", "--help")
    assert r.exit_code == 0 and "evakit simulate trial configs/eva2019.yaml" in r.output


def test_bench_sim_json_and_table():
    r = run("bench", "sim", "--agents", "40", "--steps", "10", "--warmup", "1", "--json")
    assert r.exit_code == 0, r.output
    rows = json.loads(r.output)
    assert rows[0]["agents"] == 40 and rows[0]["ratio"] > 1.0
    assert {"full_median_ms", "rvo_do_step_median_ms", "full_steps_per_s"} <= set(rows[0])
    r = run("bench", "sim", "-n", "20", "-n", "30", "--steps", "5", "--warmup", "0")
    assert r.exit_code == 0 and "ratio" in r.output and len(r.output.splitlines()) == 4
    r = run("bench", "sim", "--agents", "0")
    assert r.exit_code == 2


def per_participant_config(eva_config_path, tmp_path, participants: int):
    """eva2019 with per-participant stimuli, ``participants`` participants and garden only."""
    import yaml

    data = yaml.safe_load(eva_config_path.read_text())
    data["participants"]["count"] = participants
    data["counterbalancing"]["per_participant_stimuli"] = True
    data["scenarios"] = data["scenarios"][1:2]  # garden only
    data["scenarios"][0]["layout"] = str(eva_config_path.parent / data["scenarios"][0]["layout"])
    data["power"]["primary"] = []
    config = tmp_path / "pp.yaml"
    config.write_text(yaml.safe_dump(data))
    return config


def test_trial_all_per_participant(eva_config_path, library, tmp_path):
    config = per_participant_config(eva_config_path, tmp_path, 2)
    exp = experiment(tmp_path, library)
    r = run("simulate", "trial", str(config), "--all", "-e", str(exp), "--duration", "0.2")
    assert r.exit_code == 0, r.output
    names = sorted(p.name for p in (exp / "trials").glob("*.npz"))
    assert names == [
        f"garden__{c}__P0{i}.npz" for c in ("baseline", "eva-g", "eva-o") for i in (1, 2)
    ]
    a = load_trial(exp / "trials" / "garden__eva-g__P01.npz")
    b = load_trial(exp / "trials" / "garden__eva-g__P02.npz")
    assert a.meta["participant"] == "P01" and a.meta["seed"] != b.meta["seed"]


def test_trial_output_replaces_only_evakits_own_manifest(eva_config_path, library, tmp_path):
    """``-o FILE`` follows the derived-output rule: evakit's own unchanged manifest is replaced,
    a user's file of that name (or a changed one) is refused before simulating (exit 2,
    naming --force), and --force replaces it."""
    lib, gea = library
    out = tmp_path / "one.npz"
    args = ["simulate", "trial", str(eva_config_path), "--scenario", "scifi", "--condition",
            "baseline", "-o", str(out), "--library", str(lib), "--gea", str(gea), "--duration",
            "0.2"]
    assert run(*args).exit_code == 0
    assert run(*args, "--seed", "5").exit_code == 0  # its own file, unchanged: replaced
    assert load_trial(out).meta["seed"] == 5
    out.write_bytes(b"my own file")
    r = run(*args)
    assert r.exit_code == 2 and str(out) in r.output and "--force" in r.output
    assert out.read_bytes() == b"my own file"
    assert run(*args, "--force").exit_code == 0 and load_trial(out).num_frames == 6


def test_trial_all_does_not_replace_a_live_recording(eva_config_path, library, tmp_path):
    """A per-participant manifest has the name of the participant's live recording
    (``evakit serve``): ``--all`` refuses to replace a recording before it simulates
    anything."""
    config = per_participant_config(eva_config_path, tmp_path, 1)
    exp = experiment(tmp_path, library)
    recording = exp / "trials" / "garden__eva-g__P01.npz"
    recording.parent.mkdir()
    recording.write_bytes(b"a participant's live recording")
    r = run("simulate", "trial", str(config), "--all", "-e", str(exp), "--duration", "0.2")
    assert r.exit_code == 2 and recording.name in r.output and "--force" in r.output
    assert sorted(p.name for p in recording.parent.iterdir()) == [recording.name]
    assert recording.read_bytes() == b"a participant's live recording"
