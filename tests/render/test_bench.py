"""The render benchmark's rows (timings are measured, not asserted)."""

from __future__ import annotations

import pytest

KEYS = {"benchmark", "subject", "baseline", "subject_median_s", "baseline_median_s", "ratio"}


def test_bench_rows_have_the_common_layout():
    from evakit.render.bench import format_rows, run_bench

    rows = run_bench(quick=True, n_agents=2, width=32, height=24, repeats=1, frames=2)
    assert [r["benchmark"] for r in rows] == ["render_frame", "render_setup"]
    for r in rows:
        assert set(r) >= KEYS
        assert r["subject_median_s"] > 0 and r["baseline_median_s"] > 0
        assert r["ratio"] == pytest.approx(r["subject_median_s"] / r["baseline_median_s"])
    assert rows[0]["overhead_pct"] == pytest.approx(100 * (rows[0]["ratio"] - 1))
    assert "overhead" in format_rows(rows)
