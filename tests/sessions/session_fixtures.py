"""Helpers of the browser-session tests (imported by name: tests/sessions is on sys.path)."""

from __future__ import annotations

from pathlib import Path


def gait_experiment(directory: Path) -> Path:
    """Add the live tests' small gait library and gea.csv (tests/web/conftest.py)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "web_fixtures", Path(__file__).resolve().parents[1] / "web" / "conftest.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.make_experiment(directory)


def identification_clips(exp: Path, agents: list[str]) -> None:
    """Short real H.264 clips for ``agents`` listed in stimuli.csv as ``evakit render
    identification`` lists them (a plain moving bar: rendering agents takes ~30 s, and the
    session only streams the file stimuli.csv names)."""
    import numpy as np

    from evakit.render.trials import write_stimuli_csv
    from evakit.render.video import sha256_of, write_mp4

    out = exp / "stimuli"
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for k, agent in enumerate(agents):
        frames = []
        for i in range(8):
            f = np.full((48, 64, 3), 40 * k, np.uint8)
            f[:, 8 * i:8 * i + 8] = 255
            frames.append(f)
        path = out / f"identification__{agent}.mp4"
        write_mp4(frames, path, fps=8)
        rows.append({"stimulus": f"identification__{agent}", "scenario": "crossing",
                     "condition": "identification", "participant": "", "file": path.name,
                     "sha256": sha256_of(path), "frames": 8, "fps": 8.0, "width": 64,
                     "height": 48, "seed": 0})
    write_stimuli_csv(rows, out / "stimuli.csv")
