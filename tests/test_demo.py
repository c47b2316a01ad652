"""The demo itself: ``evakit demo`` with the smallest settings, end to end."""

from __future__ import annotations

import math

import pandas as pd
import pytest
from click.testing import CliRunner

from evakit.cli import cli

REPORT_CSVS = {
    "friedman.csv": ["chi2", "p", "kendall_w"],
    "wilcoxon.csv": ["statistic", "p", "p_bonferroni"],
    "descriptives.csv": ["mean", "sd", "median"],
    "identification_accuracy.csv": ["accuracy"],
}


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("demo")
    exp, out = root / "exp", root / "report"
    args = ["demo", "-e", str(exp), "-o", str(out), "--participants", "6", "--gaits", "80",
            "--width", "64", "--height", "48", "--fps", "5", "--duration", "0.6",
            "--trial-duration", "1.5", "--jobs", "1"]
    result = CliRunner().invoke(cli, args, catch_exceptions=False)
    return result, exp, out


def test_demo_succeeds_and_prints_stage_times_and_summary(demo_run):
    result, _, out = demo_run
    assert result.exit_code == 0, result.output
    for stage in ("schedule", "synthesise gait library", "render stimuli", "report"):
        assert stage in result.output
    assert "Friedman tests significant:" in result.output
    assert "Emotion identification accuracy:" in result.output
    assert "PEP classifier 10-fold CV accuracy:" in result.output
    assert f"Report: {(out / 'report.html').resolve()}" in result.output


def test_every_report_file_exists_and_holds_numbers(demo_run):
    _, _, out = demo_run
    for name, columns in REPORT_CSVS.items():
        frame = pd.read_csv(out / name)
        assert len(frame) > 0, name
        for col in columns:
            values = pd.to_numeric(frame[col], errors="coerce")
            assert values.notna().any(), (name, col)
            assert all(math.isfinite(v) for v in values.dropna()), (name, col)
    friedman = pd.read_csv(out / "friedman.csv")
    assert len(friedman) == 20 and friedman["n"].eq(6).all()
    assert len(pd.read_csv(out / "wilcoxon.csv")) == 60
    counts = pd.read_csv(out / "confusion_counts.csv", index_col=0)
    assert int(counts.to_numpy().sum()) == 6 * 8
    html = (out / "report.html").read_text()
    assert html.startswith("<!DOCTYPE html>") or "<html" in html[:200]
    assert "data:image/png;base64," in html
    md = (out / "report.md").read_text()
    assert md.splitlines()[0].startswith("> **SIMULATED DATA")


def test_demo_wrote_every_stage_output(demo_run):
    _, exp, _ = demo_run
    for name in ("schedule.csv", "identification.csv", "balance.md", "gaits/index.csv",
                 "features.csv", "ratings.csv", "gea.csv", "pep/model.joblib",
                 "pep/table2_pep_accuracy.csv", "stimuli/stimuli.csv", "responses.csv",
                 "identification_responses.csv", "study.sqlite"):
        assert (exp / name).is_file(), name
    assert len(list((exp / "trials").glob("*.npz"))) == 12 + 8
    stimuli = pd.read_csv(exp / "stimuli" / "stimuli.csv")
    assert len(stimuli) == 12 + 8  # the trials, then the eight identification agents
    ident = stimuli[stimuli["condition"].str.startswith("identification:")]
    assert sorted(ident["condition"].str.split(":").str[1].unique()) == [
        "angry", "happy", "neutral", "sad"]
    assert (stimuli[["width", "height"]] == [64, 48]).all().all()


def test_demo_refuses_to_wipe_real_answers(demo_run, tmp_path):
    import sqlite3

    _, exp, _ = demo_run
    db = tmp_path / "study.sqlite"
    db.write_bytes((exp / "study.sqlite").read_bytes())
    with sqlite3.connect(db) as conn:
        conn.execute("UPDATE ingests SET simulated = 0 WHERE kind = 'responses'")
    result = CliRunner().invoke(cli, ["demo", "-e", str(tmp_path), "--no-render"])
    assert result.exit_code == 2
    assert "not simulated" in result.output and "Traceback" not in result.output
    assert db.is_file()


def test_demo_works_only_in_a_directory_it_made(tmp_path):
    """A schedule and answers not yet ingested: the demo used to delete and rewrite them."""
    study = tmp_path / "real"
    study.mkdir()
    (study / "schedule.csv").write_text("participant,position,block,scenario,trial,condition\n")
    (study / "responses.csv").write_text("participant,scenario,condition,item,response\n"
                                         "P01,garden,eva-g,Q1,6\n")
    before = {p.name: p.read_bytes() for p in study.iterdir()}
    result = CliRunner().invoke(cli, ["demo", "-e", str(study), "--no-render"])
    assert result.exit_code == 2, result.output
    assert "not a directory made by evakit demo" in result.output
    assert "--force" in result.output and "Traceback" not in result.output
    assert {p.name: p.read_bytes() for p in study.iterdir()} == before


def test_demo_directory_is_marked(demo_run):
    _, exp, _ = demo_run
    assert (exp / ".evakit-demo").is_file()
