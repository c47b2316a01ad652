"""Rendering: frames/s of evakit's renderer vs bare pyrender calls on the same scene, same run.

640x480, 8 procedural walkers in a small street layout, shadows on, the participant's 100 deg
camera. Subject: ``SceneRenderer.render`` per frame; baseline: the same meshes and node
matrices set with ``scene.set_pose`` and drawn with ``OffscreenRenderer.render`` in a plain loop.
The OpenGL platform (EGL, else OSMesa; GPU or Mesa llvmpipe) is printed with the result.

Usage: ``python benchmarks/bench_render.py [--quick]``
"""

from __future__ import annotations

import argparse


def run(quick: bool = False) -> list[dict]:
    """Rows ``benchmark, subject, baseline, subject_median_s, baseline_median_s, ratio``."""
    from evakit.render.bench import run_bench

    return run_bench(quick=quick)


def main() -> None:
    from evakit.render.bench import format_rows

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer frames and repeats")
    args = parser.parse_args()
    print(format_rows(run(quick=args.quick)))


if __name__ == "__main__":
    main()
