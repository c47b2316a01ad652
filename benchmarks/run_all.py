"""Run every ``benchmarks/bench_*.py`` and print one table of ratios against baselines.

Each script exposes ``run(quick: bool) -> list[dict]`` with rows ``benchmark, subject,
baseline, subject_median_s, baseline_median_s, ratio`` (subject time / baseline time, both
measured in the same run). Usage: ``python benchmarks/run_all.py [--quick] [--only NAME]``.
"""

from __future__ import annotations

import argparse
import importlib
import statistics
import sys
import time
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent


def median_time(fn, repeats: int) -> float:
    """Median wall time (s) of ``repeats`` calls of ``fn()``."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def run_script(run, description: str | None) -> None:
    """One benchmark script's command line: ``[--quick]``, then its rows as a table."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--quick", action="store_true")
    print_table(run(parser.parse_args().quick))


def print_table(rows: list[dict]) -> None:
    """Print benchmark rows as an aligned text table."""
    header = ("benchmark", "subject", "baseline", "subject median", "baseline median", "ratio")
    lines = [header]
    for r in rows:
        lines.append((
            str(r["benchmark"]), str(r["subject"]), str(r["baseline"]),
            _fmt_s(r["subject_median_s"]), _fmt_s(r["baseline_median_s"]),
            f"{r['ratio']:.3g}x" if r.get("ratio") is not None else "-",
        ))
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    for k, line in enumerate(lines):
        print("  ".join(cell.ljust(w) for cell, w in zip(line, widths, strict=True)))
        if k == 0:
            print("  ".join("-" * w for w in widths))


def _fmt_s(seconds) -> str:
    if seconds is None:
        return "-"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} us"
    if seconds < 1:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.2f} s"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="fewer repeats, smaller sizes")
    parser.add_argument("--only", action="append", default=[], help="run only bench_NAME")
    args = parser.parse_args()
    sys.path.insert(0, str(HERE))
    scripts = sorted(p.stem for p in HERE.glob("bench_*.py"))
    if args.only:
        scripts = [s for s in scripts if s.removeprefix("bench_") in args.only]
    rows, failed = [], []
    for name in scripts:
        t0 = time.perf_counter()
        try:
            module = importlib.import_module(name)
            rows.extend(module.run(args.quick))
        except Exception:  # report and go on: one broken benchmark must not hide the rest
            failed.append(name)
            traceback.print_exc()
        print(f"# {name}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    print_table(rows)
    if failed:
        print(f"\nfailed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
