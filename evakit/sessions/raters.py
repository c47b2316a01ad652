"""The researcher's overview of the perception study's raters (paper Section 3.3), from the
study database.

Every rater the database knows is listed: raters of ``evakit serve --perception N`` (a writing
tab, :func:`evakit.sessions.tabs.writing_tabs`, or ratings written through the web, ingest
format ``web``) and raters whose ratings were ingested from a file (``evakit ingest
ratings``). For each: the clips
rated (a gait rated on every emotion of the config, the rule of
:func:`evakit.sessions.perception.rated`) of the clips assigned
(:func:`evakit.sessions.perception.rater_gaits`, web raters of a served study only), whether
all assigned clips are rated, the first and last answer (the time of the ingests that wrote
the rater's ratings) and when the writing tab opened.

Per gait, the number of raters n_p (distinct raters of the gait: the paper's eq. 1 and the
``n_ratings`` column ``evakit gea label`` writes to ``gea.csv``) against
``perception.ratings_per_gait`` (the paper: "a minimum of 10 participant responses" per
video, Section 3.3.1).
"""

from __future__ import annotations

import sqlite3
from collections.abc import Iterable
from dataclasses import dataclass

from evakit.config.schema import Study
from evakit.sessions.perception import rated_clips, rater_gaits
from evakit.sessions.tabs import writing_tabs


@dataclass(frozen=True)
class RaterRow:
    """One rater of the perception study."""

    rater: str
    web: bool
    """A rater of the browser study (else only ingested from a file)."""
    clips_rated: int
    """Gaits rated on every emotion (of the assigned ones, for a web rater of a served study)."""
    clips_assigned: int | None
    """Clips the served study gives this rater (None: not a web rater, or not served)."""
    ratings: int
    """Rows of the ``ratings`` table (one per gait and emotion)."""
    first_answer: str | None
    """UTC time of the first ingest that wrote one of the rater's ratings (None: none yet)."""
    last_answer: str | None
    """UTC time of the last such ingest."""
    tab_opened: str | None
    """When the tab that may write for the rater opened (None: never opened in a browser)."""
    sources: tuple[str, ...]
    """Ingest file names of a rater's ratings that did not come through the web, sorted."""

    @property
    def finished(self) -> bool | None:
        """All assigned clips rated (None: nothing assigned to compare with)."""
        if self.clips_assigned is None:
            return None
        return self.clips_rated >= self.clips_assigned

    @property
    def started(self) -> bool:
        """At least one clip rated."""
        return self.clips_rated > 0


@dataclass(frozen=True)
class GaitCount:
    """How many raters rated one gait."""

    gait_id: str
    raters: int
    """n_p: distinct raters of the gait (``gea.csv``'s ``n_ratings``)."""
    served: bool
    """One of the served study's clips (else a gait only in ingested ratings)."""


@dataclass(frozen=True)
class RaterOverview:
    """The perception study's raters and the rating counts of its gaits.

    ``raters`` are sorted by rater id, ``gaits`` by gait id.
    """

    raters: tuple[RaterRow, ...]
    gaits: tuple[GaitCount, ...]
    ratings: int
    """Rows of the ``ratings`` table."""
    ratings_per_gait: int
    """k: raters each gait needs (``perception.ratings_per_gait``)."""
    threshold: float
    """theta: a mean rating above it labels a gait (``perception.threshold``)."""
    clips_per_rater: int | None
    """N of ``--perception N`` (None: the study is not served)."""

    @property
    def started(self) -> int:
        """Raters with at least one clip rated."""
        return sum(r.started for r in self.raters)

    @property
    def finished(self) -> int:
        """Raters with every assigned clip rated."""
        return sum(bool(r.finished) for r in self.raters)

    @property
    def clips_rated(self) -> int:
        """Clip ratings: (gait, rater) pairs rated on every emotion."""
        return sum(r.clips_rated for r in self.raters)

    @property
    def short_gaits(self) -> tuple[GaitCount, ...]:
        """Gaits with fewer than k raters, fewest first (then by id)."""
        return tuple(sorted((g for g in self.gaits if g.raters < self.ratings_per_gait),
                            key=lambda g: (g.raters, g.gait_id)))

    @property
    def missing_ratings(self) -> int:
        """Clip ratings still needed for every gait to have k raters."""
        return sum(self.ratings_per_gait - g.raters for g in self.short_gaits)


def rater_overview(conn: sqlite3.Connection, study: Study, *,
                   gait_ids: Iterable[str] | None = None,
                   clips_per_rater: int | None = None) -> RaterOverview:
    """Every rater of the study database with progress, and every gait's rater count.

    Parameters
    ----------
    conn : sqlite3.Connection
        The study database (read only).
    study : Study
        The study config: its emotions (a clip is rated when rated on all of them), its seed
        (each web rater's clips) and ``perception.ratings_per_gait``.
    gait_ids : iterable of str, optional
        The served study's clips (:func:`evakit.sessions.perception.gait_clips`); they are
        listed in ``gaits`` even when nobody rated them yet.
    clips_per_rater : int, optional
        ``N`` of ``evakit serve --perception N``; None when the study is not served (nothing is
        assigned, so no rater is finished).

    Returns
    -------
    RaterOverview
    """
    served = sorted(set(gait_ids or ()))
    done = rated_clips(conn, study)
    counts = {r: (n, first, last) for r, n, first, last in conn.execute(
        "SELECT r.rater, count(*), min(i.time), max(i.time) FROM ratings r "
        "JOIN ingests i ON i.id = r.ingest_id GROUP BY r.rater")}
    tabs = writing_tabs(conn, "rater")
    web = set(tabs) | {r for (r,) in conn.execute(
        "SELECT DISTINCT r.rater FROM ratings r JOIN ingests i ON i.id = r.ingest_id "
        "WHERE i.format = 'web'")}
    sources: dict[str, set[str]] = {}
    for rater, name in conn.execute(
            "SELECT DISTINCT r.rater, i.file_name FROM ratings r "
            "JOIN ingests i ON i.id = r.ingest_id WHERE i.format != 'web'"):
        sources.setdefault(rater, set()).add(name)
    rows = []
    for rater in sorted(set(counts) | set(tabs)):
        rated = done.get(rater, set())
        assigned = None
        if rater in web and clips_per_rater and served:
            plan = rater_gaits(study, rater, served, clips_per_rater)
            assigned, rated = len(plan), rated & set(plan)
        n, first, last = counts.get(rater, (0, None, None))
        rows.append(RaterRow(rater, rater in web, len(rated), assigned, n, first, last,
                             tabs.get(rater), tuple(sorted(sources.get(rater, ())))))
    per_gait = dict(conn.execute(
        "SELECT gait_id, count(DISTINCT rater) FROM ratings GROUP BY gait_id"))
    served_set = set(served)
    gaits = tuple(GaitCount(g, per_gait.get(g, 0), g in served_set)
                  for g in sorted(served_set | set(per_gait)))
    (total,) = conn.execute("SELECT count(*) FROM ratings").fetchone()
    return RaterOverview(tuple(rows), gaits, total, study.perception.ratings_per_gait,
                         study.perception.threshold, clips_per_rater)
