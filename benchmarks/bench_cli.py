"""CLI start-up: ``evakit --help`` vs a bare Python interpreter start-up, in the same run.

Usage: ``python benchmarks/bench_cli.py [--quick]``
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time


def _time_command(cmd: list[str], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def run(quick: bool = False) -> list[dict]:
    """Median wall time of ``evakit --help`` and of ``python -c pass`` (the baseline)."""
    repeats = 5 if quick else 15
    python = sys.executable
    subject = _time_command([python, "-m", "evakit.cli", "--help"], repeats)
    baseline = _time_command([python, "-c", "pass"], repeats)
    return [{
        "benchmark": "cli start-up",
        "subject": "evakit --help",
        "baseline": "python -c pass",
        "subject_median_s": subject,
        "baseline_median_s": baseline,
        "ratio": subject / baseline,
    }]


def main() -> None:
    from run_all import run_script

    run_script(run, __doc__)


if __name__ == "__main__":
    main()
