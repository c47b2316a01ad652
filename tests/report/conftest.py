"""Fixtures of the report tests."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

# The test modules import their data helpers from report_data.py beside this file; make that
# work under every pytest import mode (prepend or importlib).
sys.path.insert(0, str(Path(__file__).resolve().parent))

from report_data import (  # noqa: E402
    PAPER_TABLES,
    paper_like_responses,
    table4_identification,
)


@pytest.fixture(scope="session")
def paper_tables_or_none():
    """The paper-tables folder, or None where the shared data folder is absent."""
    return PAPER_TABLES if PAPER_TABLES is not None and PAPER_TABLES.is_dir() else None


@pytest.fixture(scope="module")
def paper_report(tmp_path_factory, eva_study, paper_tables_or_none):
    """A whole report of a paper-sized study (with the Table 4 answers), built once."""
    from evakit.report.build import InputSource, build_report
    from evakit.report.spec import spec_from_study

    out = tmp_path_factory.mktemp("paper_report")
    responses = paper_like_responses(missing=12)
    ident = table4_identification()
    spec = spec_from_study(eva_study).with_settings(bootstrap_resamples=200)
    summary = build_report(
        responses, ident, spec=spec, out_dir=out,
        sources=[InputSource("responses.csv", "ab" * 32)],
        paper_tables_dir=paper_tables_or_none or out / "no-paper-tables",
    )
    return summary, responses, ident
