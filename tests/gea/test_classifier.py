"""The PEP classifier: pipeline, cross-validation with baselines on the same folds, model files.

Cross-checks are against scikit-learn used directly (``cross_val_score`` with the same splitter)
and hand counts of the fold labels (majority baseline).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from evakit.errors import GeaError
from evakit.gait.features import FEATURES, compute_features
from evakit.gea.classifier import (
    evaluate_model,
    load_model,
    make_pipeline,
    save_model,
    table2,
    train_model,
    training_data,
)


@pytest.fixture(scope="module")
def data(toy_gaits):
    features = compute_features(toy_gaits)
    labels = [g.meta["intended_emotion"] for g in toy_gaits]
    gea = pd.DataFrame({"gait_id": features.index, "label": labels})
    # two gaits without a label (not expressive) must be ignored
    gea.loc[[0, 20], "label"] = np.nan
    return features, gea


def test_pipeline_scales_to_minus_one_one_inside():
    pipe = make_pipeline(seed=3)
    scaler = pipe.named_steps["scale"]
    assert scaler.feature_range == (-1, 1)
    svm = pipe.named_steps["svm"]
    assert svm.kernel == "rbf" and svm.decision_function_shape == "ovr" and svm.random_state == 3


def test_training_data_drops_unlabelled_and_checks(data):
    features, gea = data
    X, y = training_data(features, gea)
    assert list(X.columns) == list(FEATURES) and len(X) == len(features) - 2
    with pytest.raises(GeaError, match="lacks column"):
        training_data(features.drop(columns=["cycle_time_s"]), gea)
    with pytest.raises(GeaError, match="at least two emotion labels"):
        training_data(features, gea.assign(label="sad"))
    with pytest.raises(GeaError, match="no labelled gait"):
        training_data(features, gea.assign(gait_id=[f"x{i}" for i in range(len(gea))]))
    bad = features.copy()
    bad.iloc[3, 2] = np.nan
    with pytest.raises(GeaError, match="not all finite"):
        training_data(bad, gea)


def test_evaluation_same_folds_and_sklearn_crosscheck(data):
    from sklearn.model_selection import StratifiedKFold, cross_val_score

    features, gea = data
    ev = evaluate_model(features, gea, seed=5, n_splits=5)
    assert ev.n_splits == 5
    X, y = training_data(features, gea)
    folds = ev.folds
    # every method is scored on the same test folds
    sizes = folds.pivot(index="fold", columns="method", values="n_test")
    assert (sizes.nunique(axis=1) == 1).all() and sizes["pep"].sum() == len(y)
    splitter = StratifiedKFold(n_splits=5, shuffle=True, random_state=5)
    sk = cross_val_score(make_pipeline(seed=5), X, y, cv=splitter)
    np.testing.assert_allclose(folds.loc[folds.method == "pep", "accuracy"], sk)
    # majority baseline: share of the training folds' most frequent label in each test fold
    expected = []
    for train, test in splitter.split(X, y):
        vals, counts = np.unique(y[train], return_counts=True)
        expected.append(np.mean(y[test] == vals[np.argmax(counts)]))
    np.testing.assert_allclose(folds.loc[folds.method == "majority", "accuracy"], expected)
    acc = ev.accuracy.set_index("method")["accuracy"]
    assert acc["pep"] > acc["majority"] + 0.4  # toy styles are well separated
    # out-of-fold predictions tie together the confusion matrix and per-class recall
    cm = ev.confusion_counts
    assert cm.to_numpy().sum() == len(y)
    recall = np.diag(cm.to_numpy()) / cm.sum(axis=1).to_numpy()
    np.testing.assert_allclose(ev.per_class["recall"], recall)
    np.testing.assert_allclose(ev.confusion_percent.sum(axis=1), 100.0)
    oof_acc = np.mean(ev.predictions["label"] == ev.predictions["predicted"])
    assert oof_acc == pytest.approx(np.diag(cm.to_numpy()).sum() / len(y))


def test_folds_lowered_to_smallest_class(data):
    features, gea = data
    small = gea.copy()
    sad = small.index[small["label"] == "sad"]
    small.loc[sad[3:], "label"] = np.nan  # three sad gaits left
    ev = evaluate_model(features, small, n_splits=10)
    assert ev.n_splits == 3 and "3 used" in ev.notes[0]
    small.loc[sad[1:], "label"] = np.nan
    with pytest.raises(GeaError, match="at least 2 gaits of every label"):
        evaluate_model(features, small)


def test_nested_grid_runs(data):
    features, gea = data
    ev = evaluate_model(features, gea, n_splits=3, grid=True)
    assert "nested grid search" in ev.notes[-1]
    assert ev.accuracy.set_index("method").at["pep", "accuracy"] > 0.7


def test_table2_layout(data, tmp_path):
    features, gea = data
    ev = evaluate_model(features, gea, n_splits=3)
    paper = tmp_path / "t2.csv"
    paper.write_text("method,accuracy_percent\nKarg et al. 2010,39.58\nPEP (EVA paper),70.04\n")
    table, notes = table2(ev, paper)
    assert list(table.columns) == ["method", "accuracy_percent", "source"]
    assert list(table["source"]) == ["paper"] * 2 + ["this library"] * 4
    assert table["accuracy_percent"].iloc[1] == 70.04 and not notes
    table, notes = table2(ev, tmp_path / "absent.csv")
    assert len(table) == 4 and "left out" in notes[0]


def test_train_save_load_predict(data, tmp_path):
    features, gea = data
    model = train_model(features, gea, seed=1)
    assert model.feature_names == FEATURES and set(model.labels) == {
        "happy",
        "angry",
        "sad",
        "neutral",
    }
    path = save_model(model, tmp_path / "pep" / "model.joblib")
    back = load_model(path)
    pred = back.predict(features)
    assert list(pred.columns) == ["predicted", "p_happy", "p_angry", "p_sad", "p_neutral"]
    np.testing.assert_allclose(pred.filter(like="p_").sum(axis=1), 1.0)
    labelled = gea["label"].notna().to_numpy()
    agree = np.mean(pred["predicted"].to_numpy()[labelled] == gea["label"].to_numpy()[labelled])
    assert agree > 0.9
    # seeded: training again gives identical probabilities
    again = train_model(features, gea, seed=1).predict(features)
    pd.testing.assert_frame_equal(pred, again)


def test_load_model_errors(tmp_path):
    import joblib

    with pytest.raises(GeaError, match="no such model file"):
        load_model(tmp_path / "none.joblib")
    (tmp_path / "junk.joblib").write_text("not a pickle")
    with pytest.raises(GeaError, match="not a joblib file"):
        load_model(tmp_path / "junk.joblib")
    joblib.dump({"pipeline": 1}, tmp_path / "other.joblib")
    with pytest.raises(GeaError, match="not an evakit PEP model"):
        load_model(tmp_path / "other.joblib")
