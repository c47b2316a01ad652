"""Read and check long-format answer files (the interchange format ``evakit analyze`` accepts).

Questionnaire answers: ``participant, scenario, condition, item, response`` (one row per answer;
an empty ``response`` is a missing answer). Identification answers: ``participant, agent,
emotion, response`` (``emotion`` is the desired emotion shown, ``response`` the answer given).
Other columns are ignored. Every error names the file, the CSV line (the header is line 1), the
column and what was expected.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import TYPE_CHECKING

from evakit.errors import AnalysisError

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

RESPONSE_COLUMNS: tuple[str, ...] = ("participant", "scenario", "condition", "item", "response")
"""Columns of a long-format questionnaire answer file."""

IDENTIFICATION_COLUMNS: tuple[str, ...] = ("participant", "agent", "emotion", "response")
"""Columns of a long-format identification answer file."""


def file_sha256(path: str | Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _read_csv(path: Path, columns: tuple[str, ...], what: str) -> pd.DataFrame:
    import pandas as pd

    if not path.is_file():
        raise AnalysisError(f"{path}: no such file (expected a CSV of {what})", bad_input=True)
    try:
        df = pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True,
                         encoding="utf-8-sig")
    except pd.errors.EmptyDataError as exc:
        raise AnalysisError(
            f"{path}: the file is empty; expected a header line with columns "
            f"{', '.join(columns)}",
            bad_input=True,
        ) from exc
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise AnalysisError(f"{path}: not a readable CSV file ({exc})", bad_input=True) from exc
    df.columns = [str(c).strip() for c in df.columns]
    missing = [c for c in columns if c not in df.columns]
    if missing:
        hint = ""
        if len(df.columns) == 1 and any(sep in df.columns[0] for sep in ";\t"):
            hint = "; the file looks semicolon- or tab-separated, expected commas"
        raise AnalysisError(
            f"{path}: line 1 (header): missing column(s) {', '.join(missing)}; expected "
            f"columns {', '.join(columns)} (found {', '.join(df.columns) or 'none'}){hint}",
            bad_input=True,
        )
    if df.empty:
        raise AnalysisError(f"{path}: no data rows below the header", bad_input=True)
    df = df.loc[:, list(columns)].copy()
    for col in columns:
        df[col] = df[col].str.strip()
    return df


def _line(index: int) -> int:
    """CSV line number of a 0-based data row (the header is line 1)."""
    return int(index) + 2


def _check_ids(path: Path, df: pd.DataFrame, columns: tuple[str, ...]) -> None:
    for col in columns:
        empty = df.index[df[col] == ""]
        if len(empty):
            raise AnalysisError(
                f"{path}: line {_line(empty[0])}, column '{col}': empty value; expected an id "
                f"({len(empty)} row(s) have none)",
                bad_input=True,
            )


def _check_duplicates(path: Path, df: pd.DataFrame, key: list[str], what: str) -> None:
    dup = df.duplicated(subset=key, keep=False)
    if dup.any():
        rows = df.index[dup]
        first = df.loc[rows[0], key]
        same = df.index[(df[key] == first).all(axis=1)]
        desc = ", ".join(f"{k}={first[k]}" for k in key)
        raise AnalysisError(
            f"{path}: lines {_line(same[0])} and {_line(same[1])}: two answers for the same "
            f"{what} ({desc}); expected one row per {what}",
            bad_input=True,
        )


def read_responses_csv(path: str | Path) -> pd.DataFrame:
    """Read a long-format questionnaire answer file and check it.

    Parameters
    ----------
    path : str or Path
        CSV with columns ``participant, scenario, condition, item, response`` (others ignored).

    Returns
    -------
    DataFrame
        Those five columns; ids as stripped strings, ``response`` as float (NaN = missing),
        rows in file order.

    Raises
    ------
    AnalysisError
        (bad input) Missing file or column, an empty id, a response that is not a number, two
        answers for one participant x scenario x condition x item, or fewer than two
        conditions. The message names the file, line and column.

    Examples
    --------
    >>> df = read_responses_csv("responses.csv")  # doctest: +SKIP
    >>> list(df.columns)
    ['participant', 'scenario', 'condition', 'item', 'response']
    """
    import pandas as pd

    path = Path(path)
    df = _read_csv(path, RESPONSE_COLUMNS, "questionnaire answers")
    _check_ids(path, df, RESPONSE_COLUMNS[:4])
    raw = df["response"]
    values = pd.to_numeric(raw.where(raw != "", None), errors="coerce")
    bad = df.index[values.isna() & (raw != "") & ~raw.str.upper().isin(["NA", "NAN"])]
    if len(bad):
        raise AnalysisError(
            f"{path}: line {_line(bad[0])}, column 'response': '{raw[bad[0]]}' is not a number; "
            "expected a numeric answer (or an empty cell for a missing answer)",
            bad_input=True,
        )
    df["response"] = values.astype(float)
    _check_duplicates(
        path, df, ["participant", "scenario", "condition", "item"], "participant x cell"
    )
    if df["condition"].nunique() < 2:
        raise AnalysisError(
            f"{path}: column 'condition': only one condition "
            f"('{df['condition'].iloc[0]}'); expected at least two conditions to compare",
            bad_input=True,
        )
    if df["response"].notna().sum() == 0:
        raise AnalysisError(f"{path}: column 'response': every answer is missing", bad_input=True)
    return df.reset_index(drop=True)


def read_identification_csv(path: str | Path) -> pd.DataFrame:
    """Read a long-format identification answer file and check it.

    Parameters
    ----------
    path : str or Path
        CSV with columns ``participant, agent, emotion, response`` (others ignored).

    Returns
    -------
    DataFrame
        Those four columns as stripped strings, ``emotion`` and ``response`` lower-cased,
        rows without an answer (empty ``response``) dropped.

    Raises
    ------
    AnalysisError
        (bad input) Missing file or column, an empty participant, agent or emotion, or two
        answers by one participant for one agent.
    """
    path = Path(path)
    df = _read_csv(path, IDENTIFICATION_COLUMNS, "identification answers")
    _check_ids(path, df, IDENTIFICATION_COLUMNS[:3])
    df["emotion"] = df["emotion"].str.lower()
    df["response"] = df["response"].str.lower()
    _check_duplicates(path, df, ["participant", "agent"], "participant x agent")
    df = df[df["response"] != ""]
    if df.empty:
        raise AnalysisError(f"{path}: column 'response': every answer is empty", bad_input=True)
    return df.reset_index(drop=True)


def first_appearance(values) -> tuple[str, ...]:
    """Distinct values in order of first appearance."""
    return tuple(dict.fromkeys(str(v) for v in values))
