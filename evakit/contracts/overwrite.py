"""Consent to replace files: one check for every writer.

- :func:`refuse_to_replace`: a file that holds answers or a schedule is replaced only with
  consent.
- :func:`refuse_to_replace_foreign`: a file evakit names after a user's file and writes beside
  it (``<stem>.rejects.csv``, ``<file>.provenance.json``) replaces an existing file of that
  name only when evakit wrote that file itself (the caller says how to tell), or with consent.

A library function calls these before it writes anything, so the refusal holds from a notebook,
from ``evakit demo`` and from each command alike; the commands pass their ``--force`` flag as
``force``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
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


def refuse_to_replace_foreign(paths: Iterable[str | Path | None], *, ours: Callable[[Path], bool],
                              force: bool, what: str) -> None:
    """Raise :class:`OverwriteError` when any of ``paths`` exists and evakit did not write it.

    Parameters
    ----------
    paths : iterable of path or None
        Files about to be written beside a user's file (None entries are skipped).
    ours : callable
        ``ours(path)``: whether the existing file is one evakit wrote (its own earlier output,
        told by its contents).
    force : bool
        Consent to replace any file (the commands' ``--force``).
    what : str
        What evakit writes there, for the message ("a rejects file").

    Raises
    ------
    OverwriteError
        Naming every existing file that is not evakit's; nothing has been written.
    """
    if force:
        return
    foreign = [Path(p) for p in paths if p is not None and Path(p).exists() and not ours(Path(p))]
    if foreign:
        listed = "\n  ".join(str(p) for p in foreign)
        raise OverwriteError(
            f"would replace {len(foreign)} file(s) that evakit did not write with {what}:\n"
            f"  {listed}\nnothing was written; pass --force to replace them (or move them away)"
        )
