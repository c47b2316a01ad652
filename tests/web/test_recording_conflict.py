"""Two servers on one experiment folder: a live recording never replaces another.

Both servers find ``trials/<s>__<c>__<p>.npz`` absent when the participant's trial starts (each
checks only its own sessions), so the name is taken at save time: the first save keeps it, the
second recording is kept in ``trials/conflicts/`` under a conflict name, the server logs it and
the ``end`` message says so; with ``--force`` the second replaces the first as before.
"""

from __future__ import annotations

import asyncio
import json
import logging
import threading
from datetime import UTC, datetime
from pathlib import Path

from test_live_session import SlowSocket
from test_server import FACING, client, run_trial

from evakit.config import load_layout
from evakit.contracts.layout import ExperimentDir, conflict_recording
from evakit.render.trials import plan_recorded
from evakit.sim.trial import load_trial
from evakit.web.live import LiveTrial, run_session, save_recording
from evakit.web.protocol import encode_pose


def short_live(study, exp, participant="P11", frames=6, step=True) -> LiveTrial:
    """A live trial of ``frames`` frames at 30 Hz, stepped to its end when ``step``."""
    layout = load_layout(study.layout_path("garden"))
    live = LiveTrial(study, layout, "garden", "eva-g", participant, library_dir=exp / "gaits",
                     gea_path=exp / "gea.csv", rate_hz=30.0, duration_s=frames / 30.0)
    while step and not live.done:
        live.step()
    return live


def end_message(ws: SlowSocket) -> dict:
    return json.loads(ws.texts[-1])


def test_two_servers_recording_one_participant_keep_both_recordings(study, exp, caplog):
    url = "/ws/trial/crossing/eva-g?participant=P11"
    first, second = client(study, exp), client(study, exp)  # two apps: two servers
    path = exp / "trials" / "crossing__eva-g__P11.npz"
    caplog.set_level(logging.WARNING, logger="evakit.web")
    with first.websocket_connect(url) as a, second.websocket_connect(url) as b:
        # both trials have started: each server found no recording of that name
        _, _, end_a = run_trial(a, [])
        mine = path.read_bytes()
        _, _, end_b = run_trial(b, [encode_pose(k, [7.0, 1.6, 7.0 + 0.01 * k], FACING)
                                    for k in range(3)])
    assert end_a["recording"] == path.name and "conflict" not in end_a
    assert path.read_bytes() == mine  # the first participant's data is untouched
    kept = sorted((exp / "trials" / "conflicts").glob("*.npz"))
    assert len(kept) == 1
    assert end_b["conflict"] == path.name
    assert end_b["kept_as"] == f"conflicts/{kept[0].name}" and end_b["recording"] == kept[0].name
    assert kept[0].name.startswith("crossing__eva-g__P11.conflict-")
    assert len(load_trial(kept[0]).pose_log) == 3 and len(load_trial(path).pose_log) == 0
    logged = [r.getMessage() for r in caplog.records if "nothing was overwritten" in r.getMessage()]
    assert len(logged) == 1 and str(kept[0]) in logged[0] and "P11" in logged[0]
    assert not list((exp / "trials").glob(".*partial"))  # no temporary file left


def test_with_force_the_second_server_replaces_the_recording(study, exp):
    url = "/ws/trial/crossing/eva-g?participant=P12"
    first, second = client(study, exp), client(study, exp, force=True)
    path = exp / "trials" / "crossing__eva-g__P12.npz"
    with first.websocket_connect(url) as a, second.websocket_connect(url) as b:
        run_trial(a, [])
        _, _, end_b = run_trial(b, [encode_pose(1, [7.0, 1.6, 7.0], FACING)])
    assert end_b["recording"] == path.name and "conflict" not in end_b
    assert len(load_trial(path).pose_log) == 1
    assert not (exp / "trials" / "conflicts").exists()


def test_run_session_reports_a_taken_name_in_its_result(study, exp, caplog):
    taken = exp / "trials" / "garden__eva-g__P13.npz"
    taken.parent.mkdir(parents=True)
    taken.write_bytes(b"another server's recording")
    live = short_live(study, exp, "P13", frames=6, step=False)
    ws = SlowSocket(delay=0.0)
    caplog.set_level(logging.WARNING, logger="evakit.web")
    saved = asyncio.run(run_session(live, ws, taken))
    assert taken.read_bytes() == b"another server's recording"
    assert saved.parent == exp / "trials" / "conflicts" and saved.stem.startswith(
        "garden__eva-g__P13.conflict-")
    assert load_trial(saved).num_frames == 6
    end = end_message(ws)
    assert end["conflict"] == taken.name and end["kept_as"] == f"conflicts/{saved.name}"
    assert any(str(saved) in r.getMessage() for r in caplog.records)


def test_racing_savers_each_keep_a_whole_file(study, exp):
    """Eight threads save eight different recordings under one name at the same moment:
    one holds the name, seven are kept under distinct conflict names, every file loads."""
    path = exp / "trials" / "garden__eva-g__P14.npz"
    lives = [short_live(study, exp, "P14", frames=2 + k) for k in range(8)]
    start = threading.Barrier(len(lives))
    kept: list[Path] = []

    def save(live: LiveTrial) -> None:
        start.wait()
        kept.append(save_recording(live, path))

    threads = [threading.Thread(target=save, args=(lv,)) for lv in lives]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert len(kept) == 8 and len(set(kept)) == 8 and kept.count(path) == 1
    frames = sorted(load_trial(p).num_frames for p in kept)
    assert frames == list(range(2, 10))  # every recording, whole
    assert sorted(p.name for p in (exp / "trials").iterdir()) == ["conflicts", path.name]


def test_a_conflict_name_never_replaces_a_file_either(study, exp):
    path = exp / "trials" / "garden__eva-g__P15.npz"
    now = datetime(2026, 12, 15, 11, 2, 3, tzinfo=UTC)
    first = conflict_recording(path, "20261215T110203Z")
    first.parent.mkdir(parents=True)
    path.write_bytes(b"theirs")
    first.write_bytes(b"an earlier conflict")
    live = short_live(study, exp, "P15", frames=2)
    kept = live.trial().save_new(path, now=now)
    assert kept == first.with_name("garden__eva-g__P15.conflict-20261215T110203Z-2.npz")
    assert first.read_bytes() == b"an earlier conflict" and path.read_bytes() == b"theirs"


def test_without_hard_links_a_recording_is_still_written_exclusively(study, exp, monkeypatch):
    """A file system without hard links (FAT, some network shares): ``open(path, 'xb')``."""
    import errno
    import os

    def no_links(src, dst):
        raise OSError(errno.EPERM, "Operation not permitted", str(dst))

    monkeypatch.setattr(os, "link", no_links)
    path = exp / "trials" / "garden__eva-g__P16.npz"
    live = short_live(study, exp, "P16", frames=2)
    assert save_recording(live, path) == path and load_trial(path).num_frames == 2
    other = short_live(study, exp, "P16", frames=3)
    kept = save_recording(other, path)
    assert kept.parent.name == "conflicts" and load_trial(kept).num_frames == 3
    assert load_trial(path).num_frames == 2
    assert not list((exp / "trials").glob(".*partial"))


def test_a_conflict_recording_is_no_trial_for_render_or_the_layout(study, exp):
    """``evakit render trials --recorded`` lists the recordings, not the conflict copies; a
    conflict copy moved back beside the trials is still no recording."""
    path = exp / "trials" / "garden__eva-g__P17.npz"
    save_recording(short_live(study, exp, "P17", frames=2), path)
    kept = save_recording(short_live(study, exp, "P17", frames=3), path)
    assert kept.parent == ExperimentDir(exp).conflicts
    assert [j.manifest for j in plan_recorded(study, exp)] == [path]
    moved = exp / "trials" / kept.name
    kept.rename(moved)
    assert moved in (exp / "trials").glob("*__*__*.npz")  # the glob sees it; the plan does not
    assert [j.manifest for j in plan_recorded(study, exp)] == [path]


def test_another_writers_temporary_file_is_not_touched(study, exp):
    """The temporary name is the writer's own: a file at the old shared name
    (``<name>.tmp``, another process in the middle of its write) is left alone."""
    path = exp / "trials" / "garden__eva-g__P18.npz"
    path.parent.mkdir(parents=True)
    theirs = path.with_name(path.name + ".tmp")
    theirs.write_bytes(b"half of another process's recording")
    live = short_live(study, exp, "P18", frames=2)
    live.trial().save(path)  # the offline save (evakit simulate trial) too
    assert theirs.read_bytes() == b"half of another process's recording"
    save_recording(live, path.with_name("garden__eva-g__P19.npz"))
    assert load_trial(path).num_frames == 2
