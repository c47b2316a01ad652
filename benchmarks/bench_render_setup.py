"""What each rendered stimulus costs besides its frames: reading the layout, freeing the context.

Two rows, each against the old way measured in the same run:

* ``load_layout`` of the built-in crossing layout read again with the same bytes (what the
  flow does per simulated trial and per rendered stimulus), against parsing and validating it
  every time (``evakit.config.load._load``, the old ``load_layout``).
* ``SceneRenderer.close`` (``evakit.render.scene.delete_offscreen``) against pyrender's
  ``OffscreenRenderer.delete``, which ends with a full ``gc.collect()``, in a process holding
  ``--objects`` live Python objects (default 500,000: about what a study's tables and a
  test session hold; a bare process has ~100,000). Each repeat opens a 64x48 renderer, draws
  one frame of an empty scene and frees it.

Usage: ``python benchmarks/bench_render_setup.py [--quick]``
"""

from __future__ import annotations

from pathlib import Path

from run_all import median_time

HELD_OBJECTS = 500_000


def _layout_rows(repeats: int) -> list[dict]:
    from evakit.config import load_layout
    from evakit.config.builtin import builtin_config
    from evakit.config.load import _load
    from evakit.config.schema import Layout

    path = builtin_config("eva2019").parent / "scenarios" / "crossing.yaml"
    assert load_layout(path) == _load(Path(path), Layout)  # the same value both ways
    cached = median_time(lambda: load_layout(path), repeats)
    parsed = median_time(lambda: _load(Path(path), Layout), repeats)
    return [{"benchmark": "load_layout, the same file again (crossing.yaml)",
             "subject": "load_layout (kept by path + bytes)",
             "baseline": "parse + validate every time",
             "subject_median_s": cached, "baseline_median_s": parsed,
             "ratio": cached / parsed}]


def _close_rows(repeats: int, held: int) -> list[dict]:
    from evakit.render.backend import import_pyrender
    from evakit.render.camera import participant_camera
    from evakit.render.scene import SceneRenderer

    import_pyrender()
    cam = participant_camera((0, 0), 1.65, (0, 8), 70.0)
    keep = [[k] for k in range(held)]  # live objects the collector has to walk

    def free_with(close):
        r = SceneRenderer([], cam, 64, 48)
        r.render(0)
        close(r)

    def pyrender_delete(r):
        r.renderer.delete()
        r.renderer = None

    subject = median_time(lambda: free_with(SceneRenderer.close), repeats)
    baseline = median_time(lambda: free_with(pyrender_delete), repeats)
    del keep
    return [{"benchmark": f"open, draw and free a renderer ({held:,} live objects)",
             "subject": "SceneRenderer.close (delete_offscreen)",
             "baseline": "OffscreenRenderer.delete (+ gc.collect)",
             "subject_median_s": subject, "baseline_median_s": baseline,
             "ratio": subject / baseline}]


def run(quick: bool = False) -> list[dict]:
    """Rows ``benchmark, subject, baseline, subject_median_s, baseline_median_s, ratio``."""
    repeats = 5 if quick else 15
    return _layout_rows(repeats * 4) + _close_rows(repeats, HELD_OBJECTS)


def main() -> None:
    from run_all import run_script

    run_script(run, __doc__)


if __name__ == "__main__":
    main()
