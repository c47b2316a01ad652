"""Simulated perception raters: design (who rates what), determinism, the perception model."""

from __future__ import annotations

import json

import numpy as np
import pytest

from evakit.errors import GeaError
from evakit.gea.association import label_gaits, response_correlation
from evakit.gea.ratings import read_ratings
from evakit.participants.raters import (
    CUES,
    PerceptionModel,
    assign_gaits,
    expected_ratings,
    perception_cues,
    simulate_ratings,
    write_provenance,
)


def test_assignment_covers_every_gait_without_repeats():
    rng = np.random.default_rng(0)
    hands = assign_gaits(37, ratings_per_gait=4, gaits_per_rater=10, rng=rng)
    assert all(len(h) == 10 and len(set(h)) == 10 for h in hands)
    counts = np.bincount(np.concatenate(hands), minlength=37)
    assert counts.min() >= 4
    assert len(hands) == 4 * 4  # ceil(37 / 10) hands per round, 4 rounds


def test_ratings_layout_and_determinism(toy_gaits):
    a = simulate_ratings(toy_gaits, seed=4, ratings_per_gait=3)
    b = simulate_ratings(toy_gaits, seed=4, ratings_per_gait=3)
    c = simulate_ratings(toy_gaits, seed=5, ratings_per_gait=3)
    assert a.equals(b) and not a.equals(c)
    assert list(a.columns) == ["gait_id", "rater", "emotion", "rating"]
    read_ratings(a)  # valid: no duplicate triple, ratings on 1..5
    per_rater = a.groupby("rater")["gait_id"].nunique()
    assert (per_rater == 10).all()
    assert (a.groupby(["rater", "gait_id"]).size() == 4).all()  # all four emotions
    assert a.groupby("gait_id")["rater"].nunique().min() >= 3
    assert a["rating"].between(1, 5).all()


def test_cues_follow_the_visible_style(toy_gaits):
    cues = perception_cues(toy_gaits)
    assert tuple(cues.columns) == CUES
    by = cues.groupby([g.meta["intended_emotion"] for g in toy_gaits]).mean()
    # the toy walkers' sad style: slow (0.75 m/s), head 25 deg down; happy: head 8 deg up
    assert by.at["sad", "speed_mps"] == pytest.approx(0.75, rel=0.1)
    assert by.at["sad", "head_pitch_deg"] == pytest.approx(25.0, abs=3.0)
    assert by.at["happy", "head_pitch_deg"] == pytest.approx(-8.0, abs=3.0)
    assert by.at["angry", "elbow_bend"] > by.at["neutral", "elbow_bend"] + 0.05
    assert by.at["happy", "arm_swing"] > by.at["sad", "arm_swing"]


def test_expected_ratings_favour_the_shown_emotion(toy_gaits):
    mu = expected_ratings(perception_cues(toy_gaits))
    assert mu.to_numpy().min() >= 1.0 and mu.to_numpy().max() <= 5.0
    emotions = [g.meta["intended_emotion"] for g in toy_gaits]
    best = mu.idxmax(axis=1).to_numpy()
    assert np.mean(best == np.array(emotions)) > 0.85


def test_model_is_driven_by_cues_not_by_labels(toy_gaits):
    from dataclasses import replace

    relabelled = [replace(g, meta={**g.meta, "intended_emotion": "neutral"}) for g in toy_gaits]
    a = simulate_ratings(toy_gaits, seed=1, ratings_per_gait=2)
    b = simulate_ratings(relabelled, seed=1, ratings_per_gait=2)
    assert a.equals(b)


def test_more_noise_weakens_the_structure(toy_gaits):
    quiet = simulate_ratings(toy_gaits, seed=2, ratings_per_gait=10)
    noisy = simulate_ratings(
        toy_gaits, seed=2, ratings_per_gait=10, model=PerceptionModel(noise_sd=3.0)
    )
    r_quiet = response_correlation(label_gaits(quiet)).at["happy", "sad"]
    r_noisy = response_correlation(label_gaits(noisy)).at["happy", "sad"]
    assert r_quiet < r_noisy


def test_errors_and_provenance(toy_gaits, tmp_path):
    with pytest.raises(GeaError, match="at least 3 gaits"):
        simulate_ratings(toy_gaits[:2])
    with pytest.raises(GeaError, match="must be positive"):
        simulate_ratings(toy_gaits, ratings_per_gait=0)
    side = write_provenance(tmp_path / "r.csv", seed=9, model=PerceptionModel(), extra={"n": 3})
    payload = json.loads(side.read_text())
    assert side.name == "r.csv.provenance.json"
    assert payload["simulated"] is True and payload["seed"] == 9
    assert payload["model"]["noise_sd"] == PerceptionModel().noise_sd and payload["model"]["n"] == 3


def test_synthetic_library_gives_a_table1_like_structure():
    # Paper Table 1: happy-sad -0.775; neutral within 0.18 of zero with every emotion. The
    # simulated raters reproduce happy-sad and keep neutral weakly correlated (docs/gea.md).
    synth = pytest.importorskip("evakit.gait.synth")
    gaits = synth.synthesize_library(342, seed=0)
    gea = label_gaits(simulate_ratings(gaits, seed=2019))
    corr = response_correlation(gea)
    assert corr.at["happy", "sad"] < -0.65
    assert corr.at["happy", "angry"] < 0
    for e in ("happy", "angry", "sad"):
        assert abs(corr.at["neutral", e]) < 0.5
    not_expressive = int(gea["label"].isna().sum())
    assert 1 <= not_expressive <= 40  # a small share is dropped (paper: 21 of 342)
    counts = gea["label"].value_counts()
    assert set(counts.index) == {"happy", "angry", "sad", "neutral"} and counts.min() >= 40
