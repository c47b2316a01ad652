"""Simulated identification answers: the paper's Table 4 profile, custom profiles, errors."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from evakit.errors import ConfigError
from evakit.participants.identification_answers import (
    TABLE4_COUNTS,
    confusion_matrix,
    simulate_identification,
)


def test_table4_counts_reproduce_the_paper(paper_tables_dir):
    """The default counts / 48 are the paper's Table 4 row percentages (and 70.83 % overall)."""
    table = pd.read_csv(paper_tables_dir / "table4_confusion_percent.csv", index_col="desired")
    for desired, row in TABLE4_COUNTS.items():
        assert sum(row.values()) == 48
        for answer, n in row.items():
            assert 100 * n / 48 == pytest.approx(table.loc[desired, answer], abs=0.01)
    correct = sum(TABLE4_COUNTS[e][e] for e in TABLE4_COUNTS)
    assert 100 * correct / 192 == pytest.approx(70.83, abs=0.01)


def test_default_profile_is_table4(eva_study):
    m = confusion_matrix(eva_study)
    assert m.shape == (4, 4)
    np.testing.assert_allclose(m.sum(axis=1), 1.0)
    assert m[0, 0] == pytest.approx(29 / 48) and m[2, 2] == 1.0


def _plan(n_participants: int) -> pd.DataFrame:
    rows = []
    emotions = ["happy", "angry", "sad", "neutral"]
    for p in range(n_participants):
        for a in range(8):
            rows.append((f"P{p:04d}", a + 1, f"id{a + 1:02d}", emotions[a // 2],
                         ["male", "female"][a % 2]))
    return pd.DataFrame(rows, columns=["participant", "position", "agent", "emotion", "gender"])


def test_frequencies_follow_the_profile(eva_study):
    plan = _plan(1500)  # 3000 answers per desired emotion
    out = simulate_identification(eva_study, plan, seed=1)
    assert list(out.columns) == ["participant", "agent", "emotion", "response"]
    assert (out["emotion"].to_numpy() == plan["emotion"].to_numpy()).all()
    freq = pd.crosstab(out["emotion"], out["response"], normalize="index")
    m = confusion_matrix(eva_study)
    for i, d in enumerate(eva_study.emotions):
        for j, a in enumerate(eva_study.emotions):
            got = freq.loc[d, a] if a in freq.columns else 0.0
            assert got == pytest.approx(m[i, j], abs=0.03)
    assert set(out.loc[out.emotion == "sad", "response"]) == {"sad"}  # 100 % in Table 4


def test_deterministic_by_seed(eva_study):
    plan = _plan(10)
    a = simulate_identification(eva_study, plan, seed=4)
    assert a.equals(simulate_identification(eva_study, plan, seed=4))
    assert not a.equals(simulate_identification(eva_study, plan, seed=5))


def _with_confusion(study, confusion):
    ident = study.simulation.identification.model_copy(update={"confusion": confusion})
    sim = study.simulation.model_copy(update={"identification": ident})
    return study.model_copy(update={"simulation": sim})


def test_custom_profile_and_errors(eva_study):
    perfect = {e: {e: 1.0} for e in eva_study.emotions}
    out = simulate_identification(_with_confusion(eva_study, perfect), _plan(5), seed=0)
    assert (out["response"] == out["emotion"]).all()
    with pytest.raises(ConfigError, match=r"confusion.angry: missing"):
        confusion_matrix(_with_confusion(eva_study, {"happy": {"happy": 1.0}}))
    bad = {**perfect, "sad": {"sad": 0.0}}
    with pytest.raises(ConfigError, match=r"confusion.sad: all weights are 0"):
        confusion_matrix(_with_confusion(eva_study, bad))
    other = eva_study.model_copy(update={"emotions": ("calm", "tense")})
    with pytest.raises(ConfigError, match="give a confusion profile"):
        confusion_matrix(other)
