"""The ASGI application of ``evakit serve`` (Starlette).

:func:`create_app` assembles one route module per feature (:mod:`evakit.web.routes`): the
trial pages, scene files and live WebSocket (``routes.trials``), the participant sessions
and the researcher page (``routes.sessions``, when the experiment has a study database) and
the static files (``routes.assets``). A later feature adds its own module and list of routes.
"""

from __future__ import annotations

import ipaddress
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from evakit.config.schema import Study
from evakit.contracts.layout import ExperimentDir
from evakit.errors import ServeError

if TYPE_CHECKING:  # pragma: no cover
    from evakit.web.workers import TrialWorkers

LOOPBACK_HOSTS = ("localhost",)


@dataclass
class ServerSettings:
    """What every route needs.

    Attributes
    ----------
    study : Study
    experiment_dir : Path
        Gait library (``gaits/``), ``gea.csv``, and where recordings go (``trials/``).
    token : str or None
        Access token every request must carry (None: loopback only, no token).
    force : bool
        Let a live trial replace an existing recording of the same name.
    rate_hz : float
        Engine steps per second.
    duration_s : float or None
        Trial length (default: each layout's ``duration_s``).
    """

    study: Study
    experiment_dir: Path
    token: str | None = None
    force: bool = False
    rate_hz: float = 90.0
    duration_s: float | None = None
    active: set = field(default_factory=set)
    """Recordings being made now (one live session per file)."""
    stimuli: str = "live"
    """Participant sessions: ``live`` (the engine) or ``video`` (the MP4s of stimuli.csv)."""
    researcher_token: str | None = None
    """Token of the researcher page (default: ``token``, or a random one made at start)."""
    perception_clips: int | None = None
    """Serve the gait perception study (``/perception``) with this many clips per rater."""
    workers: TrialWorkers | None = None
    """Where live trials are built and saved (:mod:`evakit.web.workers`); None: threads of
    this process (the routes make an unstarted :class:`TrialWorkers`)."""


def is_loopback(host: str) -> bool:
    """Whether ``host`` is a loopback address (127.0.0.0/8, ::1, ``localhost``)."""
    if host in LOOPBACK_HOSTS:
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def three_dir() -> Path:
    """Where the viewer's three.js is (:func:`evakit.web.three_js.find_three`).

    Raises
    ------
    ServeError
        three.js is not installed (or not the pinned version); the message says how to fix it.
    """
    from evakit.web.three_js import find_three

    return find_three()


def _refuse_unservable_participants(db) -> None:
    """Refuse a recorded schedule whose participant ids cannot name a live recording.

    A live trial's URL and file carry the participant id, and its route refuses ids that are
    not 1-40 letters, digits, '_' or '-' (``routes.trials.PARTICIPANT_ID``): a participant
    with the id ``P 01`` would get through consent and stop at the first trial.
    """
    from evakit.store.database import read_schedule
    from evakit.web.routes.trials import PARTICIPANT_ID

    trials, _ = read_schedule(db)
    ids = [str(p) for p in dict.fromkeys(trials["participant"])]
    bad = [p for p in ids if not PARTICIPANT_ID.match(p)]
    if bad:
        raise ServeError(
            f"{db}: {len(bad)} of {len(ids)} scheduled participant id(s) cannot name a live "
            f"trial recording, e.g. {bad[0]!r}; expected 1-40 letters, digits, '_' or '-' "
            "starting with a letter or digit (change participants.id_format and schedule "
            "again before any session, or serve --stimuli video)"
        )


def create_app(settings: ServerSettings):
    """The Starlette app serving ``settings.study``'s live trials.

    Raises
    ------
    ServeError
        three.js is missing (checked first, see :mod:`evakit.web.three_js`), the experiment
        lacks its gait library or ``gea.csv``, or its study database belongs to another
        study.
    """
    from starlette.applications import Starlette

    from evakit.web.auth import TokenMiddleware, new_token
    from evakit.web.routes import assets, perception, sessions, trials

    three = three_dir()  # first: a missing viewer library stops the start, before any bind
    if settings.stimuli not in ("live", "video"):
        raise ServeError(f"stimuli '{settings.stimuli}' must be live or video")
    exp = ExperimentDir(settings.experiment_dir)
    missing = [p for p in (exp.gaits_index, exp.gea) if not p.is_file()]
    if missing and settings.stimuli == "live":
        raise ServeError(
            f"{exp}: a live trial needs the gait library and its association "
            f"({', '.join(str(p) for p in missing)} missing); make them with `evakit gait "
            f"synth` and `evakit gea label` (or run `evakit demo`), or pass -e DIR"
        )
    if exp.database.is_file():  # another study's database: its sessions are not this study's
        from evakit.errors import StoreError
        from evakit.store.database import check_database_study

        try:
            check_database_study(exp.database, settings.study)
        except StoreError as exc:
            raise ServeError(exc.message) from exc
        if settings.stimuli == "live":
            _refuse_unservable_participants(exp.database)
    if settings.researcher_token is None:
        settings.researcher_token = settings.token or new_token()
    session_routes = sessions.routes(settings)
    if settings.perception_clips and not session_routes:
        raise ServeError(f"{exp}: the perception study needs the study database (run "
                         "`evakit schedule` first)")
    routes = [*trials.routes(settings), *session_routes, *perception.routes(settings),
              *assets.routes(three)]
    app = Starlette(routes=routes)
    app.state.settings = settings
    if settings.token:
        allow = sessions.participant_access(settings) if session_routes else None
        return TokenMiddleware(app, settings.token, allow=allow)
    return app
