"""``--force``: consent to replace files that hold answers, a schedule or a database.

Every command that would replace such a file checks first, with :func:`refuse_to_replace`,
and stops (exit 2) naming each file it would replace unless ``--force`` was given.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import click

from evakit.errors import OverwriteError


def force_option(what: str = "answer files"):
    """The ``--force`` flag of a command that may replace ``what``."""
    return click.option("--force", is_flag=True,
                        help=f"Replace existing {what} (without it, the command refuses).")


def refuse_to_replace(paths: Iterable[str | Path | None], *, force: bool, what: str) -> None:
    """Raise :class:`OverwriteError` when any of ``paths`` exists and ``force`` is False.

    Parameters
    ----------
    paths : iterable of path or None
        Files the command is about to write (None entries are skipped).
    force : bool
        The ``--force`` flag.
    what : str
        What the files hold, for the message ("answers", "a schedule").
    """
    if force:
        return
    existing = [Path(p) for p in paths if p is not None and Path(p).exists()]
    if existing:
        listed = "\n  ".join(str(p) for p in existing)
        raise OverwriteError(
            f"would replace {len(existing)} existing file(s) holding {what}:\n  {listed}\n"
            "nothing was written; pass --force to replace them (or choose another output)"
        )
