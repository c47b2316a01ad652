"""docs/notebook.md runs: its Python blocks, in order, in one namespace (as a notebook would)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
NOTEBOOK = REPO / "docs" / "notebook.md"


def python_blocks(text: str) -> list[str]:
    """The fenced ```python blocks of a Markdown text, in order."""
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)


@pytest.fixture(scope="module")
def notebook(tmp_path_factory):
    namespace: dict = {"__name__": "notebook"}
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(REPO)  # the page runs from the repository root (configs/eva2019.yaml)
        mp.setattr("tempfile.tempdir", str(tmp_path_factory.mktemp("notebook")))
        for block in python_blocks(NOTEBOOK.read_text(encoding="utf-8")):
            exec(compile(block, str(NOTEBOOK), "exec"), namespace)  # noqa: S102
    return namespace


def test_the_page_has_the_whole_flow():
    blocks = python_blocks(NOTEBOOK.read_text(encoding="utf-8"))
    code = "\n".join(blocks)
    for call in ("load_study", "build_schedule", "synthesize_library", "simulate_ratings",
                 "label_gaits", "evaluate_model", "simulate_trial(", "simulate_responses",
                 "ingest_file", "report_study"):
        assert call in code, call
    assert len(blocks) >= 6


def test_every_stage_gives_its_objects(notebook):
    study, work = notebook["study"], notebook["work"]
    assert str(work).startswith(notebook["tempfile"].gettempdir())
    assert notebook["features"].shape == (60, 29)
    assert len(notebook["library"]) == 60 and notebook["gea"]["label"].notna().sum() > 0
    assert set(notebook["trials"]) == {(s, c) for s in study.scenario_ids
                                       for c in study.condition_ids}
    assert notebook["crossing"].num_frames == 30  # 1 s at the config's 30 fps
    summary = notebook["summary"]
    assert summary.participants == 4 and summary.simulated
    assert (summary.out_dir / "report.html").is_file()
    assert not notebook["exp"].stimuli.exists()  # rendering is off
