"""Gait features: ``compute_features`` on all gaits at once vs a per-gait loop, same run.

Input: the default synthetic library (``synthesize_library(342, seed=0)``), walk cycles found
once up front (``walk_cycle``; its time is reported on its own). Subject: one
``compute_features(gaits, cycles=...)`` call (every gait's cycle frames laid end to end, one
numpy pass). Baselines, measured in the same run:

- ``per-gait loop``: the same function called once per gait (what a caller would write with a
  per-gait feature function),
- ``per-frame loop``: a plain Python loop over gaits and frames computing the same definitions
  with numpy on single vectors (on the first 40 gaits only, scaled to 342 by gait count).

The script checks that both baselines give the subject's numbers before timing. These three
use the paper's definitions (``paper=True``). A third row times the default rig-invariant
variant (6 Hz Butterworth, 60 Hz cubic-spline resampling, landmarks; gaits of equal rate and
length together, the filter and spline as one cached matrix per rate and length,
``resample_operator``) against the paper variant on the same gaits, in the same run: warm
(the matrices cached by an earlier call, as in a session) and cold (cache cleared first).

Usage: ``python benchmarks/bench_features.py [--quick]``
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from run_all import median_time


def _per_frame(gait, start: int, end: int) -> np.ndarray:
    """The 29 features of one gait with Python loops over frames (the slow baseline)."""
    from evakit.gait import skeleton as sk
    from evakit.gait.features import MOVEMENT_JOINTS

    p = np.asarray(gait.positions, dtype=np.float64)
    up = np.array([0.0, 1.0, 0.0])

    def ang(u, v):
        return math.degrees(math.atan2(np.linalg.norm(np.cross(u, v)), float(np.dot(u, v))))

    def tri(a, b, c):
        return 0.5 * float(np.linalg.norm(np.cross(b - a, c - a)))

    rows = []
    for t in range(start, end):
        q = p[t]
        ext = q.max(axis=0) - q.min(axis=0)
        back = q[sk.ROOT] - q[sk.NECK]
        rows.append(
            [
                ext[0] * ext[1] * ext[2],
                tri(q[sk.L_HAND], q[sk.R_HAND], q[sk.NECK]),
                tri(q[sk.L_FOOT], q[sk.R_FOOT], q[sk.ROOT]),
                *(
                    float(np.linalg.norm(q[j] - q[sk.ROOT]))
                    for j in (sk.L_HAND, sk.R_HAND, sk.L_FOOT, sk.R_FOOT)
                ),
                ang(q[sk.L_SHOULDER] - q[sk.NECK], q[sk.R_SHOULDER] - q[sk.NECK]),
                ang(q[sk.NECK] - q[sk.L_SHOULDER], q[sk.R_SHOULDER] - q[sk.L_SHOULDER]),
                ang(q[sk.NECK] - q[sk.R_SHOULDER], q[sk.L_SHOULDER] - q[sk.R_SHOULDER]),
                ang(up, back),
                ang(q[sk.HEAD] - q[sk.NECK], back),
            ]
        )
    out = list(np.mean(rows, axis=0))
    out.append(
        max(float(np.linalg.norm(p[t, sk.L_FOOT] - p[t, sk.R_FOOT])) for t in range(start, end))
    )
    for _, j in MOVEMENT_JOINTS:
        x = p[:, j]
        for order in (1, 2, 3):
            d = np.diff(x, n=order, axis=0) * gait.fps**order
            out.append(
                float(np.mean([np.linalg.norm(d[t]) for t in range(start, end) if t < len(d)]))
            )
    out.append((end - start) / gait.fps)
    return np.array(out)


def run(quick: bool = False) -> list[dict]:
    """Time the subject and both baselines; return rows for ``benchmarks/run_all.py``."""
    from evakit.gait.features import compute_features, find_cycles, resample_operator
    from evakit.gait.synth import synthesize_library

    gaits = synthesize_library(342, seed=0)
    t0 = time.perf_counter()
    cycles = find_cycles(gaits)
    cycle_s = time.perf_counter() - t0
    repeats = 3 if quick else 9
    subject = compute_features(gaits, cycles=cycles, paper=True)

    def loop():
        return [compute_features([g], cycles=[c], paper=True)
                for g, c in zip(gaits, cycles, strict=True)]

    looped = np.vstack([f.to_numpy() for f in loop()])
    np.testing.assert_allclose(looped, subject.to_numpy(), rtol=1e-12)
    n_slow = 10 if quick else 40
    slow = np.vstack(
        [
            _per_frame(g, c.start, c.end)
            for g, c in zip(gaits[:n_slow], cycles[:n_slow], strict=True)
        ]
    )
    np.testing.assert_allclose(slow, subject.to_numpy()[:n_slow], rtol=1e-6, atol=1e-9)

    t_subject = median_time(lambda: compute_features(gaits, cycles=cycles, paper=True), repeats)
    t_invariant = median_time(lambda: compute_features(gaits, cycles=cycles), repeats)

    def cold():
        resample_operator.cache_clear()
        return compute_features(gaits, cycles=cycles)

    t_cold = median_time(cold, repeats)
    t_loop = median_time(loop, max(1, repeats // 3))
    t_slow = median_time(
        lambda: [
            _per_frame(g, c.start, c.end)
            for g, c in zip(gaits[:n_slow], cycles[:n_slow], strict=True)
        ],
        1,
    ) * (len(gaits) / n_slow)
    rows = [
        {
            "benchmark": "features",
            "subject": "compute_features(paper=True), 342 gaits at once",
            "baseline": "per-gait loop of compute_features",
            "subject_median_s": t_subject,
            "baseline_median_s": t_loop,
            "ratio": t_subject / t_loop,
        },
        {
            "benchmark": "features",
            "subject": "compute_features(paper=True), 342 gaits at once",
            "baseline": f"per-frame Python loop ({n_slow} gaits, scaled to 342)",
            "subject_median_s": t_subject,
            "baseline_median_s": t_slow,
            "ratio": t_subject / t_slow,
        },
        {
            "benchmark": "features",
            "subject": "compute_features, rig-invariant (default), 342 gaits",
            "baseline": "compute_features, paper=True, 342 gaits at once",
            "subject_median_s": t_invariant,
            "baseline_median_s": t_subject,
            "ratio": t_invariant / t_subject,
        },
        {
            "benchmark": "features",
            "subject": "the same, resample_operator cache cleared first (cold)",
            "baseline": "compute_features, paper=True, 342 gaits at once",
            "subject_median_s": t_cold,
            "baseline_median_s": t_subject,
            "ratio": t_cold / t_subject,
        },
    ]
    print(f"walk_cycle of 342 gaits (once, not part of the ratio): {cycle_s * 1e3:.0f} ms")
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args()
    rows = run(quick=args.quick)
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from run_all import print_table

    print_table(rows)


if __name__ == "__main__":
    main()
