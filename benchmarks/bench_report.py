"""Whole report of the paper-sized study vs the statistics alone, measured in the same run.

The study: ``configs/eva2019.yaml`` (30 participants, 4 scenarios x 5 items, 3 conditions,
bootstrap 2000 resamples, identification task of 8 agents per participant), answers simulated by
``evakit.participants``. Subject: :func:`evakit.report.build.build_report` (statistics, every CSV,
both figures as PNG + SVG, report.md, report.html, report.json, the paper's tables beside).
Baseline: :func:`evakit.report.build.run_statistics` (the same statistics, no files).

A second pair of rows times fresh processes (imports included): ``evakit analyze`` on the same
answers written as CSV vs a process that only reads the CSV and runs the statistics. Both run
with byte-code caching into a temporary ``PYTHONPYCACHEPREFIX`` (warmed by one untimed run), as
an installed package would have its ``.pyc`` files; without it (``PYTHONDONTWRITEBYTECODE=1``)
every fresh process recompiles pandas, SciPy and matplotlib, which takes longer than the report.

Usage: ``python benchmarks/bench_report.py [--quick]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CONFIG = "eva2019"  # the built-in config (evakit.config.builtin)


def paper_sized_study():
    """(study, responses, identification answers) of a simulated paper-sized study."""
    from evakit.config import load_study
    from evakit.design.schedule import build_schedule
    from evakit.participants.identification_answers import simulate_identification
    from evakit.participants.responses import simulate_responses

    study = load_study(CONFIG)
    schedule = build_schedule(study, participants=study.participants.count, seed=study.seed)
    responses = simulate_responses(study, schedule.trials, seed=study.seed)
    ident = simulate_identification(study, schedule.identification, seed=study.seed)
    return study, responses, ident


def _median_time(fn, repeats: int) -> tuple[float, float]:
    """Median wall time and median CPU time (this process and its children) of ``fn()``.

    The CPU time tells the cost when the machine is shared: on a loaded machine the wall time
    grows with the other jobs, the CPU time does not.
    """
    walls, cpus = [], []
    for _ in range(repeats):
        c0 = _cpu()
        t0 = time.perf_counter()
        fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(_cpu() - c0)
    return statistics.median(walls), statistics.median(cpus)


def _cpu() -> float:
    import resource

    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _row(subject: str, baseline: str, s: tuple[float, float], b: tuple[float, float]) -> dict:
    return dict(
        benchmark="report", subject=subject, baseline=baseline, subject_median_s=s[0],
        baseline_median_s=b[0], ratio=s[0] / b[0], subject_cpu_s=s[1], baseline_cpu_s=b[1],
    )


_STATS_ONLY = """
import sys
from evakit.report.longformat import read_responses_csv, read_identification_csv
from evakit.report.build import run_statistics
from evakit.report.spec import spec_from_data
r = read_responses_csv(sys.argv[1]); i = read_identification_csv(sys.argv[2])
run_statistics(r, i, spec_from_data(r, i))
"""


def run(quick: bool = False) -> list[dict]:
    """Median times of the whole report and of the statistics alone (in-process and fresh)."""
    from evakit.report.build import build_report, run_statistics
    from evakit.report.spec import spec_from_study

    study, responses, ident = paper_sized_study()
    spec = spec_from_study(study)
    repeats = 2 if quick else 5
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "report"
        build_report(responses, ident, spec=spec, out_dir=out)  # warm-up (imports, fonts)
        subject = _median_time(
            lambda: build_report(responses, ident, spec=spec, out_dir=out), repeats
        )
        baseline = _median_time(lambda: run_statistics(responses, ident, spec), repeats)
        rows.append(_row("build_report, paper-sized study + figures", "statistics alone",
                         subject, baseline))
        resp_csv, ident_csv = Path(tmp) / "responses.csv", Path(tmp) / "ident.csv"
        responses.to_csv(resp_csv, index=False)
        ident.to_csv(ident_csv, index=False)
        cli = [sys.executable, "-m", "evakit.cli", "analyze", str(resp_csv),
               "--identification", str(ident_csv), "-o", str(Path(tmp) / "cli")]
        stats_only = [sys.executable, "-c", _STATS_ONLY, str(resp_csv), str(ident_csv)]
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        env["PYTHONPYCACHEPREFIX"] = str(Path(tmp) / "pycache")

        def fresh(cmd):
            return lambda: subprocess.run(cmd, check=True, capture_output=True, cwd=REPO,
                                          env=env)

        fresh(cli)()  # warm the byte-code cache (untimed)
        cold_repeats = 1 if quick else 3
        subject = _median_time(fresh(cli), cold_repeats)
        baseline = _median_time(fresh(stats_only), cold_repeats)
        rows.append(_row("evakit analyze, fresh process", "statistics alone, fresh process",
                         subject, baseline))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args()
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from run_all import print_table

    rows = run(quick=args.quick)
    print_table(rows)
    print()
    for r in rows:
        print(f"CPU time (median): {r['subject']}: {r['subject_cpu_s']:.2f} s; "
              f"{r['baseline']}: {r['baseline_cpu_s']:.2f} s")
    print("Target: the paper-sized study with all figures in under 5 s.")


if __name__ == "__main__":
    main()
