"""``evakit simulate responses``: files, layouts, provenance, and ingestion of each layout."""

from __future__ import annotations

import hashlib
import json
import shutil

import pandas as pd
import pytest
from click.testing import CliRunner

from evakit.cli import cli
from evakit.store.database import read_identification, read_ingests, read_responses


@pytest.fixture
def exp(tmp_path, eva_config_path):
    out = tmp_path / "exp"
    res = CliRunner().invoke(cli, ["schedule", str(eva_config_path), "-e", str(out),
                                   "--participants", "8"])
    assert res.exit_code == 0, res.output
    return out


def _simulate(config, exp, *args):
    res = CliRunner().invoke(cli, ["simulate", "responses", str(config), "-e", str(exp), *args])
    assert res.exit_code == 0, res.output
    return res


def _ingest(kind, path, config, exp, *args):
    res = CliRunner().invoke(cli, ["ingest", kind, str(path), "--config", str(config),
                                   "-e", str(exp), *args])
    assert res.exit_code == 0, res.output
    return res


def _assert_sidecar_hashes(path):
    """The sidecar records the SHA-256 and size of the file's bytes as they are on disk."""
    raw = path.read_bytes()
    side = json.loads((path.parent / (path.name + ".provenance.json")).read_text())
    assert side["format"] == "evakit-provenance/2"
    assert side["file"] == {"sha256": hashlib.sha256(raw).hexdigest(), "size": len(raw)}


def test_long_layout_and_provenance(eva_config_path, eva_study, exp):
    res = _simulate(eva_config_path, exp, "--seed", "7")
    assert "simulated 8 participants (seed 7" in res.output
    answers = pd.read_csv(exp / "responses.csv")
    assert list(answers.columns) == ["participant", "scenario", "condition", "item", "response"]
    assert len(answers) == 8 * 12 * 5
    ident = pd.read_csv(exp / "identification_responses.csv")
    assert list(ident.columns) == ["participant", "agent", "emotion", "response"]
    assert len(ident) == 64
    prov = json.loads((exp / "responses.csv.provenance.json").read_text())
    assert prov["simulated"] is True and prov["seed"] == 7
    # the eva2019 config's default: the model fitted to the paper (its model file)
    from evakit.participants.responses import OrdinalModel

    fitted = OrdinalModel.from_study(eva_study)
    assert prov["model"]["responses"]["cell_effects"]["garden"]["Q2"]["eva-g"] == float(
        fitted.cell_effects[1, 1, 2])
    source = prov["model"]["responses_source"]
    assert source["model_file"].endswith("eva2019.response-model.yaml")
    assert source["provenance"]["participants"] == 30
    assert prov["model"]["identification"]["default_table4"] is True
    assert (exp / "identification_responses.csv.provenance.json").is_file()
    _assert_sidecar_hashes(exp / "responses.csv")
    _assert_sidecar_hashes(exp / "identification_responses.csv")
    # deterministic: the same seed writes the same bytes
    first = (exp / "responses.csv").read_bytes()
    _simulate(eva_config_path, exp, "--seed", "7", "--force")  # replacing answers: --force
    assert (exp / "responses.csv").read_bytes() == first
    _simulate(eva_config_path, exp, "--seed", "8", "--force")
    assert (exp / "responses.csv").read_bytes() != first
    answers = pd.read_csv(exp / "responses.csv")

    _ingest("responses", exp / "responses.csv", eva_config_path, exp)
    _ingest("identification", exp / "identification_responses.csv", eva_config_path, exp)
    pd.testing.assert_frame_equal(read_responses(exp / "study.sqlite"), answers.astype(
        {"response": "int64"}))
    assert len(read_identification(exp / "study.sqlite")) == 64
    assert read_ingests(exp / "study.sqlite")["simulated"].all()


@pytest.mark.parametrize("layout, name", [("wide", "responses_wide.csv"),
                                          ("qualtrics", "qualtrics_export.csv")])
def test_other_layouts_ingest_to_the_same_answers(eva_config_path, exp, tmp_path, layout, name):
    _simulate(eva_config_path, exp, "--seed", "3", "-o", str(tmp_path / "long.csv"))
    long = pd.read_csv(tmp_path / "long.csv")
    _simulate(eva_config_path, exp, "--seed", "3", "--format", layout)
    path = exp / name
    assert path.is_file()
    _assert_sidecar_hashes(path)
    res = _ingest("responses", path, eva_config_path, exp)
    assert f"({layout}, responses, simulated)" in res.output
    pd.testing.assert_frame_equal(read_responses(exp / "study.sqlite"),
                                  long.astype({"response": "int64"}))
    if layout == "qualtrics":
        assert "skipped 1: Status 'Survey Preview'" in res.output
        assert (exp / "qualtrics_export.mapping.yaml").is_file()
        _ingest("identification", path, eva_config_path, exp)
        ident = pd.read_csv(tmp_path / "identification_long.csv")
        got = read_identification(exp / "study.sqlite")
        merged = got.merge(ident, on=["participant", "agent"], suffixes=("", "_long"))
        assert len(merged) == 64 and (merged["response"] == merged["response_long"]).all()
    else:
        _ingest("identification", exp / "identification_responses_wide.csv", eva_config_path,
                exp)


def test_participants_option_and_xlsx(eva_config_path, exp, tmp_path):
    out = tmp_path / "a.xlsx"
    _simulate(eva_config_path, exp, "--participants", "3", "-o", str(out))
    frame = pd.read_excel(out)
    _assert_sidecar_hashes(out)
    assert frame["participant"].nunique() == 3 and len(frame) == 180
    res = CliRunner().invoke(cli, ["simulate", "responses", str(eva_config_path), "-e",
                                   str(exp), "--participants", "9"])
    assert res.exit_code == 2 and "schedules only 8" in res.output


def test_without_schedule_uses_build_schedule(eva_config_path, tmp_path):
    exp = tmp_path / "fresh"
    res = _simulate(eva_config_path, exp, "--participants", "4")
    assert "build_schedule" in res.output
    assert pd.read_csv(exp / "responses.csv")["participant"].nunique() == 4


def test_help_has_example():
    res = CliRunner().invoke(cli, ["simulate", "responses", "--help"])
    assert res.exit_code == 0 and "Example:" in res.output


def test_negative_seed_is_bad_input(tmp_path, eva_config_path):
    result = CliRunner().invoke(cli, ["simulate", "responses", str(eva_config_path), "-e",
                                      str(tmp_path), "--seed", "-1"])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert "'--seed': -1 is not in the range x>=0" in result.output


def test_a_participants_answers_do_not_depend_on_how_many_are_simulated(eva_study):
    """Simulating 3 or 4 participants gives P01..P03 the same answers (one stream per id)."""
    from evakit.design.schedule import build_schedule
    from evakit.participants.responses import simulate_responses

    sched = build_schedule(eva_study, participants=4, seed=1)
    four = simulate_responses(eva_study, sched.trials, seed=7)
    three = simulate_responses(eva_study, sched.trials[sched.trials.participant != "P04"],
                               seed=7)
    key = ["participant", "scenario", "condition", "item"]
    merged = three.merge(four, on=key, suffixes=("_3", "_4"))
    assert len(merged) == len(three) > 0
    assert (merged["response_3"] == merged["response_4"]).all()
    other = simulate_responses(eva_study, sched.trials, seed=8)
    assert not four["response"].equals(other["response"])


@pytest.mark.parametrize("change", ["real answers copied over", "one answer edited"])
def test_ingest_and_analyze_refuse_a_simulated_file_changed_after_its_sidecar(
        eva_config_path, exp, tmp_path, change):
    """Real answers over a simulated responses.csv are never labelled simulated: both readers
    refuse, naming the file and its sidecar, and write nothing; without the sidecar the same
    file ingests as real data."""
    _simulate(eva_config_path, exp, "--seed", "5")
    path, side = exp / "responses.csv", exp / "responses.csv.provenance.json"
    if change == "real answers copied over":
        real = tmp_path / "real.csv"
        _simulate(eva_config_path, exp, "--seed", "6", "-o", str(real))
        shutil.copyfile(real, path)
    else:
        lines = path.read_text().splitlines(keepends=True)
        last = lines[1].rstrip("\n")
        lines[1] = last[:-1] + ("1" if last[-1] != "1" else "2") + "\n"
        path.write_text("".join(lines))
    before = (exp / "study.sqlite").read_bytes()
    res = CliRunner().invoke(cli, ["ingest", "responses", str(path), "--config",
                                   str(eva_config_path), "-e", str(exp)])
    assert res.exit_code == 2, res.output
    assert f"{path}: its bytes do not match its provenance sidecar {side}" in res.output
    assert "Traceback" not in res.output
    assert (exp / "study.sqlite").read_bytes() == before
    assert read_ingests(exp / "study.sqlite").empty
    report = tmp_path / "report"
    res = CliRunner().invoke(cli, ["analyze", str(path), "-o", str(report)])
    assert res.exit_code == 2 and f"provenance sidecar {side}" in res.output
    assert not report.exists()

    side.rename(tmp_path / "moved.provenance.json")  # what the message says to do
    res = _ingest("responses", path, eva_config_path, exp)
    assert "simulated" not in res.output
    assert not read_ingests(exp / "study.sqlite")["simulated"].any()


def test_a_format_1_sidecar_still_marks_its_ingest_and_says_it_was_not_checked(
        eva_config_path, exp):
    _simulate(eva_config_path, exp, "--seed", "5")
    side = exp / "responses.csv.provenance.json"
    old = json.loads(side.read_text())
    del old["format"], old["file"]
    side.write_text(json.dumps(old))
    res = _ingest("responses", exp / "responses.csv", eva_config_path, exp)
    assert ("(long, responses, simulated (sidecar of format 1 without a hash: not checked "
            "against the file))") in res.output
    assert read_ingests(exp / "study.sqlite")["simulated"].all()
