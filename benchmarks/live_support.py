"""What the live benchmarks share: a small experiment, and ``evakit serve`` in a subprocess.

The server runs in its own process (as it does for a lab), so the measuring client and the
browser never share its interpreter.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "eva2019.yaml"


def make_experiment(directory: Path) -> Path:
    """8 procedural walking gaits (2 per emotion) and a gea.csv labelling them."""
    import pandas as pd

    from evakit.gait.library import save_library
    from evakit.sim.bench import walking_gait

    speeds = {"happy": 1.5, "angry": 1.6, "sad": 0.9, "neutral": 1.25}
    gaits, rows = [], []
    for k, (emotion, v) in enumerate(speeds.items()):
        for j, gender in enumerate(("male", "female")):
            gait_id = f"w{2 * k + j:02d}"
            gaits.append(walking_gait(gait_id, speed=v, cycle_s=1.0 + 0.1 * j, gender=gender,
                                      emotion=emotion, head_pitch_deg=5.0))
            rows.append({"gait_id": gait_id, "label": emotion})
    save_library(gaits, directory / "gaits")
    gea = pd.DataFrame(rows)
    for e in speeds:
        gea[f"mean_{e}"] = 3.0
    gea["n_ratings"] = 10
    gea.to_csv(directory / "gea.csv", index=False)
    return directory


@contextlib.contextmanager
def served(duration_s: float, extra: tuple[str, ...] = ()):
    """``evakit serve`` on a free loopback port in a subprocess; yields (base URL, exp dir)."""
    with tempfile.TemporaryDirectory(prefix="evakit-live-bench-") as tmp:
        exp = make_experiment(Path(tmp))
        cmd = [sys.executable, "-c", "from evakit.cli import main; main()", "serve",
               str(CONFIG), "-e", str(exp), "--port", "0", "--duration", str(duration_s),
               *extra]
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, env=env)
        try:
            url = None
            deadline = time.monotonic() + 120
            while url is None and time.monotonic() < deadline:
                line = proc.stdout.readline()
                if not line:
                    raise RuntimeError(f"evakit serve exited ({proc.wait()})")
                if "http://" in line:
                    url = line.split("http://", 1)[1].split()[0].rstrip("/")
            if url is None:
                raise RuntimeError("evakit serve printed no URL within 120 s")
            yield "http://" + url, exp
        finally:
            proc.terminate()
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
