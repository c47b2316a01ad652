"""Ingest of a paper-sized study (30 participants: 1800 questionnaire answers) into a fresh
study database: ``evakit.store.ingest.ingest_file`` (read, validate every value against config
and schedule, compare with the stored rows, record the schedule, write in one transaction)
vs a bare load of the same file (``pandas.read_csv`` + ``sqlite3`` ``executemany`` into one
table, no checks) measured in the same run; plus a no-op re-ingest and a Qualtrics export.

Usage: ``python benchmarks/bench_ingest.py [--quick]``
"""

from __future__ import annotations

import argparse
import shutil
import sqlite3
import statistics
import tempfile
import time
from pathlib import Path


def _bare_load(csv_path: Path, db: Path) -> int:
    import pandas as pd

    frame = pd.read_csv(csv_path)
    conn = sqlite3.connect(db, isolation_level=None)
    conn.execute("PRAGMA journal_mode = WAL")
    conn.execute("CREATE TABLE responses (participant TEXT, scenario TEXT, condition TEXT, "
                 "item TEXT, response INTEGER, PRIMARY KEY (participant, scenario, condition, "
                 "item))")
    conn.execute("BEGIN IMMEDIATE")
    conn.executemany("INSERT INTO responses VALUES (?, ?, ?, ?, ?)",
                     frame.itertuples(index=False, name=None))
    conn.execute("COMMIT")
    conn.close()
    return len(frame)


def run(quick: bool = False) -> list[dict]:
    """Median times of ingest_file and of the bare load on the same 1800-row file."""
    from evakit.config import load_study
    from evakit.design.schedule import build_schedule, write_schedule
    from evakit.participants.identification_answers import simulate_identification
    from evakit.participants.responses import simulate_responses
    from evakit.store.ingest import ingest_file
    from evakit.store.writers import write_qualtrics

    study = load_study("eva2019")
    repeats = 3 if quick else 9
    tmp = Path(tempfile.mkdtemp(prefix="evakit-bench-ingest-"))
    try:
        sched = build_schedule(study)
        template = tmp / "template"
        write_schedule(sched, template, study)
        answers = simulate_responses(study, sched.trials, seed=1)
        long_csv = tmp / "responses.csv"
        answers.to_csv(long_csv, index=False)
        ident = simulate_identification(study, sched.identification, seed=1)
        qualtrics, _ = write_qualtrics(answers, ident, tmp / "export.csv", study)

        def fresh(k: int) -> Path:
            exp = tmp / f"exp{k}"
            shutil.copytree(template, exp)
            return exp

        ingest_file(long_csv, study, kind="responses", experiment_dir=fresh(-1))  # warm-up
        _bare_load(long_csv, tmp / "warm.sqlite")
        subject, baseline, noop, qual = [], [], [], []
        for k in range(repeats):
            exp = fresh(k)
            t0 = time.perf_counter()
            result = ingest_file(long_csv, study, kind="responses", experiment_dir=exp)
            subject.append(time.perf_counter() - t0)
            assert result.added == 1800
            t0 = time.perf_counter()
            again = ingest_file(long_csv, study, kind="responses", experiment_dir=exp)
            noop.append(time.perf_counter() - t0)
            assert again.noop
            t0 = time.perf_counter()
            _bare_load(long_csv, tmp / f"bare{k}.sqlite")
            baseline.append(time.perf_counter() - t0)
            exp_q = fresh(1000 + k)
            t0 = time.perf_counter()
            ingest_file(qualtrics, study, kind="responses", experiment_dir=exp_q)
            qual.append(time.perf_counter() - t0)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    b = statistics.median(baseline)
    rows = []
    for subject_name, times in (
        ("ingest_file long, 1800 answers, fresh db", subject),
        ("ingest_file re-ingest (no-op)", noop),
        ("ingest_file qualtrics export, 1800 answers", qual),
    ):
        m = statistics.median(times)
        rows.append({
            "benchmark": "ingest", "subject": subject_name,
            "baseline": "read_csv + executemany, no checks",
            "subject_median_s": m, "baseline_median_s": b, "ratio": m / b,
        })
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="3 repeats instead of 9")
    args = parser.parse_args()
    rows = run(quick=args.quick)
    for r in rows:
        print(f"{r['subject']}: {r['subject_median_s'] * 1e3:.1f} ms; baseline "
              f"({r['baseline']}): {r['baseline_median_s'] * 1e3:.1f} ms; "
              f"ratio {r['ratio']:.2f}x")


if __name__ == "__main__":
    main()
