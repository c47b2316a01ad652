"""The ordinal response model: probabilities, shape, determinism, effects, estimation."""

from __future__ import annotations

import numpy as np
import pytest

from evakit.design.schedule import build_schedule
from evakit.participants.responses import OrdinalModel, simulate_responses


@pytest.fixture(scope="module")
def model(hand_tuned_study):
    return OrdinalModel.from_study(hand_tuned_study)


def test_from_study_reads_the_config(hand_tuned_study, model):
    assert model.shape == (4, 5, 3)
    assert model.items == ("Q1", "Q2", "Q3", "Q4", "Q5")
    rm = hand_tuned_study.simulation.responses
    i, c = model.items.index("Q2"), model.conditions.index("eva-g")
    assert model.condition_effects[i, c] == rm.condition_effects["Q2"]["eva-g"]
    assert model.condition_effects[:, 0].tolist() == [0.0] * 5  # baseline
    s = model.scenarios.index("garden")
    assert model.location[s, i, c] == pytest.approx(
        rm.item_effects["Q2"] + rm.scenario_effects["garden"]
        + rm.scenario_condition_scale["garden"] * rm.condition_effects["Q2"]["eva-g"])
    # default cut-points: 6 for a 7-point scale, 1 apart, centred on 0
    np.testing.assert_allclose(model.cutpoints[0], [-2.5, -1.5, -0.5, 0.5, 1.5, 2.5])


def test_answer_probabilities_match_the_normal_cdf(hand_tuned_study):
    """With no participant spread, P(answer = k) = Phi(c_k - mu) - Phi(c_{k-1} - mu)."""
    base = OrdinalModel.from_study(hand_tuned_study)
    m = OrdinalModel(
        scenarios=base.scenarios, items=base.items, conditions=base.conditions,
        participant_sd=0.0, noise_sd=1.0, item_effects=np.zeros(5),
        scenario_effects=np.zeros(4), condition_effects=np.zeros((5, 3)),
        scenario_condition_scale=np.ones(4), cutpoints=base.cutpoints,
        scale_min=base.scale_min,
    )
    x = m.sample(np.random.default_rng(0), 2000)  # 2000 x 60 answers
    freq = np.bincount(x.ravel(), minlength=8)[1:] / x.size
    # scipy.stats.norm.cdf at the cut-points -2.5..2.5 (mu = 0):
    # diff([0, .00621, .06681, .30854, .69146, .93319, .99379, 1])
    expected = [0.00621, 0.06060, 0.24173, 0.38292, 0.24173, 0.06060, 0.00621]
    np.testing.assert_allclose(freq, expected, atol=0.004)
    np.testing.assert_allclose(m.expected_means(), 4.0, atol=1e-12)


def test_sample_shape_dtype_and_determinism(model):
    a = model.sample(np.random.default_rng(5), 7)
    assert a.shape == (7, 4, 5, 3) and a.dtype == np.int64
    assert a.min() >= 1 and a.max() <= 7
    r = model.sample(np.random.default_rng(5), 7, reps=3)
    assert r.shape == (3, 7, 4, 5, 3)
    np.testing.assert_array_equal(model.sample(np.random.default_rng(5), 7), a)
    assert not np.array_equal(model.sample(np.random.default_rng(6), 7), a)


def test_simulated_means_follow_fig8_shape(model):
    """EVA-G > EVA-O > Baseline on Q2 (awareness) and Q5 (emotions) in every scenario."""
    x = model.sample(np.random.default_rng(1), 30, reps=200)
    means = x.mean(axis=(0, 1))  # [S, I, C]
    exact = model.expected_means()
    np.testing.assert_allclose(means, exact, atol=0.05)
    b, o, g = (model.conditions.index(c) for c in ("baseline", "eva-o", "eva-g"))
    for item in ("Q2", "Q5"):
        i = model.items.index(item)
        assert (exact[:, i, g] > exact[:, i, o]).all() and (exact[:, i, o] > exact[:, i, b]).all()
        assert (means[:, i, g] > means[:, i, o]).all() and (means[:, i, o] > means[:, i, b]).all()
    # larger effects for awareness and emotions than for presence (Q1)
    q1, q2, q5 = (model.items.index(q) for q in ("Q1", "Q2", "Q5"))
    gap = exact[..., g] - exact[..., b]
    assert (gap[:, q2] > gap[:, q1]).all() and (gap[:, q5] > gap[:, q1]).all()
    # smaller condition effects in the small scenarios (garden, scifi)
    crossing, garden = model.scenarios.index("crossing"), model.scenarios.index("garden")
    assert gap[garden, q2] < gap[crossing, q2]


def test_participant_intercepts_correlate_answers(model):
    x = model.sample(np.random.default_rng(2), 400).reshape(400, -1).astype(float)
    assert model.participant_sd == 0.6 and model.noise_sd == 1.0  # configs/eva2019.yaml
    # each answer's latent variance is 0.6^2 + 1 = 1.36; the shared part 0.36 gives a
    # latent within-participant correlation of 0.36 / 1.36 = 0.265 (ordinal: a bit less)
    corr = np.corrcoef(x[:, 0], x[:, 7])[0, 1]
    assert 0.12 < corr < 0.4


def test_simulate_responses_follows_schedule(hand_tuned_study):
    sched = build_schedule(hand_tuned_study, participants=4, seed=3)
    df = simulate_responses(hand_tuned_study, sched.trials, seed=11)
    assert list(df.columns) == ["participant", "scenario", "condition", "item", "response"]
    assert len(df) == 4 * 12 * 5
    p1 = df[df.participant == "P01"]
    order = sched.trials[sched.trials.participant == "P01"][["scenario", "condition"]]
    assert list(map(tuple, p1[["scenario", "condition"]].drop_duplicates().to_numpy())) == list(
        map(tuple, order.to_numpy()))
    again = simulate_responses(hand_tuned_study, sched.trials, seed=11)
    assert df.equals(again)
    assert not df.equals(simulate_responses(hand_tuned_study, sched.trials, seed=12))


def test_missing_rate(hand_tuned_study):
    rm = hand_tuned_study.simulation.responses.model_copy(update={"missing_rate": 0.2})
    sim = hand_tuned_study.simulation.model_copy(update={"responses": rm})
    study = hand_tuned_study.model_copy(update={"simulation": sim})
    sched = build_schedule(study, participants=20, seed=3)
    df = simulate_responses(study, sched.trials, seed=1)
    assert abs(len(df) / 1200 - 0.8) < 0.04


def test_fit_recovers_effects(hand_tuned_study, model):
    sched = build_schedule(hand_tuned_study, participants=30, seed=3)
    df = simulate_responses(hand_tuned_study, sched.trials, seed=4)
    fitted = OrdinalModel.fit(df, hand_tuned_study)
    assert fitted.shape == model.shape
    # condition effects per item (fit ignores the per-scenario multipliers, so the truth it
    # estimates is about the mean multiplier times the configured effect). Each effect
    # rests on 120 answers per condition, so its standard error is about 0.14: allow 3 SE.
    truth = model.condition_effects * model.scenario_condition_scale.mean()
    assert np.abs(fitted.condition_effects - truth).max() < 0.45
    assert np.abs(fitted.condition_effects - truth).mean() < 0.15
    assert fitted.participant_sd == pytest.approx(model.participant_sd, abs=0.25)
    # cut-points roughly the default's (-2.5..2.5), after the location shift of item effects
    shift = np.mean(fitted.item_effects - model.item_effects)
    np.testing.assert_allclose(fitted.cutpoints[0] - shift, model.cutpoints[0], atol=0.45)
    # the fitted model reproduces the observed item x condition means (120 answers each)
    observed = df.groupby(["item", "condition"])["response"].mean().unstack()
    observed = observed.loc[list(model.items), list(model.conditions)].to_numpy()
    np.testing.assert_allclose(fitted.expected_means().mean(axis=0), observed, atol=0.12)


def test_fit_never_produces_unseen_points(hand_tuned_study):
    import pandas as pd

    rows = [(f"P{p}", s, c, i, 2 + (p + hash((s, c, i)) % 3) % 3)
            for p in range(6) for s in hand_tuned_study.scenario_ids
            for c in hand_tuned_study.condition_ids
            for i in hand_tuned_study.item_ids]
    df = pd.DataFrame(rows, columns=["participant", "scenario", "condition", "item",
                                     "response"])
    fitted = OrdinalModel.fit(df, hand_tuned_study)
    x = fitted.sample(np.random.default_rng(0), 50)
    assert set(np.unique(x)) <= {2, 3, 4}


def test_fit_errors(hand_tuned_study):
    import pandas as pd

    from evakit.errors import ConfigError

    with pytest.raises(ConfigError, match="lack column"):
        OrdinalModel.fit(pd.DataFrame({"participant": ["P01"]}), hand_tuned_study)
    df = pd.DataFrame({"participant": ["P01", "P02"], "scenario": ["mars", "garden"],
                       "condition": ["eva-g"] * 2, "item": ["Q1"] * 2, "response": [3, 4]})
    with pytest.raises(ConfigError, match="unknown scenario"):
        OrdinalModel.fit(df, hand_tuned_study)
    with pytest.raises(ConfigError, match="at least 2 participants"):
        OrdinalModel.fit(df.iloc[1:], hand_tuned_study)


def test_ordered_probit_matches_statsmodels():
    """Reference: statsmodels OrderedModel(distr="probit"), an independent implementation."""
    from statsmodels.miscmodels.ordinal_model import OrderedModel

    from evakit.participants.responses import ordered_probit

    rng = np.random.default_rng(0)
    X = np.column_stack([rng.normal(size=300), rng.integers(0, 2, 300).astype(float)])
    latent = X @ [0.8, -0.5] + rng.normal(size=300)
    codes = np.digitize(latent, [-1.0, 0.0, 1.2])
    beta, cuts, se = ordered_probit(codes, X, 4)
    ref = OrderedModel(codes, X, distr="probit").fit(method="bfgs", disp=False)
    ref_cuts = ref.model.transform_threshold_params(ref.params)[1:-1]
    np.testing.assert_allclose(beta, ref.params[:2], atol=2e-4)
    np.testing.assert_allclose(cuts, ref_cuts, atol=2e-4)
    np.testing.assert_allclose(se, ref.bse[:2], rtol=0.15)  # OPG vs Hessian standard errors


def test_ordered_probit_matches_r_polr():
    """Reference: R 4 MASS::polr(method = "probit") on the same 300 answers.

    Made with: the data below written to CSV (y, x1, x2), then in R
    ``d$y <- factor(d$y, ordered = TRUE); m <- polr(y ~ x1 + x2, data = d, method = "probit",
    Hess = TRUE); coef(m); m$zeta; sqrt(diag(vcov(m)))``.
    """
    from evakit.participants.responses import ordered_probit

    rng = np.random.default_rng(0)
    X = np.column_stack([rng.normal(size=300), rng.integers(0, 2, 300).astype(float)])
    codes = np.digitize(X @ [0.8, -0.5] + rng.normal(size=300), [-1.0, 0.0, 1.2])
    beta, cuts, se = ordered_probit(codes, X, 4)
    np.testing.assert_allclose(beta, [0.8005423383, -0.5114491631], atol=5e-5)
    np.testing.assert_allclose(cuts, [-1.05735395193, 0.05231292245, 1.30436057610], atol=5e-5)
    np.testing.assert_allclose(se, [0.0746345, 0.1306625], rtol=0.05)  # OPG vs Hessian


def test_fit_reads_labels_and_refuses_answers_off_the_scale(hand_tuned_study):
    # pilot answers used to be cast with astype(int): labels crashed with a ValueError and
    # out-of-range numbers (9 on a 1..7 scale) were fitted silently
    import pandas as pd

    from evakit.errors import ConfigError

    rows = [(f"P{p}", s, c, i, 1 + (p * 7 + len(s) + len(c) + int(i[1])) % 7)
            for p in range(1, 5) for s in hand_tuned_study.scenario_ids
            for c in hand_tuned_study.condition_ids for i in hand_tuned_study.item_ids]
    df = pd.DataFrame(rows, columns=["participant", "scenario", "condition", "item",
                                     "response"])
    labels = hand_tuned_study.item_scale("Q1").labels
    as_text = df.assign(response=[labels[v - 1] for v in df["response"]])
    a, b = OrdinalModel.fit(df, hand_tuned_study), OrdinalModel.fit(as_text, hand_tuned_study)
    np.testing.assert_array_equal(a.condition_effects, b.condition_effects)
    np.testing.assert_array_equal(a.cutpoints, b.cutpoints)
    bad = df.astype({"response": object})
    bad.loc[3, "response"] = 9
    bad.loc[5, "response"] = "lots"
    with pytest.raises(ConfigError, match=r"2 answer\(s\) not on the item's scale:\n  row 5: "
                                          r"item Q4: '9': an integer from 1 to 7.*\n  row 7: "
                                          r"item Q1: 'lots'"):
        OrdinalModel.fit(bad, hand_tuned_study)
