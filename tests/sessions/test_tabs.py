"""The one-tab rule (:mod:`evakit.sessions.tabs`), shared by sessions and the perception study.

The same functions decide for a participant's session and a perception rater: the first
visit opens a tab, another tab is told where the writing one is and may take over, a write
from any other tab is refused (409) inside its transaction.
"""

from __future__ import annotations

import re
import sqlite3
from pathlib import Path

import pytest

from evakit.sessions.refusal import SessionRefusedError
from evakit.sessions.tabs import (
    Writer,
    open_tab,
    participant_writer,
    rater_writer,
    require_tab,
    visit,
    writing_tab,
    writing_tabs,
)
from evakit.store.database import open_database

PACKAGE = Path(__file__).resolve().parents[2] / "evakit"


@pytest.fixture
def conn(sexp):
    c = open_database(sexp / "study.sqlite", create=False)
    yield c
    c.close()


@pytest.mark.parametrize("who", [participant_writer("P01"), rater_writer("R0123456789")],
                         ids=["participant", "rater"])
def test_one_tab_writes_and_another_can_take_over(conn, who):
    assert writing_tab(conn, who) is None
    first = visit(conn, who, None)
    assert first.state == "opened" and first.client
    assert visit(conn, who, first.client).state == "writer"
    require_tab(conn, who, first.client)  # the writing tab may write
    second = visit(conn, who, None)  # a fresh link in another tab
    assert second.state == "elsewhere" and second.opened == writing_tab(conn, who)[1]
    for stale in (None, "", "forged"):
        with pytest.raises(SessionRefusedError, match="another window or tab") as exc:
            require_tab(conn, who, stale)
        assert exc.value.status == 409
    taken = open_tab(conn, who)  # "Continue here"
    assert taken != first.client and writing_tab(conn, who)[0] == taken
    with pytest.raises(SessionRefusedError) as exc:
        require_tab(conn, who, first.client)
    assert exc.value.status == 409 and who.id in exc.value.message
    assert visit(conn, who, first.client).state == "elsewhere"
    assert visit(conn, who, taken).state == "writer"


def test_participants_and_raters_do_not_share_tabs(conn):
    p = open_tab(conn, participant_writer("P01"))
    assert writing_tab(conn, rater_writer("P01")) is None
    with pytest.raises(SessionRefusedError):
        require_tab(conn, rater_writer("P01"), p)


def test_a_participant_tab_needs_a_scheduled_participant(conn):
    with pytest.raises(sqlite3.IntegrityError):
        open_tab(conn, participant_writer("P99"))  # web_clients references participants
    with pytest.raises(ValueError, match="writer kind"):
        Writer("researcher", "x")


def test_only_the_tabs_module_touches_the_tab_tables():
    """One implementation of the rule: no other module reads or writes the tables."""
    users = sorted(str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob("*.py")
                   if re.search(r"\bweb_(rater_)?clients\b", p.read_text(encoding="utf-8")))
    assert users == ["sessions/tabs.py", "store/database.py"]


def test_writing_tabs_lists_each_kinds_writers_apart(conn):
    assert writing_tabs(conn, "rater") == {} == writing_tabs(conn, "participant")
    open_tab(conn, rater_writer("RB"))
    open_tab(conn, rater_writer("RA"))
    open_tab(conn, participant_writer("P01"))
    raters = writing_tabs(conn, "rater")
    assert raters == {r: writing_tab(conn, rater_writer(r))[1] for r in ("RA", "RB")}
    assert list(writing_tabs(conn, "participant")) == ["P01"]
    with pytest.raises(ValueError, match="writer kind 'web_clients'"):
        writing_tabs(conn, "web_clients")
