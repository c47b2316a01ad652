"""The online gait perception study (Section 3.3) over HTTP: raters, clips, ratings table."""

from __future__ import annotations

import re
import sqlite3

import pytest
from click.testing import CliRunner
from session_fixtures import gait_clip_files, gait_experiment
from starlette.testclient import TestClient

from evakit.cli import cli
from evakit.sessions.perception import rater_gaits
from evakit.web.app import ServerSettings, create_app

N = 3


@pytest.fixture
def perception(short, sexp):
    gait_experiment(sexp)
    ids = gait_clip_files(sexp)
    app = create_app(ServerSettings(study=short, experiment_dir=sexp, stimuli="video",
                                    researcher_token="R", perception_clips=N))
    return TestClient(app), ids


def dump(db) -> str:
    conn = sqlite3.connect(db)
    try:
        return "\n".join(conn.iterdump())
    finally:
        conn.close()


def test_raters_rate_their_clips_into_the_ratings_table(perception, short, sexp):
    client, ids = perception
    db = sexp / "study.sqlite"
    given = {}
    raters = []
    for r_i in range(2):
        r = client.get("/perception")
        rater, key = re.search(r"/perception/(R[0-9a-f]+)\?key=([A-Za-z0-9_-]+)",
                               str(r.url)).groups()
        raters.append(rater)
        plan = rater_gaits(short, rater, ids, N)
        assert len(set(plan)) == N and set(plan) <= set(ids)
        assert plan == rater_gaits(short, rater, ids, N)  # seeded: the same every time
        for k in range(N):
            text = client.get(f"/perception/{rater}?key={key}").text
            assert f"Clip {k + 1} of {N}" in text
            gait = re.search(r"name='gait' value='([^']+)'", text).group(1)
            assert gait == plan[k]
            assert client.get(f"/perception/{rater}/clip/{gait}?key={key}").content[4:8] == \
                b"ftyp"
            form = {e: str(1 + (j + k + r_i) % 5) for j, e in enumerate(short.emotions)}
            given.update({(gait, rater, e): int(v) for e, v in form.items()})
            assert client.post(f"/perception/{rater}?key={key}", data={"gait": gait, **form},
                               follow_redirects=False).status_code == 303
        assert "You rated all" in client.get(f"/perception/{rater}?key={key}").text
    conn = sqlite3.connect(db)
    stored = {(g, r, e): v for g, r, e, v in conn.execute(
        "SELECT gait_id, rater, emotion, rating FROM ratings")}
    assert stored == given
    assert conn.execute("SELECT count(*) FROM ingests WHERE kind='ratings' AND format='web'"
                        ).fetchone()[0] == 2 * N
    conn.close()
    out = sexp / "gea_web.csv"
    result = CliRunner().invoke(cli, ["gea", "label", str(db), "-c", str(short.source),
                                      "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert out.is_file()


@pytest.mark.parametrize("case", ["not my clip", "out of scale", "missing emotion",
                                  "unknown field", "later clip", "changed", "wrong key"])
def test_hostile_ratings_are_refused(perception, short, sexp, case):
    client, ids = perception
    r = client.get("/perception")
    rater, key = re.search(r"/perception/(R[0-9a-f]+)\?key=([A-Za-z0-9_-]+)",
                           str(r.url)).groups()
    plan = rater_gaits(short, rater, ids, N)
    good = {e: "3" for e in short.emotions}
    url = f"/perception/{rater}?key={key}"
    client.post(url, data={"gait": plan[0], **good})
    db = sexp / "study.sqlite"
    before = dump(db)
    assert client.post(url, data={"gait": plan[0], **good},
                       follow_redirects=False).status_code == 303  # replay: no-op
    assert dump(db) == before
    other = next(g for g in ids if g not in plan)
    form, expected = {
        "not my clip": ({"gait": other, **good}, 404),
        "out of scale": ({"gait": plan[1], **good, short.emotions[0]: "6"}, 400),
        "missing emotion": ({"gait": plan[1], short.emotions[0]: "2"}, 400),
        "unknown field": ({"gait": plan[1], **good, "rater": "R0"}, 400),
        "later clip": ({"gait": plan[2], **good}, 409),
        "changed": ({"gait": plan[0], **good, short.emotions[1]: "5"}, 409),
        "wrong key": ({"gait": plan[1], **good}, 403),
    }[case]
    target = url if case != "wrong key" else f"/perception/{rater}?key={'A' * 22}"
    r = client.post(target, data=form, follow_redirects=False)
    assert r.status_code == expected, r.text
    assert dump(db) == before
