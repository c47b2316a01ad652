"""The error of a refused browser write (a session page, a perception rating, a stale tab)."""

from __future__ import annotations

from evakit.errors import ServeError


class SessionRefusedError(ServeError):
    """A submitted page refused: ``status`` is the HTTP status to answer with.

    The database is unchanged when it is raised (every check runs before, or inside the
    transaction of, the write).
    """

    bad_input_default = True

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status
