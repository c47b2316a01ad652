"""Procedural gait synthesis: the whole 342-gait library vectorised in one numpy pass vs the
same gaits synthesised one at a time in a Python loop (same styles, same code), same run.

Also prints the library's physical checks: worst foot slide while planted, worst bone-length
error, worst loop-seam ratio, and the mean speed per intended emotion.

Usage: ``python benchmarks/bench_synth.py [--quick]``
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def _time(fn, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def run(quick: bool = False) -> list[dict]:
    """Median time of ``synthesize_library(342)`` and of the one-gait-at-a-time loop."""
    from evakit.gait.synth import gaits_from_styles, synthesize_library
    from evakit.gait.synth_checks import bone_length_error, foot_slide, seam_discontinuity
    from evakit.gait.synth_params import draw_styles

    n = 342
    synthesize_library(8, seed=0)  # warm-up (imports)
    s, gaits = _time(lambda: synthesize_library(n, seed=0), 3 if quick else 7)

    def loop():
        styles = draw_styles(n, seed=0)
        return [gaits_from_styles(styles.take([i]))[0] for i in range(n)]

    b, looped = _time(loop, 1 if quick else 3)
    same = max(
        float(np.max(np.abs(a.positions - c.positions))) for a, c in zip(gaits, looped, strict=True)
    )
    slide = max(foot_slide(g.positions) for g in gaits)
    bone = max(bone_length_error(g.positions) for g in gaits)
    seam = max(
        seam_discontinuity(
            g.positions, [0.0, 0.0, g.meta["n_strides"] * g.meta["stride_distance_m"]]
        )
        for g in gaits
    )
    print(
        f"# {n} gaits: vectorised {s:.3f} s, loop {b:.3f} s, speed-up {b / s:.1f}x, "
        f"max |difference| {same:.1e} m"
    )
    print(
        f"# worst foot slide while planted {slide * 1000:.3f} mm, worst bone-length error "
        f"{bone * 100:.5f} %, worst seam ratio {seam:.3f}"
    )
    for emotion in ("angry", "happy", "neutral", "sad"):
        v = [g.meta["speed_mps"] for g in gaits if g.meta["intended_emotion"] == emotion]
        print(
            f"# {emotion:<8} n={len(v):3d} mean speed {np.mean(v):.2f} m/s "
            f"(range {min(v):.2f}-{max(v):.2f})"
        )
    return [
        {
            "benchmark": f"gait synthesis ({n} gaits, 2 strides, 30 fps)",
            "subject": "evakit.gait.synth.synthesize_library (vectorised)",
            "baseline": "same gaits one at a time in a loop",
            "subject_median_s": s,
            "baseline_median_s": b,
            "ratio": s / b,
        }
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args()
    import run_all

    run_all.print_table(run(args.quick))


if __name__ == "__main__":
    main()
