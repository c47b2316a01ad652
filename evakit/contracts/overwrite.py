"""Consent to replace files that hold answers or a schedule: one check for every writer.

A library function that would replace such a file calls :func:`refuse_to_replace` before it
writes anything, so the refusal holds from a notebook, from ``evakit demo`` and from each
command alike; the commands pass their ``--force`` flag as ``force``.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from evakit.errors import OverwriteError


def refuse_to_replace(paths: Iterable[str | Path | None], *, force: bool, what: str) -> None:
    """Raise :class:`OverwriteError` when any of ``paths`` exists and ``force`` is False.

    Parameters
    ----------
    paths : iterable of path or None
        Files about to be written (None entries are skipped).
    force : bool
        Consent to replace them (the commands' ``--force``).
    what : str
        What the files hold, for the message ("answers", "perception ratings").

    Raises
    ------
    OverwriteError
        Naming every existing file; nothing has been written.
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
