"""``run_session`` keeps real time: a slow client gets the newest frames, the file gets all."""

from __future__ import annotations

import asyncio
import time

from evakit.config import load_layout
from evakit.sim.trial import load_trial
from evakit.web.live import LiveTrial, run_session
from evakit.web.protocol import decode_frame


class SlowSocket:
    """A socket whose every send takes ``delay`` s (a client that cannot keep up)."""

    def __init__(self, delay: float) -> None:
        self.delay, self.frames, self.texts = delay, [], []

    async def receive(self):
        await asyncio.sleep(3600)  # the client never sends anything

    async def send_bytes(self, data):
        await asyncio.sleep(self.delay)
        self.frames.append(decode_frame(data)["step"])

    async def send_text(self, text):
        self.texts.append(text)

    async def close(self):
        pass


def test_a_slow_client_gets_fresh_frames_and_the_recording_keeps_every_step(study, exp):
    layout = load_layout(study.layout_path("garden"))
    live = LiveTrial(study, layout, "garden", "eva-g", "P30", library_dir=exp / "gaits",
                     gea_path=exp / "gea.csv", rate_hz=90.0, duration_s=1.0)
    ws = SlowSocket(delay=0.05)  # about 4.5 step periods per frame sent
    t0 = time.perf_counter()
    saved = asyncio.run(run_session(live, ws, exp / "trials" / "garden__eva-g__P30.npz"))
    wall = time.perf_counter() - t0
    trial = load_trial(saved)
    assert trial.num_frames == 90 and trial.meta["live"]["completed"] is True
    unsent = trial.meta["live"]["unsent_frames"]
    assert unsent > 45 and len(ws.frames) + unsent == 90
    assert ws.frames == sorted(ws.frames) and ws.frames[-1] == 89
    assert wall < 3.0  # wall-clock time is kept (a backlog would take 90 x 50 ms = 4.5 s)
    assert '"ended_by": "completed"' in ws.texts[-1]
