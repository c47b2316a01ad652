"""The online gait perception study (paper Section 3.3): raters score gait clips.

==================================================  =============================================
``GET  /perception``                                a new rater: an id, then its first clip
``GET  /perception/{rater}``                        the rater's next clip (``?key=`` its key,
                                                    ``&client=`` the tab that may write)
``POST /perception/{rater}``                        one clip's ratings, every emotion 1..5
``POST /perception/{rater}/open``                   make this tab the one that writes
``GET  /perception/{rater}/clip/{gait}``            the rendered clip (``gait_clips.csv``)
==================================================  =============================================

Served when ``evakit serve --perception N`` is given: each rater gets ``N`` clips drawn for
them (:func:`evakit.sessions.perception.rater_gaits`). Ratings go through the ingest checks into
the ``ratings`` table (``evakit gea label`` reads it). Only one tab writes for a rater, and
another tab can take over: the sessions' rule, through the same functions
(:mod:`evakit.sessions.tabs`) and the same take-over page.
"""

from __future__ import annotations

import asyncio
import secrets
from urllib.parse import urlencode

from starlette.responses import FileResponse, RedirectResponse, Response
from starlette.routing import Route

from evakit.contracts.layout import ExperimentDir
from evakit.errors import EvakitError
from evakit.sessions.keys import key_matches, rater_key, session_secret
from evakit.sessions.perception import gait_clips, next_gait, rater_gaits, submit_rating
from evakit.sessions.refusal import SessionRefusedError
from evakit.sessions.tabs import open_tab, rater_writer, visit
from evakit.store.database import open_database
from evakit.web.app import ServerSettings
from evakit.web.routes.sessions import elsewhere_page, esc, page_html, read_form, refusal


def rater_link(secret: str, rater: str, **extra) -> str:
    """The URL of ``rater``'s rating pages (its key, and ``extra`` query fields)."""
    return f"/perception/{rater}?{urlencode({'key': rater_key(secret, rater), **extra})}"


def routes(settings: ServerSettings) -> list:
    """The perception routes (none unless ``settings.perception_clips`` is set)."""
    n = settings.perception_clips
    if not n:
        return []
    study = settings.study
    exp = ExperimentDir(settings.experiment_dir)
    db = exp.database
    clips = gait_clips(exp)
    conn = open_database(db, create=False)
    try:
        secret = session_secret(conn)
    finally:
        conn.close()
    scale = study.scales[study.perception.scale]
    labels = scale.labels or tuple(str(v) for v in range(scale.min, scale.max + 1))

    def ok(rater: str, request) -> bool:
        return key_matches(secret, rater, request.query_params.get("key"), kind="rater")

    def link(rater: str, **extra) -> str:
        return rater_link(secret, rater, **extra)

    def run(fn):
        def work():
            c = open_database(db, create=False)
            try:
                return fn(c)
            finally:
                c.close()
        return asyncio.to_thread(work)

    async def start(request) -> Response:
        return RedirectResponse(link("R" + secrets.token_hex(5)), status_code=303)

    async def show(request) -> Response:
        rater = request.path_params["rater"]
        if not ok(rater, request):
            return refusal(403, "this rating link is not valid")
        client = request.query_params.get("client")
        plan = rater_gaits(study, rater, clips, n)

        def work(c):
            tab = visit(c, rater_writer(rater), client)
            return tab, (next_gait(c, study, rater, plan) if tab.state == "writer" else None)
        tab, gait = await run(work)
        if tab.state == "opened":
            return RedirectResponse(link(rater, client=tab.client), status_code=303)
        if tab.state == "elsewhere":
            return elsewhere_page(rater_writer(rater), tab.opened,
                                  f"/perception/{rater}/open?"
                                  f"{urlencode({'key': request.query_params['key']})}")
        if gait is None:
            return page_html("Thank you", "<h1 id='title'>Thank you</h1><p id='end-text'>"
                             f"You rated all {len(plan)} clips.</p>")
        done = plan.index(gait)
        fields = "".join(
            f"<fieldset><legend>The character walks {esc(e)}.</legend><div class='scale'>"
            + "".join(f"<label><input type='radio' name='{esc(e)}' value='{v}' required> "
                      f"{v} {esc(lab) if scale.labels else ''}</label>"
                      for v, lab in zip(range(scale.min, scale.max + 1), labels, strict=True))
            + "</div></fieldset>" for e in study.emotions)
        body = (f"<p class='progress' id='progress'>Clip {done + 1} of {len(plan)}</p>"
                "<h1 id='title'>How does this character walk?</h1>"
                f"<video class='stage' id='stage' src='/perception/{esc(rater)}/clip/"
                f"{esc(gait)}?key={esc(request.query_params['key'])}' autoplay muted loop "
                "playsinline controls aria-label='The gait clip'></video>"
                f"<form method='post' action='{esc(link(rater))}'>"
                f"<input type='hidden' name='gait' value='{esc(gait)}'>"
                f"<input type='hidden' name='client' value='{esc(client)}'>{fields}"
                "<button type='submit'>Continue</button></form>")
        return page_html("Perception study", body)

    async def submit(request) -> Response:
        rater = request.path_params["rater"]
        if not ok(rater, request):
            return refusal(403, "this rating link is not valid")
        form, problem = await read_form(request)
        back = link(rater, client=form.get("client", "")) if form else link(rater)
        if problem:
            return refusal(*problem, back=back)
        plan = rater_gaits(study, rater, clips, n)
        try:
            await run(lambda c: submit_rating(c, study, rater, plan, form, db=db))
        except SessionRefusedError as exc:
            return refusal(exc.status, exc.message, back=back)
        except EvakitError as exc:  # the database busy or unreadable: as a session says it
            return refusal(503 if "try again" in exc.message else 500, exc.message, back=back)
        return RedirectResponse(back, status_code=303)

    async def take_over(request) -> Response:
        rater = request.path_params["rater"]
        if not ok(rater, request):
            return refusal(403, "this rating link is not valid")
        client = await run(lambda c: open_tab(c, rater_writer(rater)))
        return RedirectResponse(link(rater, client=client), status_code=303)

    async def clip(request) -> Response:
        rater, gait = request.path_params["rater"], request.path_params["gait"]
        if not ok(rater, request):
            return Response("not your link", 403, media_type="text/plain")
        if gait not in rater_gaits(study, rater, clips, n):
            return Response(f"'{gait[:40]}' is not one of this rater's clips", 404,
                            media_type="text/plain")
        return FileResponse(clips[gait], media_type="video/mp4")

    return [
        Route("/perception", start),
        Route("/perception/{rater}", show, methods=["GET"]),
        Route("/perception/{rater}", submit, methods=["POST"]),
        Route("/perception/{rater}/open", take_over, methods=["POST"]),
        Route("/perception/{rater}/clip/{gait}", clip),
    ]
