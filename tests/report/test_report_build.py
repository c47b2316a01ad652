"""build_report on a paper-sized study: every file and its numbers, layouts, HTML self-contained."""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest
from report_data import table4_identification

from evakit.report.build import InputSource, build_report
from evakit.report.spec import ReportSpec, spec_from_data

# Column layouts of the design brief (DESIGN.md, "Report tables"), with the 'note' column
# (why a test was not computed) appended to friedman.csv and wilcoxon.csv (issue 18).
LAYOUTS = {
    "friedman.csv": ["scenario", "item", "n", "chi2", "df", "p", "kendall_w", "significant",
                     "note"],
    "wilcoxon.csv": ["scenario", "item", "a", "b", "n", "statistic", "z", "p", "p_bonferroni",
                     "effect_size_r", "rank_biserial", "omnibus_significant", "significant",
                     "note"],
    "descriptives.csv": ["scenario", "item", "condition", "n", "mean", "sd", "median", "q1", "q3",
                         "ci_low", "ci_high"],
    "identification_accuracy.csv": ["emotion", "n", "correct", "accuracy"],
}


def test_every_file_exists_and_holds_numbers(paper_report):
    summary, _, _ = paper_report
    out = summary.out_dir
    for name, columns in LAYOUTS.items():
        df = pd.read_csv(out / name)
        assert list(df.columns) == columns, name
        assert len(df) > 0
    fr = pd.read_csv(out / "friedman.csv")
    assert len(fr) == 20 and fr["chi2"].notna().all() and fr["p"].between(0, 1).all()
    wx = pd.read_csv(out / "wilcoxon.csv")
    assert len(wx) == 60 and wx["p"].notna().all() and wx["z"].notna().all()
    de = pd.read_csv(out / "descriptives.csv")
    assert len(de) == 60
    assert (de["ci_low"] <= de["mean"]).all() and (de["mean"] <= de["ci_high"]).all()
    for name in ("confusion.csv", "confusion_counts.csv"):
        df = pd.read_csv(out / name, index_col=0)
        assert list(df.index) == ["happy", "angry", "sad", "neutral"] == list(df.columns)
    counts = pd.read_csv(out / "confusion_counts.csv", index_col=0)
    assert counts.loc["happy"].tolist() == [29, 2, 2, 15]
    pct = pd.read_csv(out / "confusion.csv", index_col=0)
    # full precision in the CSV, rounding only in md/html
    assert pct.loc["happy", "happy"] == pytest.approx(100 * 29 / 48, rel=1e-12)
    methods = pd.read_csv(out / "p_methods.csv", keep_default_na=False)
    assert len(methods) == 80 and (methods["method"] != "").all()
    for stem in ("responses", "confusion"):
        assert (out / f"{stem}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        svg = (out / f"{stem}.svg").read_text()
        assert "<svg" in svg and "</svg>" in svg
    assert "Crossing" in (out / "responses.svg").read_text()  # text kept as text
    for name in ("report.md", "report.html", "report.json"):
        assert (out / name).stat().st_size > 1000
    assert set(summary.files) >= {out / n for n in LAYOUTS}
    assert summary.participants == 30 and summary.friedman_tests == 20
    assert summary.wilcoxon_tests == 60
    assert summary.identification_accuracy == pytest.approx(136 / 192)


def test_rows_follow_the_config_order(paper_report):
    out = paper_report[0].out_dir
    fr = pd.read_csv(out / "friedman.csv")
    assert list(dict.fromkeys(fr["scenario"])) == ["crossing", "garden", "parking", "scifi"]
    assert fr["item"].tolist()[:5] == ["Q1", "Q2", "Q3", "Q4", "Q5"]


def test_markdown_tables_follow_the_csv(paper_report):
    out = paper_report[0].out_dir
    md = (out / "report.md").read_text()
    fr = pd.read_csv(out / "friedman.csv")
    wx = pd.read_csv(out / "wilcoxon.csv")
    assert not md.startswith("> **SIMULATED")
    assert "Overall accuracy: **70.83 %**." in md
    # Table 3: one row per item, the chi-squared of crossing first.
    q1 = fr[(fr["scenario"] == "crossing") & (fr["item"] == "Q1")].iloc[0]
    assert re.search(rf"^\| Q1 \| {q1['chi2']:.2f} \|", md, re.M)
    # Table 5: NA exactly in the cells whose Friedman test is not significant.
    t5 = md[md.index("**Table 5."):]
    t5_rows = [line for line in t5.splitlines() if line.startswith("| Q")][:5]
    n_na = sum(c.strip() == "NA" for line in t5_rows for c in line.strip("|").split("|"))
    assert n_na == 3 * int((~fr["significant"]).sum())
    assert (~fr["significant"]).any(), "fixture should hold a non-significant cell"
    # ...but every pair's numbers are in the CSV, also there.
    gated = wx[~wx["omnibus_significant"]]
    assert len(gated) > 0 and gated["p"].notna().all() and not gated["significant"].any()
    assert "p < 0.05/3 = 0.017" in md
    for word in ("exact", "normal approximation", "continuity correction"):
        assert word in md
    for package in ("python", "numpy", "scipy", "pandas", "evakit"):
        assert re.search(rf"{package} \d", md), package
    assert "a" * 0 + "ab" * 32 in md  # the input's sha256


def test_html_is_self_contained(paper_report):
    html = (paper_report[0].out_dir / "report.html").read_text()
    assert html.lstrip().startswith("<!DOCTYPE html>")
    assert not re.search(r"(src|href)\s*=\s*[\"'](?!data:|#)", html)
    assert "<link" not in html and "<script" not in html and "url(" not in html
    assert "http://" not in html and "https://" not in html
    images = re.findall(r'<img [^>]*src="data:image/png;base64,([A-Za-z0-9+/=]+)"', html)
    assert len(images) == 2
    import base64

    assert base64.b64decode(images[0])[:4] == b"\x89PNG"
    assert "70.83 %" in html and "<table" in html


def test_report_json(paper_report):
    data = json.loads((paper_report[0].out_dir / "report.json").read_text())
    assert data["simulated"] is False
    assert data["settings"]["p_method"] == "r"
    assert set(data["software"]) >= {"python", "numpy", "scipy", "pandas", "evakit"}


def test_paper_values_beside(paper_report, paper_tables_or_none):
    if paper_tables_or_none is None:
        pytest.skip("../shared/data/paper_tables is absent")
    summary = paper_report[0]
    assert summary.paper_compared
    md = (summary.out_dir / "report.md").read_text()
    assert "## Beside the paper" in md
    # Table 4 beside the paper: every printed cell agrees, 60.41 included.
    assert "| Happy | **60.41 (60.41)** | 4.17 (4.17) | 4.17 (4.17) | 31.25 (31.25) |" in md
    # Friedman chi-squared of the paper beside ours (crossing Q1: 9.75 in the paper).
    assert re.search(r"^\| Q1 \| \d+\.\d\d \(9\.75\) \|", md, re.M)
    comp = pd.read_csv(summary.out_dir / "paper_comparison.csv", keep_default_na=False)
    t4 = comp[comp["table"] == "table4"]
    assert len(t4) == 16
    differs = t4[t4["agree"].astype(str) == "False"]
    assert differs.empty
    assert len(comp[comp["table"] == "table5"]) == 60
    assert len(comp[(comp["table"] == "table3") & (comp["quantity"] == "chi2")]) == 20


def test_absent_paper_folder_gives_a_note(tmp_path, eva_study):
    from report_data import paper_like_responses

    from evakit.report.spec import spec_from_study

    spec = spec_from_study(eva_study).with_settings(bootstrap_resamples=100)
    summary = build_report(paper_like_responses(n=8), None, spec=spec, out_dir=tmp_path / "r",
                           paper_tables_dir=tmp_path / "nowhere")
    assert not summary.paper_compared
    assert "not found" in summary.paper_note
    md = (tmp_path / "r" / "report.md").read_text()
    assert "Note: This study replicates eva2019, but the paper's tables were not found" in md
    assert not (tmp_path / "r" / "confusion.csv").exists()  # no identification answers given


def _small(seed=3, n=10):
    rng = np.random.default_rng(seed)
    rows = [(f"p{p}", "hall", c, q, float(rng.integers(1, 6) + (c == "new")))
            for p in range(n) for c in ("old", "new") for q in ("A", "B")]
    return pd.DataFrame(rows, columns=["participant", "scenario", "condition", "item",
                                       "response"])


def test_simulated_data_says_so_on_the_first_line(tmp_path):
    src = InputSource("sim.csv", "0" * 64, simulated=True, detail="generator evakit, seed 3")
    spec = spec_from_data(_small()).with_settings(bootstrap_resamples=100)
    summary = build_report(_small(), spec=spec, out_dir=tmp_path, sources=[src])
    assert summary.simulated
    first = (tmp_path / "report.md").read_text().splitlines()[0]
    assert first.startswith("> **SIMULATED DATA")
    assert "generator evakit, seed 3" in first
    html = (tmp_path / "report.html").read_text()
    assert html.splitlines()[0].startswith("<!-- SIMULATED DATA")
    body = html[html.index("<body>") + len("<body>"):].lstrip()
    assert body.startswith('<div class="banner">SIMULATED DATA')


def test_two_conditions_one_scenario_without_a_config(tmp_path):
    df = _small()
    spec = spec_from_data(df, name="mini").with_settings(bootstrap_resamples=100)
    assert spec.conditions == ("old", "new") and spec.items == ("A", "B")
    summary = build_report(df, spec=spec, out_dir=tmp_path)
    assert summary.wilcoxon_tests == 2  # one pair per cell
    assert summary.identification_accuracy is None
    md = (tmp_path / "report.md").read_text()
    assert "old vs new" in md
    assert "Beside the paper" not in md


def test_unknown_ids_against_the_spec(tmp_path):
    from evakit.errors import AnalysisError

    spec = ReportSpec(title="t", scenarios=("hall",), conditions=("old", "new"), items=("A",))
    with pytest.raises(AnalysisError, match=r"column 'item': unknown value\(s\) 'B'"):
        build_report(_small(), spec=spec, out_dir=tmp_path, source_name="x.csv")


def test_emotions_come_from_the_list_never_from_the_answers(tmp_path):
    from evakit.errors import AnalysisError

    ident = table4_identification()
    spec = spec_from_data(_small(), ident)
    assert spec.emotions == ("happy", "angry", "sad", "neutral")
    # nobody answers neutral and neutral is never shown: chance stays 1/4, the axes stay 4
    few = ident[(ident["emotion"] != "neutral") & (ident["response"] != "neutral")]
    few = few.sort_values("response", kind="stable").reset_index(drop=True)
    assert spec_from_data(_small(), few).emotions == ("happy", "angry", "sad", "neutral")
    spec = spec_from_data(_small(), few).with_settings(bootstrap_resamples=100)
    build_report(_small(), few, spec=spec, out_dir=tmp_path)
    counts = pd.read_csv(tmp_path / "confusion_counts.csv", index_col=0)
    assert list(counts.index) == ["happy", "angry", "sad", "neutral"] == list(counts.columns)
    notes = json.loads((tmp_path / "report.json").read_text())["identification"]
    assert notes["chance"] == 0.25 and notes["binomial_test"]["alternative"] == "greater"
    # a label outside the list is an error naming the answer
    extra = pd.concat([ident, pd.DataFrame([["P99", "id01", "happy", "surprised"]],
                                           columns=ident.columns)], ignore_index=True)
    with pytest.raises(AnalysisError, match=r"x\.csv: identification answer 193 \(participant "
                       r"P99, agent id01\), column 'response': 'surprised' is not one of the "
                       r"emotions happy, angry, sad, neutral"):
        build_report(_small(), extra, spec=spec_from_data(_small(), extra), out_dir=tmp_path,
                     source_name="x.csv")
    # --emotions: another list, in its order
    spec = spec_from_data(_small(), ident, emotions="sad,happy,angry,neutral,surprised")
    assert spec.emotions[0] == "sad" and len(spec.emotions) == 5
    with pytest.raises(AnalysisError, match=r"'emotions' parameter must list at least 2"):
        spec_from_data(_small(), ident, emotions="happy,happy")


def test_html_tags_are_balanced(paper_report):
    from html.parser import HTMLParser

    void = {"meta", "img", "br", "hr", "link", "input"}

    class Checker(HTMLParser):
        def __init__(self):
            super().__init__()
            self.stack: list[str] = []

        def handle_starttag(self, tag, attrs):
            if tag not in void:
                self.stack.append(tag)

        def handle_endtag(self, tag):
            assert self.stack and self.stack[-1] == tag, (tag, self.stack[-3:])
            self.stack.pop()

    checker = Checker()
    checker.feed((paper_report[0].out_dir / "report.html").read_text())
    assert checker.stack == []


def test_a_cell_without_data_does_not_break_the_report(tmp_path):
    df = _small(n=8)
    df = pd.concat([df, df.assign(scenario="yard")], ignore_index=True)
    df = df[~((df["scenario"] == "yard") & (df["condition"] == "new"))]  # yard: one condition
    spec = spec_from_data(df).with_settings(bootstrap_resamples=100)
    summary = build_report(df, spec=spec, out_dir=tmp_path)
    fr = pd.read_csv(tmp_path / "friedman.csv")
    yard = fr[fr["scenario"] == "yard"]
    assert yard["n"].eq(0).all() and yard["p"].isna().all()
    md = (tmp_path / "report.md").read_text()
    assert "| A | " in md and "–" in md  # undefined statistics print as a dash
    assert summary.friedman_tests == 4
    assert (tmp_path / "responses.png").stat().st_size > 10_000


def test_dataframe_inputs_are_hashed(tmp_path):
    from evakit.report.build import frame_sha256

    df = _small()
    build_report(df, spec=spec_from_data(df).with_settings(bootstrap_resamples=100),
                 out_dir=tmp_path)
    md = (tmp_path / "report.md").read_text()
    assert frame_sha256(df) in md
    assert frame_sha256(df) != frame_sha256(df.assign(response=df["response"] + 1))


def test_unknown_replicated_study_gives_a_note(tmp_path):
    df = _small()
    spec = spec_from_data(df).with_settings(bootstrap_resamples=100, replicates="smith2021")
    summary = build_report(df, spec=spec, out_dir=tmp_path)
    assert not summary.paper_compared
    assert "only for 'eva2019'" in (tmp_path / "report.md").read_text()
