"""Real-time scheduling of the engine's thread for ``evakit serve`` (Linux).

The server steps every live trial on one event-loop thread, 90 times a second. Under the
kernel's normal policy that thread waits for a core like every other thread when it wakes,
and on a desktop where the browser (software WebGL keeps every core busy) or anything else
runs beside it, a step can start more than a period late. With ``SCHED_RR`` the thread gets a
core as soon as it wakes; it runs for well under a millisecond per session and step and sleeps
in between, so the other processes keep almost all of the machine (and the kernel's real-time
throttling, ``sched_rt_runtime_us``, keeps a share for them whatever happens).

The policy is set with ``SCHED_RESET_ON_FORK``: threads and processes the engine thread starts
later (thread pools, the trial worker) get the normal policy, so only the event loop runs
real-time.
"""

from __future__ import annotations

import os
import threading
from dataclasses import dataclass

REALTIME_PRIORITY = 10
"""``SCHED_RR`` priority of the engine thread (1-99): above every normal thread, below the
real-time threads of audio servers and the kernel (which use 50 and more)."""

HOW_TO_ALLOW = ("allow it with a real-time priority limit of at least "
                f"{REALTIME_PRIORITY} for this user (`rtprio` in /etc/security/limits.conf, "
                "`ulimit -r`) or the CAP_SYS_NICE capability")


@dataclass(frozen=True)
class Scheduling:
    """How the engine thread is scheduled.

    Attributes
    ----------
    realtime : bool
        True when the thread runs ``SCHED_RR``.
    description : str
        One line for the researcher: the policy, or why real-time scheduling was not used.
    """

    realtime: bool
    description: str


def request_realtime(priority: int = REALTIME_PRIORITY) -> Scheduling:
    """Run the calling thread under ``SCHED_RR`` at ``priority``, if this process may.

    Parameters
    ----------
    priority : int
        Real-time priority, 1-99.

    Returns
    -------
    Scheduling
        ``realtime`` False (and the reason) where the system has no ``SCHED_RR`` or the user
        may not use it; the thread's scheduling is then unchanged.
    """
    if not hasattr(os, "SCHED_RR") or not hasattr(os, "SCHED_RESET_ON_FORK"):
        return Scheduling(False, "normal scheduling (this system offers no SCHED_RR)")
    try:
        os.sched_setscheduler(0, os.SCHED_RR | os.SCHED_RESET_ON_FORK,
                              os.sched_param(priority))
    except PermissionError:
        return Scheduling(False, "normal scheduling (real-time scheduling is not permitted: "
                                 f"{HOW_TO_ALLOW})")
    except OSError as exc:
        return Scheduling(False, f"normal scheduling (SCHED_RR refused: {exc.strerror or exc})")
    return Scheduling(True, f"real-time scheduling (SCHED_RR, priority {priority})")


def probe_realtime(priority: int = REALTIME_PRIORITY) -> Scheduling:
    """What :func:`request_realtime` would give, tried on a short-lived thread of its own
    (the calling thread's scheduling is not changed)."""
    result: list[Scheduling] = []
    probe = threading.Thread(target=lambda: result.append(request_realtime(priority)),
                             name="evakit-realtime-probe")
    probe.start()
    probe.join()
    return result[0]


def release_realtime() -> None:
    """Put the calling thread back under the normal policy (after :func:`request_realtime`)."""
    if hasattr(os, "SCHED_OTHER"):
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))


def is_realtime(pid: int = 0) -> bool:
    """Whether thread ``pid`` (0: the calling one) runs ``SCHED_RR`` or ``SCHED_FIFO``."""
    policy = os.sched_getscheduler(pid) & ~getattr(os, "SCHED_RESET_ON_FORK", 0)
    return policy in (getattr(os, "SCHED_RR", -1), getattr(os, "SCHED_FIFO", -1))
