"""The trial worker process: builds and saves exactly what the server's process would."""

from __future__ import annotations

import asyncio
import math
import os
import pickle
import signal
from pathlib import Path

import numpy as np
import pytest

from evakit.config import load_layout
from evakit.errors import SimulationError
from evakit.sim.trial import load_trial
from evakit.web.live import LiveTrial, save_recording
from evakit.web.protocol import Pose
from evakit.web.shared_frames import SharedFrames, attach
from evakit.web.workers import TrialWorkers

SHM = Path("/dev/shm")


@pytest.fixture(scope="module")
def workers(study, library_exp):
    """A started worker (warmed up on the test library), stopped after the module."""
    w = TrialWorkers(study, library_exp)
    w.start()
    yield w
    w.close()


def walk(live: LiveTrial, frames: int | None = None) -> None:
    """Step ``live`` with a participant circling the start point (same poses every time)."""
    x, z = live.layout.participant.position
    for f in range(live.frames if frames is None else frames):
        a = 2 * math.pi * f / live.frames
        live.submit(Pose(f * 11.0, np.array([x + math.cos(a), 1.65, z + math.sin(a)]),
                         np.array([0.0, 0.0, 0.0, 1.0])), now=f / live.rate_hz)
        live.step()


def build(workers, exp, participant, scenario="garden", condition="eva-g"):
    return asyncio.run(workers.build(scenario, condition, participant, library_dir=exp / "gaits",
                                     gea_path=exp / "gea.csv", rate_hz=30.0, duration_s=1.0))


def test_a_pickled_live_setup_steps_as_the_original(study, exp):
    """What the worker sends back (the setup, pickled before its first step) is the trial."""
    layout = load_layout(study.layout_path("crossing"))
    kw = dict(library_dir=exp / "gaits", gea_path=exp / "gea.csv", rate_hz=30.0,
              duration_s=1.0)
    here = LiveTrial(study, layout, "crossing", "eva-g", "W01", **kw)
    copied = LiveTrial(study, layout, "crossing", "eva-g", "W01",
                       setup=pickle.loads(pickle.dumps(here.setup)))
    walk(here)
    walk(copied)
    for key in ("root", "heading", "joints", "flex", "rot"):
        assert np.array_equal(getattr(here.recorder, key), getattr(copied.recorder, key)), key
    assert here.setup.engine.participant_pushes == copied.setup.engine.participant_pushes


def test_a_trial_built_in_the_worker_is_the_trial_built_here(study, exp, workers):
    remote = build(workers, exp, "W02")
    assert remote.shared_frames is not None  # recorded into shared memory
    assert remote.recorder.joints.base is not None
    here = LiveTrial(study, load_layout(study.layout_path("garden")), "garden", "eva-g", "W02",
                     library_dir=exp / "gaits", gea_path=exp / "gea.csv", rate_hz=30.0,
                     duration_s=1.0)
    walk(remote)
    walk(here)
    for key in ("root", "heading", "joints", "flex", "rot"):
        assert np.array_equal(getattr(here.recorder, key), getattr(remote.recorder, key)), key
    assert remote.setup.meta == here.setup.meta
    remote.release()


def test_the_worker_saves_the_bytes_the_server_would(exp, workers):
    """The same recording saved by the worker (from shared memory) and by a thread here."""
    live = build(workers, exp, "W03")
    walk(live, frames=live.frames - 5)  # ended early: only what was stepped is saved
    mine = save_recording(live, exp / "trials" / "here.npz")
    theirs = workers.submit_save(live, exp / "trials" / "garden__eva-g__W03.npz").result(60)
    assert theirs.read_bytes() == mine.read_bytes()
    trial = load_trial(theirs)
    assert trial.num_frames == live.frames - 5 and trial.meta["manipulation"]
    assert not list((exp / "trials").glob(".*partial"))
    name = live.shared_frames.layout.name
    assert name.startswith(f"evakit-{os.getpid()}-")
    live.release()
    assert live.shared_frames.released
    if SHM.is_dir():
        assert not (SHM / name.lstrip("/")).exists()
    assert live.recorder.joints[0].sum() == load_trial(theirs).joints[0].sum()  # still mapped


def test_the_worker_never_saves_over_a_recording_unless_told_to(exp, workers):
    """A recording whose name another server took meanwhile is kept in trials/conflicts/ by
    the worker too; ``replace=True`` (``evakit serve --force``) replaces it."""
    path = exp / "trials" / "garden__eva-g__W09.npz"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(b"another server's recording")
    live = build(workers, exp, "W09")
    walk(live, frames=4)
    kept = workers.submit_save(live, path).result(60)
    assert path.read_bytes() == b"another server's recording"
    assert kept.parent == exp / "trials" / "conflicts" and load_trial(kept).num_frames == 4
    assert workers.submit_save(live, path, replace=True).result(60) == path
    assert load_trial(path).num_frames == 4
    live.release()


def test_a_trial_that_cannot_be_built_says_why_through_the_worker(exp, workers):
    with pytest.raises(SimulationError, match="unknown condition 'nope'") as err:
        build(workers, exp, "W04", condition="nope")
    assert err.value.bad_input


def test_shared_frames_are_read_by_another_mapping_and_removed():
    frames = SharedFrames({"a": ((3, 2), "float32"), "b": ((5,), "float64")})
    frames.arrays["a"][:] = np.arange(6).reshape(3, 2)
    frames.arrays["b"][:] = 0.5
    seen = attach(frames.layout)
    assert seen["a"].tolist() == [[0, 1], [2, 3], [4, 5]] and seen["b"].tolist() == [0.5] * 5
    assert seen["b"].ctypes.data % 64 == 0  # every array aligned
    frames.release()
    frames.release()  # twice is fine
    with pytest.raises(FileNotFoundError):
        attach(frames.layout)
    assert seen["a"][2, 1] == 5  # what was opened stays readable


def test_an_array_outlives_its_released_block():
    """The mapping goes with the last array on it, not with the block object (SharedMemory's
    own close unmapped pages that arrays still pointed into: the next write crashed). In a
    subprocess, so that a crash fails this test instead of stopping the run."""
    import subprocess
    import sys

    code = ("import gc; from evakit.web.shared_frames import SharedFrames\n"
            "f = SharedFrames({'a': ((1000,), 'float64')}); held = f.arrays['a']\n"
            "f.release(); del f; gc.collect(); held[:] = 1.5; print(held.sum())\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "1500.0"


@pytest.mark.skipif(not hasattr(os, "posix_fallocate") or not SHM.is_dir(),
                    reason="Linux's /dev/shm and posix_fallocate")
def test_a_block_that_does_not_fit_is_refused_when_made():
    """Without the pages taken at once a full tmpfs would kill the server with SIGBUS
    when the recording reached them; 256 GiB cannot be given here."""
    before = {p.name for p in SHM.iterdir()}
    with pytest.raises(OSError):
        SharedFrames({"a": ((2**38,), "uint8")})
    assert {p.name for p in SHM.iterdir()} <= before  # nothing left behind


@pytest.mark.skipif(not SHM.is_dir(), reason="Linux's /dev/shm")
def test_blocks_of_dead_servers_are_swept():
    import subprocess
    import sys

    from evakit.web.shared_frames import sweep_stale_blocks

    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)
    dead = SHM / f"evakit-{int(gone.stdout)}-abc123"
    mine = SHM / f"evakit-{os.getpid()}-abc123"
    other = SHM / "somebody-else-123"
    for p in (dead, mine, other):
        p.write_bytes(b"x")
    try:
        assert dead.name in sweep_stale_blocks()
        assert not dead.exists() and mine.exists() and other.exists()
    finally:
        for p in (dead, mine, other):
            p.unlink(missing_ok=True)


def test_ctrl_c_in_the_terminal_leaves_the_worker_saving(exp, workers):
    """Ctrl-C reaches the worker too (the terminal's whole process group): it ignores it, so a
    save in flight is written and the worker stays in use."""
    live = build(workers, exp, "W08")
    walk(live)
    os.kill(workers.worker_pid, signal.SIGINT)
    path = workers.submit_save(live, exp / "trials" / "garden__eva-g__W08.npz").result(60)
    assert load_trial(path).num_frames == live.frames
    assert workers.in_process and not workers.broken
    again = build(workers, exp, "W09")
    assert again.shared_frames is not None
    again.release()
    live.release()


def test_a_dead_worker_loses_no_recording(study, library_exp, exp):
    """Killed while the server runs: the save (and every later build) runs in a thread here."""
    w = TrialWorkers(study)  # no warm-up: starts in about a second
    w.start()
    try:
        live = build(w, exp, "W05")
        walk(live)
        os.kill(w.worker_pid, signal.SIGKILL)
        path = exp / "trials" / "garden__eva-g__W05.npz"
        saved = w.submit_save(live, path).result(60)
        assert saved == path and load_trial(path).num_frames == live.frames
        assert w.broken and not w.in_process
        again = build(w, exp, "W06")  # now in this process, in private memory
        assert again.shared_frames is None and again.frames == live.frames
        live.release()
    finally:
        w.close()


def test_a_trial_too_big_for_shared_memory_is_recorded_privately(exp, workers, monkeypatch):
    """No room in /dev/shm (the block is refused when made): the trial is recorded in private
    memory and its arrays sent to the worker with the save."""
    import errno

    def full(fields):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr("evakit.web.workers.SharedFrames", full)
    live = build(workers, exp, "W07")
    assert live.shared_frames is None
    walk(live)
    path = workers.submit_save(live, exp / "trials" / "garden__eva-g__W07.npz").result(60)
    assert path.read_bytes() == save_recording(live, exp / "trials" / "here.npz").read_bytes()
