"""Ratings, eq. 1 means, labels with theta, GEA(e), Fig. 4 and Table 1.

Reference values come from R 4.2.2 (``tests/gea/reference/gea_reference.R``, which wrote
``ratings_r.csv``: 8 gaits x 5 raters x 4 emotions, seeded random ratings): ``aggregate`` for the
eq. 1 means, ``cor`` for the correlation.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from evakit.errors import GeaError
from evakit.gea.association import (
    GEA_COLUMNS,
    emotion_distribution,
    gea_sets,
    label_gaits,
    read_gea,
    response_correlation,
    write_association,
)
from evakit.gea.ratings import mean_ratings, read_ratings

REF = Path(__file__).parent / "reference" / "ratings_r.csv"

# R: aggregate(rating ~ gait_id + emotion, d, mean), columns happy, angry, sad, neutral
R_MEANS = {
    "g01": (3.4, 3.2, 2.0, 3.4),
    "g02": (2.4, 4.4, 3.8, 4.0),
    "g03": (3.0, 3.8, 3.0, 3.6),
    "g04": (2.6, 1.6, 2.8, 2.4),
    "g05": (4.2, 2.0, 2.6, 4.2),
    "g06": (2.8, 3.0, 1.8, 3.0),
    "g07": (3.2, 3.2, 3.6, 3.2),
    "g08": (3.4, 2.8, 2.4, 3.0),
}
# R: cor(w[, -1]) (Pearson)
R_COR = np.array(
    [
        [1.0000000000, -0.4041564931, -0.3253633316, 0.4032326652],
        [-0.4041564931, 1.0000000000, 0.4126763997, 0.4460475946],
        [-0.3253633316, 0.4126763997, 1.0000000000, 0.2979723393],
        [0.4032326652, 0.4460475946, 0.2979723393, 1.0000000000],
    ]
)


@pytest.fixture()
def ratings():
    return read_ratings(REF)


def test_means_match_r(ratings):
    means = mean_ratings(ratings)
    assert list(means.columns) == [
        "mean_happy",
        "mean_angry",
        "mean_sad",
        "mean_neutral",
        "n_ratings",
    ]
    for gait, row in R_MEANS.items():
        np.testing.assert_allclose(means.loc[gait].to_numpy()[:4], row, atol=1e-12)
    assert (means["n_ratings"] == 5).all()


def test_labels_threshold_highest_and_ties(ratings):
    gea = label_gaits(ratings, threshold=3.5)
    assert tuple(gea.columns) == GEA_COLUMNS
    labels = dict(zip(gea["gait_id"], gea["label"], strict=True))
    assert labels["g02"] == "angry"  # angry 4.4 > neutral 4.0 > sad 3.8, all above 3.5
    assert labels["g03"] == "angry"  # 3.8 beats neutral 3.6
    assert labels["g05"] == "happy"  # happy 4.2 ties neutral 4.2: emotion order decides
    assert labels["g07"] == "sad"  # 3.6 is the only mean above 3.5
    for gait in ("g01", "g04", "g06", "g08"):  # no mean above 3.5: listed, not expressive
        assert pd.isna(labels[gait])
    assert gea_sets(gea) == {
        "happy": ["g05"],
        "angry": ["g02", "g03"],
        "sad": ["g07"],
        "neutral": [],
    }


def test_threshold_is_strict():
    df = pd.DataFrame(
        {
            "gait_id": ["a"] * 4 + ["b"] * 4,
            "rater": ["r1"] * 8,
            "emotion": ["happy", "angry", "sad", "neutral"] * 2,
            "rating": [4, 3, 1, 1, 3, 1, 1, 1],
        }
    )
    df2 = pd.concat([df, df.assign(rater="r2", rating=[3, 3, 1, 1, 4, 1, 1, 1])])
    gea = label_gaits(read_ratings(df2), threshold=3.5)
    # a: happy mean (4 + 3) / 2 = 3.5 exactly: not above theta; b: likewise
    assert gea["label"].isna().all()
    gea = label_gaits(read_ratings(df2), threshold=3.4)
    assert list(gea["label"]) == ["happy", "happy"]


def test_distribution_and_correlation(ratings):
    gea = label_gaits(ratings, threshold=3.5)
    dist = emotion_distribution(gea)
    assert list(dist["label"]) == ["happy", "angry", "sad", "neutral", "not_expressive"]
    assert list(dist["n"]) == [1, 2, 1, 0, 4]
    np.testing.assert_allclose(dist["percent"], [25.0, 50.0, 25.0, 0.0, 50.0])
    corr = response_correlation(gea)
    assert list(corr.index) == ["happy", "angry", "sad", "neutral"]
    np.testing.assert_allclose(corr.to_numpy(), R_COR, atol=1e-9)


def test_write_association_files(ratings, tmp_path):
    gea = label_gaits(ratings)
    paths = write_association(gea, tmp_path / "out", gea_name="my_gea.csv")
    for key in (
        "gea",
        "distribution_csv",
        "distribution_png",
        "correlation_csv",
        "correlation_png",
    ):
        assert paths[key].is_file() and paths[key].stat().st_size > 0
    assert paths["distribution_png"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    back = read_gea(paths["gea"])
    assert back["label"].isna().sum() == 4
    pd.testing.assert_series_equal(back["mean_angry"], gea["mean_angry"], check_dtype=False)
    corr = pd.read_csv(paths["correlation_csv"], index_col="emotion")
    np.testing.assert_allclose(corr.to_numpy(), R_COR, atol=1e-4)


def write(tmp_path, text: str) -> Path:
    p = tmp_path / "ratings.csv"
    p.write_text(text)
    return p


HEADER = "gait_id,rater,emotion,rating\n"


@pytest.mark.parametrize(
    "body, fragment",
    [
        ("g1,r1,happy,4\ng1,r1,joyful,3\n", "line 3, column 'emotion': expected one of happy"),
        ("g1,r1,happy,6\n", "line 2, column 'rating': expected an integer from 1 to 5, got '6'"),
        ("g1,r1,happy,2.5\n", "column 'rating': expected an integer from 1 to 5, got '2.5'"),
        ("g1,r1,happy,x\n", "column 'rating'"),
        ("g1,,happy,3\n", "line 2, column 'rater': expected a non-empty value"),
        ("g1,r1,happy,3\ng1,r1,happy,4\n", "line 3, column 'emotion': expected one rating per"),
    ],
)
def test_bad_rows_name_file_line_column(tmp_path, body, fragment):
    path = write(tmp_path, HEADER + body)
    with pytest.raises(GeaError, match="ratings.csv") as err:
        read_ratings(path)
    assert fragment in str(err.value)
    assert err.value.exit_code == 2


def test_missing_column_and_file(tmp_path):
    with pytest.raises(GeaError, match="missing column"):
        read_ratings(write(tmp_path, "gait_id,rater,rating\ng,r,3\n"))
    with pytest.raises(GeaError, match="no such ratings file"):
        read_ratings(tmp_path / "nope.csv")
    with pytest.raises(GeaError, match="holds no ratings"):
        read_ratings(write(tmp_path, HEADER))


def test_custom_scale_and_dataframe_rows():
    df = pd.DataFrame({"gait_id": ["g"], "rater": ["r"], "emotion": ["sad"], "rating": [7]})
    assert read_ratings(df, scale=(1, 7))["rating"].tolist() == [7]
    with pytest.raises(GeaError, match="ratings, row 0, column 'rating'"):
        read_ratings(df)


def test_read_gea_errors(tmp_path):
    p = tmp_path / "gea.csv"
    p.write_text(",".join(GEA_COLUMNS) + "\ng1,joy,1,1,1,1,3\n")
    with pytest.raises(GeaError, match="line 2, column 'label'"):
        read_gea(p)
    p.write_text(",".join(GEA_COLUMNS) + "\ng1,sad,1,1,4,1,3\ng1,,1,1,1,1,3\n")
    with pytest.raises(GeaError, match="line 3, column 'gait_id'"):
        read_gea(p)
    p.write_text("gait_id,label\ng1,sad\n")
    with pytest.raises(GeaError, match="missing column"):
        read_gea(p)
    with pytest.raises(GeaError, match="no such gea file"):
        read_gea(tmp_path / "none.csv")


def test_correlation_needs_three_gaits():
    gea = pd.DataFrame(
        {
            "gait_id": ["a", "b"],
            "label": [np.nan, np.nan],
            "mean_happy": [1, 2],
            "mean_angry": [1, 2],
            "mean_sad": [1, 2],
            "mean_neutral": [1, 2],
            "n_ratings": [1, 1],
        }
    )
    with pytest.raises(GeaError, match="at least 3 gaits"):
        response_correlation(gea)
