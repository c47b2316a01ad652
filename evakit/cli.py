"""The ``evakit`` console script (``evakit = "evakit.cli:main"``).

A thin entry point: the command tree, its lazy registry and every click command live in the
private package :mod:`evakit._cli` (see docs/architecture.md). ``cli`` and ``main`` are
re-exported here so ``python -m evakit.cli`` and ``from evakit.cli import cli`` keep working.
"""

from __future__ import annotations

from evakit._cli.root import cli, main

__all__ = ["cli", "main"]

if __name__ == "__main__":  # pragma: no cover
    main()
