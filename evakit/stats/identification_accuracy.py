"""The emotion identification task: confusion matrix, accuracy, Cohen's kappa, binomial test.

Percentages are row percentages of the confusion matrix (desired emotion x response). The
paper's Table 4 prints them with two decimals such that every row sums to 100.00: rounded
half-up, then the rounding excess of a row taken off (or added to) its largest entry; plain
rounding differs from the paper in one cell (happy/happy: 29/48 = 60.4166... rounds to 60.42,
the paper prints 60.41 so that 60.41 + 4.17 + 4.17 + 31.25 = 100). :func:`display_percent`
implements both rules.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from evakit.errors import AnalysisError

REQUIRED_COLUMNS = ("emotion", "response")
ROUNDING_RULES = ("half_up", "sum_to_100")


@dataclass(frozen=True)
class IdentificationAnalysis:
    """Result of :func:`analyze_identification`.

    Attributes
    ----------
    counts : pandas.DataFrame
        Integer counts; index = desired emotion (name ``desired``), columns = responses, both
        in ``labels`` order, empty classes kept.
    percent : pandas.DataFrame
        Row percentages of ``counts`` (unrounded; NaN for a desired emotion never shown).
    accuracy : pandas.DataFrame
        ``emotion, n, correct, accuracy`` (accuracy in percent, unrounded), one row per label
        then a row ``overall``.
    kappa : float
        Cohen's kappa of desired vs response over ``labels``.
    binomial_p : float
        Binomial test of the overall number correct against chance ``1 / k``.
    chance : float
        ``1 / k`` (a proportion).
    alternative : str
        Alternative of the binomial test (``"greater"`` by default).
    labels : tuple of str
    """

    counts: object
    percent: object
    accuracy: object
    kappa: float
    binomial_p: float
    chance: float
    alternative: str
    labels: tuple[str, ...]

    def display_percent(self, decimals: int = 2, rule: str = "sum_to_100"):
        """Row percentages as strings rounded by ``rule`` (see :func:`display_percent`)."""
        return display_percent(self.counts, decimals=decimals, rule=rule)


def analyze_identification(df, *, labels, alternative: str = "greater") -> IdentificationAnalysis:
    """Confusion matrix and accuracy of an emotion identification task.

    Parameters
    ----------
    df : pandas.DataFrame
        One row per answer with columns ``emotion`` (the desired emotion shown) and
        ``response`` (the answer); other columns (``participant``, ``agent``) are ignored.
        Rows whose response is missing are an error (drop them first if they are intended).
    labels : sequence of str
        The emotion labels in display order (e.g. ``study.emotions``); every desired emotion
        and response must be among them.
    alternative : {"greater", "two-sided", "less"}, default "greater"
        Alternative of the binomial test of overall accuracy against ``1 / len(labels)``
        (R: ``binom.test(correct, n, 1 / k, alternative = "greater")``).

    Returns
    -------
    IdentificationAnalysis

    Raises
    ------
    AnalysisError
        Missing columns, empty or unknown labels (``bad_input=True``).

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"emotion": ["happy", "happy", "sad"],
    ...                    "response": ["happy", "sad", "sad"]})
    >>> res = analyze_identification(df, labels=["happy", "angry", "sad"])
    >>> res.counts.loc["happy"].tolist()
    [1, 0, 1]
    >>> round(float(res.accuracy.set_index("emotion").loc["overall", "accuracy"]), 2)
    66.67
    """
    import pandas as pd
    from scipy.stats import binomtest

    labels = tuple(str(v) for v in labels)
    if len(labels) < 2 or len(set(labels)) != len(labels):
        raise AnalysisError(
            f"The 'labels' parameter of analyze_identification must hold at least 2 distinct "
            f"labels. Got {labels!r} instead.",
            bad_input=True,
        )
    if alternative not in ("greater", "two-sided", "less"):
        raise AnalysisError(
            f"The 'alternative' parameter of analyze_identification must be one of "
            f"('greater', 'two-sided', 'less'). Got {alternative!r} instead.",
            bad_input=True,
        )
    if not isinstance(df, pd.DataFrame):
        raise AnalysisError(
            f"analyze_identification needs a pandas DataFrame; got {type(df).__name__}.",
            bad_input=True,
        )
    missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
    if missing:
        raise AnalysisError(
            f"identification answers lack the column(s) {', '.join(missing)}; expected "
            f"participant, agent, emotion, response (got {', '.join(map(str, df.columns))}).",
            bad_input=True,
        )
    index = {lab: i for i, lab in enumerate(labels)}
    k = len(labels)
    counts = np.zeros((k, k), dtype=np.int64)
    for row, (desired, response) in enumerate(
        zip(df["emotion"].tolist(), df["response"].tolist(), strict=True), start=1
    ):
        for col, value in (("emotion", desired), ("response", response)):
            if value is None or (isinstance(value, float) and math.isnan(value)):
                raise AnalysisError(
                    f"identification answers row {row}, column '{col}': empty value.",
                    bad_input=True,
                )
            if str(value) not in index:
                raise AnalysisError(
                    f"identification answers row {row}, column '{col}': {value!r} is not an "
                    f"emotion label; expected one of {', '.join(labels)}.",
                    bad_input=True,
                )
        counts[index[str(desired)], index[str(response)]] += 1
    counts_df = pd.DataFrame(counts, index=pd.Index(labels, name="desired"),
                             columns=pd.Index(labels, name="response"))
    row_n = counts.sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        pct = np.where(row_n[:, None] > 0, 100.0 * counts / np.maximum(row_n, 1)[:, None], np.nan)
    percent_df = pd.DataFrame(pct, index=counts_df.index, columns=counts_df.columns)
    correct = np.diag(counts)
    total, total_correct = int(counts.sum()), int(correct.sum())
    acc_rows = [
        dict(emotion=lab, n=int(row_n[i]), correct=int(correct[i]),
             accuracy=100.0 * correct[i] / row_n[i] if row_n[i] else math.nan)
        for i, lab in enumerate(labels)
    ]
    acc_rows.append(dict(emotion="overall", n=total, correct=total_correct,
                         accuracy=100.0 * total_correct / total if total else math.nan))
    chance = 1.0 / k
    p = (float(binomtest(total_correct, total, chance, alternative=alternative).pvalue)
         if total else math.nan)
    return IdentificationAnalysis(
        counts=counts_df,
        percent=percent_df,
        accuracy=pd.DataFrame(acc_rows, columns=["emotion", "n", "correct", "accuracy"]),
        kappa=cohen_kappa(counts),
        binomial_p=p,
        chance=chance,
        alternative=alternative,
        labels=labels,
    )


def cohen_kappa(counts) -> float:
    """Cohen's kappa ``(p_o - p_e) / (1 - p_e)`` of a square confusion matrix of counts."""
    c = np.asarray(counts, dtype=float)
    total = c.sum()
    if total == 0:
        return math.nan
    po = np.trace(c) / total
    pe = float(np.sum(c.sum(axis=1) * c.sum(axis=0))) / total**2
    return math.nan if pe == 1 else (po - pe) / (1 - pe)


def display_percent(counts, *, decimals: int = 2, rule: str = "sum_to_100"):
    """Row percentages of a counts table as fixed-decimal strings.

    Computed in exact integer arithmetic (no binary floating-point rounding surprises).

    Parameters
    ----------
    counts : pandas.DataFrame
        Counts, rows = desired emotion.
    decimals : int, default 2
    rule : {"sum_to_100", "half_up"}, default "sum_to_100"
        ``half_up``: each percentage rounded half away from zero. ``sum_to_100``: then the
        row's excess over 100 (in units of the last decimal) is taken off (or added to) the
        row's largest entry, so each row prints a total of exactly 100; this is how the EVA
        paper's Table 4 is printed (60.41 for 29/48, with 4.17 for 2/48).

    Returns
    -------
    pandas.DataFrame of str
        Same index and columns; rows without answers are empty strings.

    Examples
    --------
    >>> import pandas as pd
    >>> c = pd.DataFrame([[29, 2, 2, 15]], columns=["happy", "angry", "sad", "neutral"])
    >>> display_percent(c, rule="half_up").iloc[0].tolist()
    ['60.42', '4.17', '4.17', '31.25']
    >>> display_percent(c).iloc[0].tolist()
    ['60.41', '4.17', '4.17', '31.25']
    """
    import pandas as pd

    if rule not in ROUNDING_RULES:
        raise AnalysisError(
            f"The 'rule' parameter of display_percent must be one of {ROUNDING_RULES}. "
            f"Got {rule!r} instead.",
            bad_input=True,
        )
    if not isinstance(decimals, int) or decimals < 0:
        raise AnalysisError(f"decimals must be a non-negative int, got {decimals!r}.",
                            bad_input=True)
    c = np.asarray(counts, dtype=object)
    scale = 10**decimals
    out = []
    for row in c:
        ints = [int(v) for v in row]
        total = sum(ints)
        if total == 0:
            out.append([""] * len(ints))
            continue
        # round(100 * scale * v / total) half up, in integers
        units = [(200 * scale * v + total) // (2 * total) for v in ints]
        if rule == "sum_to_100":
            excess = sum(units) - 100 * scale
            j = max(range(len(units)), key=lambda i: units[i])
            units[j] -= excess
        out.append([_fmt_units(u, decimals) for u in units])
    return pd.DataFrame(out, index=getattr(counts, "index", None),
                        columns=getattr(counts, "columns", None))


def _fmt_units(units: int, decimals: int) -> str:
    if decimals == 0:
        return str(units)
    sign = "-" if units < 0 else ""
    units = abs(units)
    whole, frac = divmod(units, 10**decimals)
    return f"{sign}{whole}.{frac:0{decimals}d}"
