"""Real-time scheduling of the live engine's thread (``evakit serve --realtime``)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from evakit.web import realtime
from evakit.web.realtime import (
    REALTIME_PRIORITY,
    RealtimeGuard,
    is_realtime,
    probe_realtime,
    release_realtime,
    request_realtime,
)

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "eva2019.yaml"
LINUX = hasattr(os, "SCHED_RR") and Path("/proc/self/task").is_dir()
PERMITTED = LINUX and probe_realtime().realtime
needs_permission = pytest.mark.skipif(
    not PERMITTED, reason="this user may not use SCHED_RR here (no CAP_SYS_NICE, rtprio limit 0)")


def _unshare_works() -> bool:
    if not LINUX or shutil.which("unshare") is None:
        return False
    return subprocess.run(["unshare", "--user", "true"], capture_output=True).returncode == 0


def in_thread(fn):
    """``fn()`` on a new thread (the test process's own threads keep their scheduling)."""
    out: list = []
    t = threading.Thread(target=lambda: out.append(fn()))
    t.start()
    t.join()
    return out[0]


@needs_permission
def test_the_thread_runs_round_robin_and_what_it_starts_does_not():
    def body():
        got = request_realtime()
        me = is_realtime()
        policy = os.sched_getscheduler(0)
        priority = os.sched_getparam(0).sched_priority
        child = []
        t = threading.Thread(target=lambda: child.append(is_realtime()))
        t.start()
        t.join()
        proc = subprocess.run([sys.executable, "-c", "import os; print(os.sched_getscheduler(0))"],
                              capture_output=True, text=True, check=True)
        release_realtime()
        return got, me, policy, priority, child[0], int(proc.stdout), is_realtime()

    got, me, policy, priority, child, proc_policy, after = in_thread(body)
    assert got.realtime and got.description == (
        f"real-time scheduling (SCHED_RR, priority {REALTIME_PRIORITY})")
    assert me and policy == os.SCHED_RR | os.SCHED_RESET_ON_FORK and priority == REALTIME_PRIORITY
    assert not child, "a thread started by the engine thread must get the normal policy"
    assert proc_policy == os.SCHED_OTHER, "a process it starts must get the normal policy"
    assert not after, "release_realtime must restore the normal policy"
    assert not is_realtime(), "the calling thread of the test was changed"


@needs_permission
def test_probe_leaves_the_calling_thread_alone():
    assert probe_realtime().realtime
    assert not is_realtime()


@pytest.mark.skipif(not _unshare_works(), reason="needs util-linux unshare --user")
def test_where_the_kernel_refuses_the_reason_is_given_and_nothing_changes():
    # a new user namespace has no CAP_SYS_NICE on the machine; the rtprio limit is set to 0
    code = ("import os, resource\n"
            "resource.setrlimit(resource.RLIMIT_RTPRIO, (0, 0))\n"
            "from evakit.web.realtime import request_realtime, is_realtime\n"
            "r = request_realtime()\n"
            "print(r.realtime, is_realtime(), os.sched_getscheduler(0) == os.SCHED_OTHER)\n"
            "print(r.description)\n")
    out = subprocess.run(["unshare", "--user", sys.executable, "-c", code],
                         capture_output=True, text=True, check=True).stdout.splitlines()
    assert out[0] == "False False True"
    assert out[1].startswith("normal scheduling (real-time scheduling is not permitted: ")
    assert "rtprio" in out[1] and "CAP_SYS_NICE" in out[1]


def test_an_error_other_than_permission_is_reported(monkeypatch):
    def refuse(pid, policy, param):
        raise OSError(22, "Invalid argument")

    monkeypatch.setattr(realtime.os, "sched_setscheduler", refuse)
    got = request_realtime()
    assert not got.realtime
    assert got.description == "normal scheduling (SCHED_RR refused: Invalid argument)"


def test_the_cli_passes_the_choice_on(monkeypatch):
    seen = []

    def fake_run_server(settings, host, port, *, on_ready, realtime, on_scheduling):
        seen.append(realtime)
        on_scheduling(realtime_module_scheduling(realtime))

    def realtime_module_scheduling(choice):
        return realtime.Scheduling(bool(choice), f"choice {choice}")

    import evakit.web.serve

    monkeypatch.setattr(evakit.web.serve, "run_server", fake_run_server)
    from evakit.cli import cli

    runner = CliRunner()
    outputs = []
    for flag in ((), ("--realtime",), ("--no-realtime",)):
        res = runner.invoke(cli, ["serve", str(CONFIG), "-e", "/nonexistent", *flag])
        assert res.exit_code == 0, res.output
        outputs.append(res.output)
    assert seen == [None, True, False]
    assert [o.strip() for o in outputs] == [
        "engine: choice None", "engine: choice True", "engine: choice False"]


@pytest.mark.skipif(not _unshare_works(), reason="needs util-linux unshare --user")
def test_serve_realtime_refuses_to_start_without_permission_at_once(tmp_path):
    code = ("import resource\n"
            "resource.setrlimit(resource.RLIMIT_RTPRIO, (0, 0))\n"
            "from evakit.cli import main\n"
            "main()\n")
    t0 = time.monotonic()
    res = subprocess.run(["unshare", "--user", sys.executable, "-c", code, "serve", str(CONFIG),
                          "-e", str(tmp_path), "--port", "0", "--realtime"],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2, res.stdout + res.stderr
    assert "--realtime: normal scheduling (real-time scheduling is not permitted" in res.stderr
    assert time.monotonic() - t0 < 30


def _children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(entry.name))
    return out


@pytest.mark.skipif(not LINUX, reason="reads thread scheduling from /proc (Linux)")
def test_serve_steps_on_a_realtime_loop_and_nothing_else_is(exp):
    cmd = [sys.executable, "-c", "from evakit.cli import main; main()", "serve", str(CONFIG),
           "-e", str(exp), "--port", "0"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        lines = []
        while not lines or "http://" not in lines[-1]:
            line = proc.stdout.readline()
            assert line, f"evakit serve exited ({proc.wait()}): {''.join(lines)}"
            lines.append(line)
        engine = [x for x in lines if x.startswith("engine: ")]
        assert len(engine) == 1
        threads = [int(t.name) for t in Path(f"/proc/{proc.pid}/task").iterdir()]
        rt = [t for t in threads if is_realtime(t)]
        workers = _children(proc.pid)
        assert workers, "the server started no worker process"
        if PERMITTED:
            assert engine[0].strip() == (
                f"engine: real-time scheduling (SCHED_RR, priority {REALTIME_PRIORITY})")
            assert rt == [proc.pid], "only the event loop (the main thread) runs real-time"
        else:
            assert engine[0].startswith("engine: normal scheduling (") and rt == []
        assert not any(is_realtime(w) for w in workers)
    finally:
        proc.terminate()
        proc.wait(timeout=30)


@needs_permission
def test_the_guard_releases_a_thread_that_keeps_a_core_busy():
    def body():
        request_realtime()
        released = []
        guard = RealtimeGuard.for_this_thread(limit=0.5, window_s=0.1, strikes=2,
                                              on_release=released.append).start()
        t0 = time.monotonic()
        while is_realtime() and time.monotonic() - t0 < 5.0:
            sum(range(20000))  # a loop that never sleeps
        took = time.monotonic() - t0
        still = is_realtime()
        guard.stop()
        release_realtime()
        return took, still, released, guard.released_share

    took, still, released, share = in_thread(body)
    assert not still, "the guard did not release a thread busy for 5 s"
    assert took < 3.0
    assert len(released) == 1 and released[0] == share and share > 0.5


@needs_permission
def test_the_guard_leaves_a_thread_that_sleeps_between_steps():
    def body():
        request_realtime()
        guard = RealtimeGuard.for_this_thread(limit=0.5, window_s=0.1, strikes=2).start()
        t0 = time.monotonic()
        while time.monotonic() - t0 < 0.8:  # 90 Hz steps of about 1 ms
            t = time.monotonic()
            while time.monotonic() - t < 0.001:
                pass
            time.sleep(1 / 90)
        still = is_realtime()
        guard.stop()
        release_realtime()
        return still, guard.released_share

    still, share = in_thread(body)
    assert still and share is None
