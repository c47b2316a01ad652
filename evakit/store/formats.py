"""Read answer files (long, wide, Qualtrics; CSV or XLSX) into records with their cell positions.

Every value keeps the spreadsheet row number and column name it came from, so validation can
say exactly where a bad value is. Nothing here knows the study: :mod:`evakit.store.validate`
checks the values.

Layouts, per kind of answers (``responses``, ``identification``, ``ratings``):

========== ================================================================================
long       one answer per row; columns ``participant, scenario, condition, item, response``;
           ``participant, agent, [emotion], response``; ``gait_id, rater, emotion, rating``
wide       one row per respondent: ``participant`` + ``<scenario>.<condition>.<item>`` columns;
           ``participant`` + ``<agent>`` columns; ``gait_id, rater`` + ``<emotion>`` columns
qualtrics  a Qualtrics CSV/XLSX export (three header rows) plus a YAML mapping of question
           columns to what they hold (see docs/ingestion.md)
========== ================================================================================
"""

from __future__ import annotations

import csv
import io
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from evakit.errors import IngestError

KINDS: tuple[str, ...] = ("responses", "identification", "ratings")
LAYOUTS: tuple[str, ...] = ("long", "wide", "qualtrics")
FORMATS: tuple[str, ...] = (*LAYOUTS, "xlsx")
XLSX_SUFFIXES: tuple[str, ...] = (".xlsx", ".xlsm")


@dataclass(frozen=True)
class KindSpec:
    """The fields of one kind of answer."""

    keys: tuple[str, ...]
    """Fields that identify an answer (its primary key in the database)."""
    value: str
    """The answer's field."""
    row_ids: tuple[str, ...]
    """Wide layout: the columns identifying a row (the respondent)."""
    column_fields: tuple[str, ...]
    """Wide layout: what the other columns' names hold, joined by dots."""
    optional: tuple[str, ...] = ()
    """Long-layout columns used when present (identification: the desired emotion)."""

    @property
    def long_columns(self) -> tuple[str, ...]:
        return (*self.keys, self.value)


SPECS: dict[str, KindSpec] = {
    "responses": KindSpec(
        keys=("participant", "scenario", "condition", "item"),
        value="response",
        row_ids=("participant",),
        column_fields=("scenario", "condition", "item"),
    ),
    "identification": KindSpec(
        keys=("participant", "agent"),
        value="response",
        row_ids=("participant",),
        column_fields=("agent",),
        optional=("emotion",),
    ),
    "ratings": KindSpec(
        keys=("gait_id", "rater", "emotion"),
        value="rating",
        row_ids=("gait_id", "rater"),
        column_fields=("emotion",),
    ),
}

BLANKS = frozenset({"", "na", "nan", "n/a", "null", "none"})
"""Cell texts read as a missing answer (case-insensitive)."""
QUALTRICS_BLANKS = BLANKS | {"-99"}
"""In Qualtrics exports -99 also means 'seen but not answered'."""


@dataclass(frozen=True, slots=True)
class Cell:
    """A value with where it came from: spreadsheet row (1-based, header = 1) and column name."""

    row: int
    column: str
    value: str


@dataclass(slots=True)
class Record:
    """One answer as read: its key fields and its value, each with its cell."""

    row: int
    fields: dict[str, Cell]
    value: Cell


@dataclass
class Records:
    """All answers of one file, plus what was skipped and header problems."""

    path: Path
    kind: str
    format: str
    """``long``, ``wide`` or ``qualtrics``, prefixed ``xlsx:`` for workbooks."""
    records: list[Record] = field(default_factory=list)
    skipped: dict[str, int] = field(default_factory=dict)
    """Reason -> count of rows or cells not read as answers (blank answers, Status filter)."""
    header_problems: list[tuple[int, str, str, str]] = field(default_factory=list)
    """``(row, column, value, expected)`` of bad header cells."""
    ignored_columns: list[str] = field(default_factory=list)

    def skip(self, reason: str, n: int = 1) -> None:
        self.skipped[reason] = self.skipped.get(reason, 0) + n


@dataclass
class Table:
    """The cells of a sheet as text, with their spreadsheet row numbers."""

    path: Path
    rows: list[tuple[int, list[str]]]
    """``(row number, cells)`` for every non-empty row, header rows included."""


# --------------------------------------------------------------------------- tables


def read_table(path: Path, *, xlsx: bool, sheet: str | None = None) -> Table:
    """Read a CSV or XLSX sheet as text cells with spreadsheet row numbers."""
    if not path.is_file():
        raise IngestError(f"{path}: no such file")
    return _read_xlsx(path, sheet) if xlsx else _read_csv(path)


def _read_csv(path: Path) -> Table:
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise IngestError(
            f"{path}:{line}: not UTF-8 text (byte {exc.start}); expected a UTF-8 CSV file "
            "(save it from the spreadsheet as 'CSV UTF-8')"
        ) from exc
    first = text.split("\n", 1)[0]
    delimiter = ","
    if "," not in first:
        for d in (";", "\t"):
            if d in first:
                delimiter = d
                break
    rows = []
    try:
        reader = csv.reader(io.StringIO(text, newline=""), delimiter=delimiter)
        for number, cells in enumerate(reader, start=1):
            cells = [c.strip() for c in cells]
            if any(cells):
                rows.append((number, cells))
    except csv.Error as exc:
        raise IngestError(f"{path}: not a valid CSV file ({exc})") from exc
    return Table(path, rows)


def _read_xlsx(path: Path, sheet: str | None) -> Table:
    import openpyxl

    try:
        book = openpyxl.load_workbook(path, read_only=True, data_only=True)
    except Exception as exc:  # openpyxl raises many kinds (zipfile, KeyError, ...)
        raise IngestError(f"{path}: not a readable XLSX workbook ({exc})") from exc
    try:
        if sheet is None:
            ws = book.worksheets[0]
        elif sheet in book.sheetnames:
            ws = book[sheet]
        else:
            raise IngestError(
                f"{path}: no sheet '{sheet}'; the workbook has {', '.join(book.sheetnames)}"
            )
        rows = []
        for number, values in enumerate(ws.iter_rows(values_only=True), start=1):
            cells = [_cell_text(v) for v in values]
            if any(cells):
                rows.append((number, cells))
    finally:
        book.close()
    return Table(path, rows)


def _cell_text(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    if hasattr(value, "isoformat"):
        return value.isoformat()
    return str(value).strip()


# --------------------------------------------------------------------------- detection


def is_qualtrics(table: Table) -> bool:
    """A Qualtrics export: ``ResponseId`` in the header or ImportId cells in the third row."""
    if not table.rows:
        return False
    header = {c.lower() for c in table.rows[0][1]}
    if "responseid" in header or {"startdate", "status"} <= header:
        return True
    return len(table.rows) >= 3 and any(c.startswith('{"ImportId"') for c in table.rows[2][1])


def detect_layout(table: Table, kind: str) -> str:
    """Tell the layout of a table from its header row (long, wide or qualtrics)."""
    spec = SPECS[kind]
    if not table.rows:
        raise IngestError(f"{table.path}: the file is empty")
    if is_qualtrics(table):
        return "qualtrics"
    header = set(table.rows[0][1])
    if set(spec.long_columns) <= header:
        return "long"
    if set(spec.row_ids) <= header:
        return "wide"
    raise IngestError(
        f"{table.path}: row 1: cannot tell the layout of this {kind} file from its header "
        f"({', '.join(table.rows[0][1][:8])}{', ...' if len(table.rows[0][1]) > 8 else ''}); "
        f"expected long columns {', '.join(spec.long_columns)}, or wide columns "
        f"{', '.join(spec.row_ids)} + {'.'.join('<' + f + '>' for f in spec.column_fields)}, "
        "or a Qualtrics export; or pass --format"
    )


# --------------------------------------------------------------------------- layouts


def read_records(
    path: str | Path,
    kind: str,
    *,
    fmt: str | None = None,
    mapping: str | Path | None = None,
    participant_column: str | None = None,
    sheet: str | None = None,
) -> Records:
    """Read an answer file into :class:`Records`.

    Parameters
    ----------
    path : str or Path
        CSV (UTF-8; comma, semicolon or tab separated) or XLSX file.
    kind : {"responses", "identification", "ratings"}
    fmt : {"long", "wide", "qualtrics", "xlsx"}, optional
        The layout; ``xlsx`` forces reading a workbook and detects the layout inside.
        Detected from the file name and the header when not given.
    mapping : str or Path, optional
        Qualtrics only: the mapping YAML (default ``<stem>.mapping.yaml`` beside the file).
    participant_column : str, optional
        Qualtrics only: the column of respondent ids (overrides the mapping's).
    sheet : str, optional
        XLSX only: the sheet (default the first).

    Raises
    ------
    IngestError
        Unknown kind or format, unreadable file, missing columns, bad mapping.
    """
    path = Path(path)
    if kind not in SPECS:
        raise IngestError(f"unknown kind '{kind}'; expected one of {', '.join(KINDS)}")
    if fmt is not None and fmt not in FORMATS:
        raise IngestError(
            f"The 'format' parameter must be one of {', '.join(FORMATS)}. Got '{fmt}' instead."
        )
    xlsx = fmt == "xlsx" or path.suffix.lower() in XLSX_SUFFIXES
    table = read_table(path, xlsx=xlsx, sheet=sheet)
    layout = fmt if fmt in LAYOUTS else detect_layout(table, kind)
    name = f"xlsx:{layout}" if xlsx else layout
    out = Records(path=path, kind=kind, format=name)
    if not table.rows:
        raise IngestError(f"{path}: the file is empty")
    if layout == "long":
        _read_long(table, SPECS[kind], out)
    elif layout == "wide":
        _read_wide(table, SPECS[kind], out)
    else:
        _read_qualtrics(table, SPECS[kind], out, mapping, participant_column)
    return out


def _is_blank(text: str, blanks: frozenset[str] = BLANKS) -> bool:
    return text.strip().lower() in blanks


def _columns(table: Table, header_row: int, cells: list[str]) -> dict[str, int]:
    seen: dict[str, int] = {}
    for i, name in enumerate(cells):
        if not name:
            continue
        if name in seen:
            raise IngestError(
                f"{table.path}: row {header_row}: column '{name}' appears twice (columns "
                f"{seen[name] + 1} and {i + 1}); expected unique column names"
            )
        seen[name] = i
    return seen


def _get(cells: list[str], i: int) -> str:
    return cells[i] if i < len(cells) else ""


def _read_long(table: Table, spec: KindSpec, out: Records) -> None:
    header_row, header = table.rows[0]
    cols = _columns(table, header_row, header)
    missing = [c for c in spec.long_columns if c not in cols]
    if missing:
        raise IngestError(
            f"{table.path}: row {header_row}: missing column(s) {', '.join(missing)}; a long "
            f"{out.kind} file needs {', '.join(spec.long_columns)}"
        )
    used = [*spec.keys, *[c for c in spec.optional if c in cols]]
    out.ignored_columns = [c for c in cols if c not in used and c != spec.value]
    vi = cols[spec.value]
    for number, cells in table.rows[1:]:
        value = _get(cells, vi)
        if _is_blank(value):
            out.skip("blank answer")
            continue
        fields = {f: Cell(number, f, _get(cells, cols[f])) for f in used}
        out.records.append(Record(number, fields, Cell(number, spec.value, value)))


def _split_column(name: str, n: int) -> list[str] | None:
    parts = name.split(".")
    return parts if len(parts) == n and all(parts) else None


def _read_wide(table: Table, spec: KindSpec, out: Records) -> None:
    header_row, header = table.rows[0]
    cols = _columns(table, header_row, header)
    missing = [c for c in spec.row_ids if c not in cols]
    if missing:
        raise IngestError(
            f"{table.path}: row {header_row}: missing column(s) {', '.join(missing)}; a wide "
            f"{out.kind} file has {', '.join(spec.row_ids)} and one column per answer named "
            f"{'.'.join('<' + f + '>' for f in spec.column_fields)}"
        )
    answer_cols: list[tuple[str, int, list[str]]] = []
    for name, i in cols.items():
        if name in spec.row_ids:
            continue
        parts = _split_column(name, len(spec.column_fields))
        if parts is None:
            # not of the answer-column form (``age``, ``notes``, ``Q1.free``): real exports
            # carry such columns; they are listed as ignored, never read as answers
            out.ignored_columns.append(name)
            continue
        answer_cols.append((name, i, parts))
    for number, cells in table.rows[1:]:
        ids = {f: Cell(number, f, _get(cells, cols[f])) for f in spec.row_ids}
        for name, i, parts in answer_cols:
            value = _get(cells, i)
            if _is_blank(value):
                out.skip("blank answer")
                continue
            fields = dict(ids)
            for f, part in zip(spec.column_fields, parts, strict=True):
                fields[f] = Cell(header_row, name, part)
            out.records.append(Record(number, fields, Cell(number, name, value)))


# --------------------------------------------------------------------------- qualtrics

QUALTRICS_NORMAL_STATUS: tuple[str, ...] = ("IP Address", "0")
"""Status values of real responses in a Qualtrics export (choice text or numeric)."""


@dataclass(frozen=True)
class QualtricsMapping:
    """Which Qualtrics export column holds which answer (read from a YAML file)."""

    participant_column: str
    status_column: str
    keep_status: tuple[str, ...]
    questions: dict[str, dict[str, str]]
    source: Path | None = None


def load_mapping(path: str | Path) -> QualtricsMapping:
    """Read a Qualtrics mapping YAML (format in docs/ingestion.md).

    Raises
    ------
    IngestError
        Missing file, not YAML, unknown keys, a question without the fields it needs.
    """
    import yaml

    path = Path(path)
    if not path.is_file():
        raise IngestError(
            f"{path}: no such mapping file (a Qualtrics export needs a YAML mapping of its "
            "question columns; pass --mapping FILE)"
        )
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise IngestError(f"{path}: not valid YAML ({exc})") from exc
    if not isinstance(data, dict):
        raise IngestError(f"{path}: expected a mapping with a 'questions' key")
    allowed = {"participant_column", "status_column", "keep_status", "questions"}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise IngestError(
            f"{path}: unknown key(s) {', '.join(map(str, unknown))}; expected "
            f"{', '.join(sorted(allowed))}"
        )
    questions = data.get("questions")
    if not isinstance(questions, dict) or not questions:
        raise IngestError(f"{path}: 'questions' must map question ids to what they hold")
    known_fields = {f for s in SPECS.values() for f in (*s.keys, *s.optional)}
    clean: dict[str, dict[str, str]] = {}
    for qid, target in questions.items():
        if not isinstance(target, dict) or not target:
            raise IngestError(
                f"{path}: questions.{qid}: expected a mapping like "
                "{scenario: crossing, condition: baseline, item: Q1}"
            )
        bad = sorted(set(target) - known_fields)
        if bad:
            raise IngestError(
                f"{path}: questions.{qid}: unknown field(s) {', '.join(map(str, bad))}; "
                f"expected some of {', '.join(sorted(known_fields))}"
            )
        clean[str(qid)] = {str(k): str(v) for k, v in target.items()}
    keep = data.get("keep_status", list(QUALTRICS_NORMAL_STATUS))
    if isinstance(keep, (str, int)):
        keep = [keep]
    return QualtricsMapping(
        participant_column=str(data.get("participant_column", "participant")),
        status_column=str(data.get("status_column", "Status")),
        keep_status=tuple(str(k) for k in keep),
        questions=clean,
        source=path,
    )


def default_mapping_path(path: Path) -> Path:
    """``<stem>.mapping.yaml`` beside an export."""
    return path.with_name(path.stem + ".mapping.yaml")


_IMPORT_ID = re.compile(r'^\{"ImportId"')


def _read_qualtrics(
    table: Table,
    spec: KindSpec,
    out: Records,
    mapping_path: str | Path | None,
    participant_column: str | None,
) -> None:
    mapping = load_mapping(mapping_path or default_mapping_path(table.path))
    if len(table.rows) < 3:
        raise IngestError(
            f"{table.path}: a Qualtrics export has three header rows (question ids, question "
            f"texts, ImportIds); this file has {len(table.rows)} row(s)"
        )
    header_row, header = table.rows[0]
    cols = _columns(table, header_row, header)
    import_ids: dict[str, int] = {}
    if any(_IMPORT_ID.match(c) for c in table.rows[2][1]):
        for i, cell in enumerate(table.rows[2][1]):
            try:
                import_ids[str(json.loads(cell)["ImportId"])] = i
            except (ValueError, KeyError, TypeError):
                continue
    data_rows = table.rows[3:]
    id_field = spec.row_ids[-1]  # participant, or rater for ratings
    pcol = participant_column or mapping.participant_column
    where = f"{table.path}: row {header_row}"
    if pcol not in cols:
        raise IngestError(
            f"{where}: no column '{pcol}' holding the {id_field} ids (mapping "
            f"{mapping.source}: participant_column; or --participant-column); columns are "
            f"{', '.join(list(cols)[:12])}{', ...' if len(cols) > 12 else ''}"
        )
    if mapping.status_column not in cols:
        raise IngestError(
            f"{where}: no column '{mapping.status_column}' (the mapping's status_column)"
        )
    needed = set(spec.keys) - {id_field}
    questions = []
    for qid, target in mapping.questions.items():
        if not needed <= set(target):
            continue  # a question of another kind (e.g. identification in a responses ingest)
        index = cols.get(qid, import_ids.get(qid))
        if index is None:
            out.header_problems.append((
                header_row, qid, qid,
                f"a column '{qid}' (named in the mapping {mapping.source.name}) in row 1 or "
                "as an ImportId in row 3",
            ))
            continue
        questions.append((qid, header[index] or qid, index, target))
    if not questions and not out.header_problems:
        raise IngestError(
            f"{mapping.source}: no question maps to {out.kind} (their fields: "
            f"{', '.join(sorted(needed))})"
        )
    si, pi = cols[mapping.status_column], cols[pcol]
    keep = set(mapping.keep_status)
    for number, cells in data_rows:
        status = _get(cells, si)
        if status not in keep:
            out.skip(f"{mapping.status_column} '{status}' (not a normal response)")
            continue
        ident = Cell(number, pcol, _get(cells, pi))
        for _qid, name, index, target in questions:
            value = _get(cells, index)
            if _is_blank(value, QUALTRICS_BLANKS):
                out.skip("blank answer")
                continue
            fields = {id_field: ident}
            for f, v in target.items():
                fields[f] = Cell(header_row, name, v)
            out.records.append(Record(number, fields, Cell(number, name, value)))
