"""The questionnaire analysis of the paper's Section 5.3, from long-format responses.

For every scenario x item cell: a Friedman test with condition as the within factor (after
listwise deletion of participants missing a condition in that cell), a Wilcoxon signed-rank
test for every pair of conditions (on the participants who answered both), corrected over the
pairs of the cell, and descriptives per condition. The tables have the column layouts of the
design brief (``friedman.csv``, ``wilcoxon.csv``, ``descriptives.csv``).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from evakit.errors import AnalysisError
from evakit.stats.descriptives import describe
from evakit.stats.friedman import friedman
from evakit.stats.multiple import CORRECTIONS, adjust
from evakit.stats.wilcoxon import WILCOXON_METHODS, wilcoxon_signed_rank

REQUIRED_COLUMNS = ("participant", "scenario", "condition", "item", "response")
FRIEDMAN_COLUMNS = ("scenario", "item", "n", "chi2", "df", "p", "kendall_w", "significant")
WILCOXON_COLUMNS = (
    "scenario", "item", "a", "b", "n", "statistic", "z", "p", "p_bonferroni", "effect_size_r",
    "rank_biserial", "omnibus_significant", "significant",
)
DESCRIPTIVES_COLUMNS = (
    "scenario", "item", "condition", "n", "mean", "sd", "median", "q1", "q3", "ci_low", "ci_high",
)
METHODS_COLUMNS = ("scenario", "item", "test", "a", "b", "method")


@dataclass(frozen=True)
class ResponseAnalysis:
    """Result of :func:`analyze_responses`.

    Attributes
    ----------
    friedman, wilcoxon, descriptives : pandas.DataFrame
        One row per test / per cell and condition, in the design brief's column layouts
        (``FRIEDMAN_COLUMNS``, ``WILCOXON_COLUMNS``, ``DESCRIPTIVES_COLUMNS``), cells in the
        order of ``scenarios`` x ``items``, pairs in ``itertools.combinations(conditions, 2)``
        order.
    methods : pandas.DataFrame
        How each p-value was computed: ``scenario, item, test ("friedman"/"wilcoxon"), a, b,
        method`` (a, b empty for Friedman), one row per row of ``friedman`` then ``wilcoxon``.
    p_adjusted : pandas.Series
        The p-values adjusted by ``correction`` (aligned with ``wilcoxon``'s index); equal to
        ``wilcoxon.p_bonferroni`` for Bonferroni, Holm's for Holm, the raw p for none.
    scenarios, conditions, items : tuple of str
        The orders used.
    alpha, correction, p_method, posthoc_requires_omnibus, bootstrap_resamples, seed
        The options.
    notes : tuple of str
        One line per cell where participants were left out of the Friedman test.
    """

    friedman: object
    wilcoxon: object
    descriptives: object
    methods: object
    p_adjusted: object
    scenarios: tuple[str, ...]
    conditions: tuple[str, ...]
    items: tuple[str, ...]
    alpha: float
    correction: str
    p_method: str
    posthoc_requires_omnibus: bool
    bootstrap_resamples: int
    seed: int
    notes: tuple[str, ...] = field(default=())

    @property
    def pairs_per_cell(self) -> int:
        """``m``: the number of condition pairs in a cell."""
        k = len(self.conditions)
        return k * (k - 1) // 2

    @property
    def posthoc_threshold(self) -> float:
        """Per-comparison threshold: ``alpha / m`` for Bonferroni, ``alpha`` otherwise."""
        m = self.pairs_per_cell
        return self.alpha / m if self.correction == "bonferroni" and m else self.alpha


def analyze_responses(
    responses,
    *,
    conditions=None,
    scenarios=None,
    items=None,
    alpha: float = 0.05,
    correction: str = "bonferroni",
    p_method: str = "r",
    posthoc_requires_omnibus: bool = True,
    bootstrap_resamples: int = 2000,
    seed: int = 0,
) -> ResponseAnalysis:
    """Friedman, post hoc Wilcoxon and descriptives per scenario x item cell.

    Parameters
    ----------
    responses : pandas.DataFrame
        Long format: ``participant, scenario, condition, item, response`` (extra columns are
        ignored). ``response`` must be numeric; NaN or empty = missing answer.
    conditions, scenarios, items : sequence of str, optional
        Orders (default: order of first appearance in ``responses``). Values in the data
        that are not listed are an error; listed values absent from the data are kept (their
        tests are NaN with ``n = 0``).
    alpha : float, default 0.05
        Significance level of the Friedman test and family-wise level of the post hocs.
    correction : {"bonferroni", "holm", "none"}, default "bonferroni"
        Correction over the ``m`` pairs of a cell. ``p_bonferroni`` is always the Bonferroni
        p ``min(1, m p)``; ``significant`` follows ``correction``.
    p_method : {"r", "scipy", "spss"}, default "r"
        Wilcoxon p-values (see :func:`evakit.stats.wilcoxon.wilcoxon_signed_rank`).
    posthoc_requires_omnibus : bool, default True
        A pair is significant only where its cell's Friedman test is.
    bootstrap_resamples : int, default 2000
        Resamples of the bootstrap CI of the mean.
    seed : int, default 0
        Seed of the bootstrap (row ``i`` of ``descriptives`` uses ``default_rng([seed, i])``).

    Returns
    -------
    ResponseAnalysis

    Raises
    ------
    AnalysisError
        Missing columns, non-numeric answers, duplicate answers, unknown ids, bad options
        (``bad_input=True``).

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"participant": [1, 1, 2, 2, 3, 3],
    ...                    "scenario": "s", "item": "Q1",
    ...                    "condition": ["a", "b"] * 3, "response": [1, 3, 2, 5, 2, 6]})
    >>> res = analyze_responses(df, bootstrap_resamples=200)
    >>> row = res.wilcoxon.iloc[0]
    >>> row["a"], row["b"], float(row["statistic"]), float(row["p"])
    ('a', 'b', 0.0, 0.25)
    """
    import pandas as pd

    _check_options(alpha, correction, p_method, bootstrap_resamples)
    df = _validated(responses)
    sc = _order("scenarios", scenarios, df["scenario"])
    co = _order("conditions", conditions, df["condition"])
    it = _order("items", items, df["item"])
    if len(co) < 2:
        raise AnalysisError(
            f"analyze_responses needs at least 2 conditions; got {len(co)} ({', '.join(co)}).",
            bad_input=True,
        )
    pairs = list(itertools.combinations(co, 2))
    fr_rows, wx_rows, de_rows, me_rows, p_adj = [], [], [], [], []
    cube = _cube(df, sc, it, co)  # [participants, scenarios, items, conditions], NaN = missing
    row_i = 0
    notes: list[str] = []
    for si, s in enumerate(sc):
        for qi, q in enumerate(it):
            wide = cube[:, si, qi, :]
            complete = wide[~np.isnan(wide).any(axis=1)]
            fr = friedman(complete) if complete.shape[0] else None
            if fr is None:
                fr_vals = dict(n=0, chi2=np.nan, df=len(co) - 1, p=np.nan, kendall_w=np.nan)
                fr_method = "no complete participant"
            else:
                fr_vals = dict(n=fr.n, chi2=fr.statistic, df=fr.df, p=fr.p, kendall_w=fr.kendall_w)
                fr_method = fr.method
            omnibus = bool(np.isfinite(fr_vals["p"]) and fr_vals["p"] < alpha)
            fr_rows.append(dict(scenario=s, item=q, **fr_vals, significant=omnibus))
            answered = int((~np.isnan(wide)).any(axis=1).sum())
            if answered > complete.shape[0]:
                notes.append(
                    f"{s} {q}: {answered - complete.shape[0]} of {answered} participants lack "
                    f"an answer in some condition and are left out of the Friedman test "
                    f"(listwise deletion); the Wilcoxon pairs use everyone with both answers."
                )
            me_rows.append(dict(scenario=s, item=q, test="friedman", a="", b="", method=fr_method))

            cell = []
            for a, b in pairs:
                res = wilcoxon_signed_rank(wide[:, co.index(a)], wide[:, co.index(b)], p_method)
                cell.append((a, b, res))
            ps = np.array([r.p for _, _, r in cell])
            m = len(pairs)
            p_bonf = np.minimum(1.0, m * ps)
            adj = adjust(ps, correction)
            for (a, b, res), pb, pa in zip(cell, p_bonf, adj, strict=True):
                sig_pair = bool(np.isfinite(pa) and pa < alpha)
                if posthoc_requires_omnibus:
                    sig_pair = sig_pair and omnibus
                wx_rows.append(dict(
                    scenario=s, item=q, a=a, b=b, n=res.n, statistic=res.statistic, z=res.z,
                    p=res.p, p_bonferroni=float(pb), effect_size_r=res.effect_size_r,
                    rank_biserial=res.rank_biserial, omnibus_significant=omnibus,
                    significant=sig_pair,
                ))
                p_adj.append(float(pa))
                me_rows.append(dict(scenario=s, item=q, test="wilcoxon", a=a, b=b,
                                    method=res.method))
            for ci, c in enumerate(co):
                rng = np.random.default_rng([seed, row_i])
                d = describe(wide[:, ci], rng=rng,
                             resamples=bootstrap_resamples)
                de_rows.append(dict(scenario=s, item=q, condition=c, n=d.n, mean=d.mean, sd=d.sd,
                                    median=d.median, q1=d.q1, q3=d.q3, ci_low=d.ci_low,
                                    ci_high=d.ci_high))
                row_i += 1
    friedman_df = pd.DataFrame(fr_rows, columns=list(FRIEDMAN_COLUMNS))
    wilcoxon_df = pd.DataFrame(wx_rows, columns=list(WILCOXON_COLUMNS))
    descr_df = pd.DataFrame(de_rows, columns=list(DESCRIPTIVES_COLUMNS))
    for frame, cols in ((friedman_df, ("n", "df")), (wilcoxon_df, ("n",)), (descr_df, ("n",))):
        for col in cols:
            frame[col] = frame[col].astype("int64")
    return ResponseAnalysis(
        friedman=friedman_df,
        wilcoxon=wilcoxon_df,
        descriptives=descr_df,
        methods=pd.DataFrame(me_rows, columns=list(METHODS_COLUMNS)),
        p_adjusted=pd.Series(p_adj, index=wilcoxon_df.index, name=f"p_{correction}"),
        scenarios=sc,
        conditions=co,
        items=it,
        alpha=float(alpha),
        correction=correction,
        p_method=p_method,
        posthoc_requires_omnibus=bool(posthoc_requires_omnibus),
        bootstrap_resamples=int(bootstrap_resamples),
        seed=int(seed),
        notes=tuple(notes),
    )


def _cube(df, scenarios, items, conditions) -> np.ndarray:
    """Answers as an array ``[participant, scenario, item, condition]`` (NaN where absent)."""
    import pandas as pd

    p_codes, participants = pd.factorize(df["participant"], sort=False)
    idx = []
    for col, order in (("scenario", scenarios), ("item", items), ("condition", conditions)):
        idx.append(pd.Index(order).get_indexer(df[col]))
    cube = np.full((len(participants), len(scenarios), len(items), len(conditions)), np.nan)
    keep = np.all([i >= 0 for i in idx], axis=0)
    cube[p_codes[keep], idx[0][keep], idx[1][keep], idx[2][keep]] = df["response"].to_numpy(
        dtype=float)[keep]
    return cube


def _check_options(alpha, correction, p_method, resamples) -> None:
    def bad(name, expected, got):
        raise AnalysisError(
            f"The '{name}' parameter of analyze_responses must be {expected}. "
            f"Got {got!r} instead.",
            bad_input=True,
        )

    if not (isinstance(alpha, int | float) and 0 < alpha < 1):
        bad("alpha", "a float in (0, 1)", alpha)
    if correction not in CORRECTIONS:
        bad("correction", f"one of {CORRECTIONS}", correction)
    if p_method not in WILCOXON_METHODS:
        bad("p_method", f"one of {WILCOXON_METHODS}", p_method)
    if not isinstance(resamples, int) or isinstance(resamples, bool) or resamples < 1:
        bad("bootstrap_resamples", "a positive int", resamples)


def _validated(responses):
    import pandas as pd

    if not isinstance(responses, pd.DataFrame):
        raise AnalysisError(
            f"The 'responses' parameter of analyze_responses must be a pandas DataFrame. "
            f"Got {type(responses).__name__} instead.",
            bad_input=True,
        )
    missing = [c for c in REQUIRED_COLUMNS if c not in responses.columns]
    if missing:
        raise AnalysisError(
            f"responses lack the column(s) {', '.join(missing)}; expected the long format "
            f"{', '.join(REQUIRED_COLUMNS)} (got {', '.join(map(str, responses.columns))}).",
            bad_input=True,
        )
    df = responses.loc[:, list(REQUIRED_COLUMNS)].copy()
    df = df.reset_index(drop=True)
    for col in ("participant", "scenario", "condition", "item"):
        bad = df[col].isna()
        if bad.any():
            i = int(np.flatnonzero(bad.to_numpy())[0])
            raise AnalysisError(
                f"responses row {i + 1}: column '{col}' is empty; every answer needs a "
                f"participant, scenario, condition and item.",
                bad_input=True,
            )
        if col != "participant":
            df[col] = df[col].astype(str)
    raw = df["response"]
    blank = raw.isna() | raw.astype(str).str.strip().eq("")
    num = pd.to_numeric(raw.where(~blank), errors="coerce")
    bad = num.isna() & ~blank
    if bad.any():
        i = int(np.flatnonzero(bad.to_numpy())[0])
        raise AnalysisError(
            f"responses row {i + 1}, column 'response': '{raw.iloc[i]}' is not a number "
            f"(expected a numeric answer, or empty for a missing one).",
            bad_input=True,
        )
    if np.isinf(num.to_numpy(dtype=float)).any():
        i = int(np.flatnonzero(np.isinf(num.to_numpy(dtype=float)))[0])
        raise AnalysisError(
            f"responses row {i + 1}, column 'response': infinite value.", bad_input=True
        )
    df["response"] = num.astype(float)
    key = ["participant", "scenario", "condition", "item"]
    dup = df.duplicated(key, keep="first")
    if dup.any():
        i = int(np.flatnonzero(dup.to_numpy())[0])
        r = df.iloc[i]
        raise AnalysisError(
            f"responses row {i + 1}: a second answer of participant '{r['participant']}' to "
            f"item '{r['item']}' in scenario '{r['scenario']}', condition '{r['condition']}'; "
            f"expected one answer per participant, scenario, condition and item.",
            bad_input=True,
        )
    return df


def _order(name: str, given, column) -> tuple[str, ...]:
    present = tuple(dict.fromkeys(column.tolist()))
    if given is None:
        return present
    order = tuple(str(v) for v in given)
    if len(set(order)) != len(order):
        raise AnalysisError(f"The '{name}' parameter has duplicate ids: {order}.", bad_input=True)
    unknown = [v for v in present if v not in order]
    if unknown:
        raise AnalysisError(
            f"responses hold {name} {', '.join(unknown)} that are not among the expected "
            f"{name} ({', '.join(order)}).",
            bad_input=True,
        )
    return order
