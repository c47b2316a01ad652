"""Property: random damage to an answer file (quotes, commas, line breaks, encodings,
truncation) is either refused with nothing stored, or stores only answers the intact file
holds, and every answer whose line survived intact.

Hypothesis draws the damage; examples are few (the suite must stay fast), deadline off.
"""

from __future__ import annotations

import csv
import io

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from evakit.errors import IngestError
from evakit.store.database import read_responses
from evakit.store.ingest import ingest_file

HEADER = ["participant", "scenario", "condition", "item", "response", "comment"]
INSERTS = ['"', ",", "\n", "\r", " ", ";", "5", ".", "'", "é", "\t", '""']


def _original(answers) -> tuple[str, dict[tuple, int]]:
    subset = answers[answers.participant.isin(["P01", "P02"])].reset_index(drop=True)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(HEADER)
    comments = ["ok", "felt, odd", 'said "hi"', "", "fine"]
    for i, row in enumerate(subset.itertuples(index=False)):
        w.writerow([row.participant, row.scenario, row.condition, row.item, row.response,
                    comments[i % len(comments)]])
    truth = {(r.participant, r.scenario, r.condition, r.item): int(r.response)
             for r in subset.itertuples(index=False)}
    return buf.getvalue(), truth


damage = st.lists(
    st.one_of(
        st.tuples(st.just("insert"), st.floats(0, 1), st.sampled_from(INSERTS)),
        st.tuples(st.just("delete"), st.floats(0, 1), st.integers(1, 3)),
        st.tuples(st.just("truncate"), st.floats(0, 1), st.just(0)),
        # a quote or comma right after a separator: opens a quoted cell / shifts the cells
        st.tuples(st.just("after_comma"), st.floats(0, 1), st.sampled_from(['"', ",", "\n"])),
    ),
    min_size=1, max_size=3,
)
encodings = st.sampled_from(["utf-8", "utf-8-sig", "latin-1", "utf-16", "cp1252"])


def _apply(text: str, steps) -> str:
    for kind, where, arg in steps:
        at = int(where * len(text))
        if kind == "insert":
            text = text[:at] + arg + text[at:]
        elif kind == "delete":
            text = text[:at] + text[at + arg:]
        elif kind == "after_comma":
            commas = [i for i, c in enumerate(text) if c == ","]
            if commas:
                i = commas[min(int(where * len(commas)), len(commas) - 1)] + 1
                text = text[:i] + arg + text[i:]
        else:
            text = text[:max(at, 1)]
    return text


@pytest.fixture
def original(answers):
    return _original(answers)


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(steps=damage, encoding=encodings)
# the two failures of issue 17, always tried: a stray quote that swallows the rows after it,
# and an unquoted comma that shifts a row's cells
@example(steps=[("after_comma", 0.1, '"')], encoding="utf-8")
@example(steps=[("after_comma", 0.3, ",")], encoding="utf-8")
def test_damaged_file_is_refused_or_stored_exactly(tmp_path, eva_study, exp, original, steps,
                                                   encoding):
    text, truth = original
    damaged = _apply(text, steps)
    path = tmp_path / "damaged.csv"
    try:
        data = damaged.encode(encoding)
    except UnicodeEncodeError:
        return
    path.write_bytes(data)
    db = exp / "study.sqlite"
    for leftover in exp.glob("study.sqlite*"):
        leftover.unlink()
    try:
        ingest_file(path, eva_study, kind="responses", experiment_dir=exp)
    except IngestError:
        assert not db.exists(), "a refused first ingest left a database"
        return
    stored = {(r.participant, r.scenario, r.condition, r.item): int(r.response)
              for r in read_responses(db).itertuples(index=False)}
    wrong = {k: v for k, v in stored.items() if truth.get(k) != v}
    assert wrong == {}, f"answers not in the intact file were stored: {wrong}"
    decoded = data.decode(encoding)
    header_intact = decoded.replace("\ufeff", "").startswith(",".join(HEADER) + "\n")
    if header_intact:
        kept = set(decoded.replace("\ufeff", "").split("\n")[1:])
        for line in text.split("\n")[1:]:
            if line and line in kept and _single_line_context(decoded, line):
                key = tuple(next(csv.reader([line]))[:4])
                assert key in stored, f"an intact line was lost: {line!r}"


def _single_line_context(decoded: str, line: str) -> bool:
    """The line is whole in the damaged text (starts after a newline, ends at one)."""
    return f"\n{line}\n" in decoded or decoded.endswith(f"\n{line}")


def test_the_undamaged_file_is_stored_whole(tmp_path, eva_study, exp, original):
    text, truth = original
    path = tmp_path / "intact.csv"
    path.write_text(text, encoding="utf-8")
    ingest_file(path, eva_study, kind="responses", experiment_dir=exp)
    stored = read_responses(exp / "study.sqlite")
    assert len(stored) == len(truth) == 120
