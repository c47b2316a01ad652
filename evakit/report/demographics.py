"""The demographics of browser sessions in a report (the paper's Section 5.2.3)."""

from __future__ import annotations

from pathlib import Path

from evakit.config.schema import Study


def demographics_section(db: Path, study: Study, out: Path):
    """Summarise ``db``'s demographics into ``out``: ``(summary, files)``.

    Writes ``demographics.csv`` (``field, value, n, mean, sd, min, max``: one row per choice
    with its count, one row per number field) and appends a "Participants" section to
    ``report.md``. Returns ``(None, [])`` when no participant gave any demographics.
    """
    import pandas as pd

    from evakit.contracts.csv_out import write_frame
    from evakit.sessions.demographics import summarise_demographics
    from evakit.store.database import open_readonly

    conn = open_readonly(db)
    try:
        has = conn.execute("SELECT count(*) FROM sqlite_master WHERE name = 'demographics'"
                           ).fetchone()[0]
        summary = summarise_demographics(conn, study) if has else None
    finally:
        conn.close()
    if summary is None or summary.n == 0:
        return None, []
    rows = [{"field": f, "value": v, "n": n} for f, counts in summary.counts.items()
            for v, n in counts.items()]
    rows += [{"field": f, **s} for f, s in summary.numbers.items()]
    csv_path = write_frame(pd.DataFrame(rows, columns=["field", "value", "n", "mean", "sd",
                                                       "min", "max"]),
                           out / "demographics.csv", index=False, float_format="%.4g")
    md = out / "report.md"
    files = [csv_path]
    if md.is_file():
        with md.open("a", encoding="utf-8") as f:
            f.write("\n## Participants\n\n" + "\n".join(summary.lines())
                    + "\n\n(sd: sample standard deviation, n - 1; from the demographics "
                    "answered in browser sessions.)\n")
        files.append(md)
    return summary, files
