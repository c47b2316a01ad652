"""Static files: the viewer's own scripts and three.js from ``node_modules`` (never a CDN)."""

from __future__ import annotations

from pathlib import Path

from starlette.routing import Mount
from starlette.staticfiles import StaticFiles

STATIC_DIR = Path(__file__).resolve().parents[1] / "static"


def routes(three: Path) -> list:
    """``/static`` (viewer) and ``/vendor/three`` (three.js build and addons)."""
    return [
        Mount("/static", StaticFiles(directory=STATIC_DIR), name="static"),
        Mount("/vendor/three", StaticFiles(directory=three), name="three"),
    ]
