"""The demographics summary of browser sessions in every output of ``evakit report``.

Six participants answer the paper's demographics page (``session.demographics`` of
configs/eva2019.yaml: gender from four choices, age 16..99) through the session library, as a
browser would; one answers neither question. The one summary must then give the same values
in report.md, report.html, report.json and demographics.csv.

Reference values from R 4.2.2 (``x <- c(24, 31, 35, 58)``: ``mean(x)`` 37, ``sd(x)``
14.7196014438797 (n - 1), ``range(x)`` 24 58; ``table(factor(gender, levels = ...))``
female 2, male 1, other 0, prefer not to say 1).
"""

from __future__ import annotations

import html
import json

import numpy as np
import pandas as pd
import pytest

ANSWERS = {  # participant -> demographics page (blank: not answered)
    "P01": {"gender": "female", "age": "24"},
    "P02": {"gender": "male", "age": "31"},
    "P03": {"gender": "female", "age": "35"},
    "P04": {"gender": "", "age": "58"},
    "P05": {"gender": "prefer not to say", "age": ""},
    "P06": {"gender": "", "age": ""},
}
AGE_MEAN, AGE_SD, AGE_MIN, AGE_MAX = 37.0, 14.7196014438797, 24, 58
GENDER = {"female": 2, "male": 1, "other": 0, "prefer not to say": 1}
AGE_LINE = "age: n = 4, mean 37.00, sd 14.72, range 24-58"
GENDER_LINE = "gender: female 2, male 1, other 0, prefer not to say 1"


@pytest.fixture(scope="module")
def demographics_report(tmp_path_factory, eva_study):
    """A study database with answers and browser-session demographics, and its report."""
    from evakit.design.schedule import build_schedule
    from evakit.report.build import report_study
    from evakit.sessions.progress import open_client
    from evakit.sessions.submit import submit_page
    from evakit.store.database import open_database, record_schedule
    from evakit.store.ingest import ingest_file

    root = tmp_path_factory.mktemp("demographics")
    exp = root / "exp"
    exp.mkdir()
    sched = build_schedule(eva_study, participants=len(ANSWERS), seed=3)
    record_schedule(exp / "study.sqlite", eva_study, sched)
    rng = np.random.default_rng(4)
    rows = [(t.participant, t.scenario, t.condition, q, int(rng.integers(1, 8)))
            for t in sched.trials.itertuples() for q in eva_study.item_ids]
    pd.DataFrame(rows, columns=["participant", "scenario", "condition", "item", "response"]
                 ).to_csv(exp / "responses.csv", index=False)
    ingest_file(exp / "responses.csv", eva_study, kind="responses", experiment_dir=exp)
    db = exp / "study.sqlite"
    conn = open_database(db, create=False)
    try:
        for p, form in ANSWERS.items():
            client = open_client(conn, p)
            submit_page(conn, eva_study, p, {"page": "consent", "client": client,
                                             "agree": "yes"}, db=db)
            submit_page(conn, eva_study, p, {"page": "demographics", "client": client,
                                             **form}, db=db)
    finally:
        conn.close()
    out = root / "report"
    summary = report_study(eva_study, experiment_dir=exp, out_dir=out,
                           paper_tables_dir=root / "no-paper-tables")
    return summary, out


def test_the_summary_is_the_papers_numbers(demographics_report):
    summary, _ = demographics_report
    demo = summary.demographics
    assert demo.n == 5  # P06 answered neither question
    assert demo.counts == {"gender": GENDER}
    age = demo.numbers["age"]
    assert (age["n"], age["min"], age["max"]) == (4, AGE_MIN, AGE_MAX)
    assert age["mean"] == pytest.approx(AGE_MEAN, abs=1e-12)
    assert age["sd"] == pytest.approx(AGE_SD, abs=1e-12)


def test_report_md_html_and_json_hold_the_same_summary(demographics_report):
    summary, out = demographics_report
    md = (out / "report.md").read_text(encoding="utf-8")
    page = (out / "report.html").read_text(encoding="utf-8")
    data = json.loads((out / "report.json").read_text(encoding="utf-8"))
    section = md.split("## Participants\n", 1)[1].split("\n## ", 1)[0]
    assert "Participants with demographics: 5." in section
    assert f"- {GENDER_LINE}" in section and f"- {AGE_LINE}" in section
    body = page.split('<h2 id="participants">Participants</h2>', 1)[1].split("<h2", 1)[0]
    assert "<p>Participants with demographics: 5.</p>" in body
    assert f"<li>{html.escape(GENDER_LINE)}</li>" in body and f"<li>{AGE_LINE}</li>" in body
    got = data["demographics"]
    assert got["n"] == 5 and got["counts"] == {"gender": GENDER}
    assert got["numbers"]["age"]["n"] == 4
    assert got["numbers"]["age"]["mean"] == pytest.approx(AGE_MEAN, abs=1e-12)
    assert got["numbers"]["age"]["sd"] == pytest.approx(AGE_SD, abs=1e-12)
    assert (got["numbers"]["age"]["min"], got["numbers"]["age"]["max"]) == (AGE_MIN, AGE_MAX)
    assert "demographics.csv" in data["files"]
    assert out / "demographics.csv" in summary.files


def test_demographics_csv_holds_the_same_summary(demographics_report):
    _, out = demographics_report
    df = pd.read_csv(out / "demographics.csv", keep_default_na=False)
    assert list(df.columns) == ["field", "value", "n", "mean", "sd", "min", "max"]
    choices = df[df["field"] == "gender"]
    assert dict(zip(choices["value"], choices["n"].astype(int), strict=True)) == GENDER
    (age,) = df[df["field"] == "age"].to_dict("records")
    assert int(age["n"]) == 4 and (int(age["min"]), int(age["max"])) == (AGE_MIN, AGE_MAX)
    assert float(age["mean"]) == AGE_MEAN
    assert float(age["sd"]) == pytest.approx(AGE_SD, abs=1e-12)  # full precision


def test_a_report_without_demographics_has_no_section(tmp_path, eva_study):
    from report_data import paper_like_responses

    from evakit.report.build import build_report
    from evakit.report.spec import spec_from_study

    out = tmp_path / "rep"
    spec = spec_from_study(eva_study).with_settings(bootstrap_resamples=50)
    summary = build_report(paper_like_responses(n=6), spec=spec, out_dir=out,
                           paper_tables_dir=tmp_path / "none")
    assert summary.demographics is None
    assert not (out / "demographics.csv").exists()
    assert "## Participants" not in (out / "report.md").read_text(encoding="utf-8")
    assert 'id="participants"' not in (out / "report.html").read_text(encoding="utf-8")
    assert json.loads((out / "report.json").read_text(encoding="utf-8"))["demographics"] is None
