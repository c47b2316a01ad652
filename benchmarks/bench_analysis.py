"""Questionnaire analysis of a paper-sized study (30 participants, 4 scenarios x 5 items x 3
conditions): ``analyze_responses`` (Friedman + 3 Wilcoxon per cell, corrections, effect sizes,
descriptives with 2000-resample bootstrap CIs) vs pingouin's ``friedman`` + ``wilcoxon`` calls
over the same cells (tests only), in the same run.

Usage: ``python benchmarks/bench_analysis.py [--quick]``
"""

from __future__ import annotations

import itertools
import statistics
import time
import warnings

import numpy as np


def paper_sized_responses(seed: int = 0):
    import pandas as pd

    rng = np.random.default_rng(seed)
    conds = ("baseline", "eva-o", "eva-g")
    rows = []
    for p in range(1, 31):
        u = rng.normal(0, 0.6)
        for s in ("crossing", "garden", "parking", "scifi"):
            for q in ("Q1", "Q2", "Q3", "Q4", "Q5"):
                for c, shift in zip(conds, (0.0, 0.4, 0.9), strict=True):
                    y = int(np.clip(np.round(4 + u + shift + rng.normal()), 1, 7))
                    rows.append((f"P{p:02d}", s, c, q, y))
    return pd.DataFrame(rows, columns=["participant", "scenario", "condition", "item",
                                       "response"])


def pingouin_tests(df) -> int:
    import pingouin as pg

    n = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for (_, _), g in df.groupby(["scenario", "item"], sort=False):
            pg.friedman(data=g, dv="response", within="condition", subject="participant")
            wide = g.pivot(index="participant", columns="condition", values="response")
            for a, b in itertools.combinations(("baseline", "eva-o", "eva-g"), 2):
                pg.wilcoxon(wide[a], wide[b])
            n += 1
    return n


def run(quick: bool = False) -> list[dict]:
    """Median times of analyze_responses and of the pingouin loop on the same data."""
    from evakit.stats.analysis import analyze_responses

    df = paper_sized_responses()
    repeats = 3 if quick else 9
    analyze_responses(df, bootstrap_resamples=100)  # warm-up (imports)
    pingouin_tests(df)
    subject, baseline = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        analyze_responses(df)
        subject.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        pingouin_tests(df)
        baseline.append(time.perf_counter() - t0)
    s, b = statistics.median(subject), statistics.median(baseline)
    return [{
        "benchmark": "analysis of 30 participants x 4 x 5 cells x 3 conditions",
        "subject": "analyze_responses (tests + descriptives + 2000-resample bootstrap)",
        "baseline": "pingouin friedman + 3 wilcoxon per cell (tests only)",
        "subject_median_s": s,
        "baseline_median_s": b,
        "ratio": s / b,
    }]


def main() -> None:
    from run_all import run_script

    run_script(run, __doc__)


if __name__ == "__main__":
    main()
