"""The database-dump helper of the store and session tests (``tests/`` is on ``sys.path``:
the root conftest's folder)."""

from __future__ import annotations

import sqlite3
from pathlib import Path


def dump(db: Path) -> str:
    """The whole database as SQL text (equal dumps: equal contents)."""
    conn = sqlite3.connect(db)
    try:
        return "\n".join(conn.iterdump())
    finally:
        conn.close()
