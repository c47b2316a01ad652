"""Power-analysis tests: vectorised Friedman + three Wilcoxon tests over 10,000 replicates of a
30 x 3 Likert cell vs a loop of ``scipy.stats`` calls over the same replicates, same run.

Usage: ``python benchmarks/bench_power.py [--quick]``
"""

from __future__ import annotations

import statistics
import time
import warnings

import numpy as np


def _replicates(reps: int, n: int = 30, seed: int = 1) -> np.ndarray:
    """Likert answers 1..7 with a condition effect, participant intercepts, ties and zeros."""
    rng = np.random.default_rng(seed)
    latent = (rng.normal(size=(reps, n, 1)) * 0.6 + rng.normal(size=(reps, n, 3))
              + np.array([0.0, 0.3, 0.8]))
    return np.clip(np.round(latent + 4), 1, 7)


def vectorised(x: np.ndarray) -> np.ndarray:
    from evakit.stats.vectorized import friedman_batch, wilcoxon_batch

    out = [friedman_batch(x).p]
    for a, b in ((0, 1), (0, 2), (1, 2)):
        out.append(wilcoxon_batch(x[..., a], x[..., b]).p)
    return np.stack(out, axis=1)


def scipy_loop(x: np.ndarray) -> np.ndarray:
    from scipy import stats

    out = np.empty((x.shape[0], 4))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for r in range(x.shape[0]):
            m = x[r]
            out[r, 0] = stats.friedmanchisquare(m[:, 0], m[:, 1], m[:, 2]).pvalue
            for j, (a, b) in enumerate(((0, 1), (0, 2), (1, 2)), start=1):
                out[r, j] = stats.wilcoxon(m[:, a], m[:, b], correction=True).pvalue
    return out


def run(quick: bool = False) -> list[dict]:
    """Median time of the vectorised tests and of the SciPy loop on the same replicates."""
    reps = 2000 if quick else 10_000
    x = _replicates(reps)
    vectorised(x[:10])  # warm-up: imports, exact table
    subject = []
    for _ in range(3 if quick else 7):
        t0 = time.perf_counter()
        ours = vectorised(x)
        subject.append(time.perf_counter() - t0)
    baseline = []
    for _ in range(1 if quick else 3):
        t0 = time.perf_counter()
        theirs = scipy_loop(x)
        baseline.append(time.perf_counter() - t0)
    # same answers (SciPy with correction=True is R's normal approximation; n = 30 with ties)
    agree = float(np.nanmax(np.abs(ours - theirs) / np.maximum(np.abs(theirs), 1e-300)))
    s, b = statistics.median(subject), statistics.median(baseline)
    print(f"# {reps} replicates of 30 x 3: vectorised {s:.3f} s, scipy loop {b:.2f} s, "
          f"speed-up {b / s:.0f}x, max relative p difference {agree:.2e}")
    return [{
        "benchmark": f"power tests ({reps} reps, 30x3, Friedman + 3 Wilcoxon)",
        "subject": "evakit.stats.vectorized",
        "baseline": "loop of scipy.stats calls",
        "subject_median_s": s,
        "baseline_median_s": b,
        "ratio": s / b,
    }]


def main() -> None:
    from run_all import run_script

    run_script(run, __doc__)


if __name__ == "__main__":
    main()
