"""Choose the headless OpenGL platform before pyrender is imported.

PyOpenGL binds to a platform (``PYOPENGL_PLATFORM``: ``egl``, ``osmesa``, ...) the first time it
is imported, and a failed context creation can leave the process unable to try another one. So
each candidate is probed in a short-lived subprocess (import pyrender, create an offscreen
renderer, render one frame); the first that works is written to ``os.environ`` before
pyrender is imported here. A platform the user set in ``PYOPENGL_PLATFORM`` is honoured as is
(not probed, never replaced). Worker processes started afterwards inherit the choice.
"""

from __future__ import annotations

import os
import subprocess
import sys
from types import ModuleType

from evakit.errors import RenderError

CANDIDATES: tuple[str, ...] = ("egl", "osmesa")
"""Headless platforms tried, in order: EGL (GPU where there is one, Mesa llvmpipe otherwise),
then OSMesa (Mesa's CPU rasteriser)."""

DEBIAN_PACKAGES: tuple[str, ...] = ("libegl1", "libegl-mesa0", "libgl1", "libosmesa6")
"""Debian/Ubuntu packages that provide EGL and OSMesa."""

_PROBE_CODE = """
import os, sys
os.environ["PYOPENGL_PLATFORM"] = sys.argv[1]
import pyrender
scene = pyrender.Scene(bg_color=[0.0, 0.0, 0.0, 1.0])
scene.add(pyrender.PerspectiveCamera(yfov=1.0))
r = pyrender.OffscreenRenderer(8, 8)
color, _ = r.render(scene)
r.delete()
assert color.shape == (8, 8, 3)
"""

_chosen: str | None = None


def probe_platform(platform: str, *, timeout_s: float = 60.0) -> tuple[bool, str]:
    """Try one OpenGL platform in a subprocess.

    Parameters
    ----------
    platform : str
        A ``PYOPENGL_PLATFORM`` value, e.g. ``"egl"`` or ``"osmesa"``.
    timeout_s : float, default 60
        Seconds before the probe counts as failed.

    Returns
    -------
    (bool, str)
        Whether an offscreen frame could be rendered, and the last line of the error if not.
    """
    try:
        proc = subprocess.run(
            [sys.executable, "-c", _PROBE_CODE, platform],
            capture_output=True,
            text=True,
            timeout=timeout_s,
            env={**os.environ, "PYOPENGL_PLATFORM": platform},
        )
    except subprocess.TimeoutExpired:
        return False, f"timed out after {timeout_s:g} s"
    if proc.returncode == 0:
        return True, ""
    lines = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
    return False, lines[-1] if lines else f"exit code {proc.returncode}"


def no_backend_message(failures: dict[str, str]) -> str:
    """The message shown when no headless OpenGL platform works."""
    tried = "; ".join(f"{p}: {why}" for p, why in failures.items())
    return (
        "no headless OpenGL backend works on this machine (tried " + tried + "). "
        "Install Mesa's EGL and OSMesa libraries, on Debian/Ubuntu: "
        f"`sudo apt-get install {' '.join(DEBIAN_PACKAGES)}`, "
        "or set PYOPENGL_PLATFORM to a platform that works here (egl, osmesa)."
    )


def select_platform(candidates: tuple[str, ...] = CANDIDATES) -> str:
    """Pick the OpenGL platform and write it to ``os.environ["PYOPENGL_PLATFORM"]``.

    Parameters
    ----------
    candidates : tuple of str, default ``("egl", "osmesa")``
        Platforms to probe in order when the user has not set ``PYOPENGL_PLATFORM``.

    Returns
    -------
    str
        The platform in use.

    Raises
    ------
    RenderError
        No candidate works; the message names the Debian packages to install.
    """
    global _chosen
    user = os.environ.get("PYOPENGL_PLATFORM", "").strip()
    if user:
        _chosen = user
        return user
    if _chosen is not None:
        os.environ["PYOPENGL_PLATFORM"] = _chosen
        return _chosen
    failures: dict[str, str] = {}
    for platform in candidates:
        ok, why = probe_platform(platform)
        if ok:
            os.environ["PYOPENGL_PLATFORM"] = platform
            _chosen = platform
            return platform
        failures[platform] = why
    raise RenderError(no_backend_message(failures))


def import_pyrender() -> ModuleType:
    """Select the platform (once per process) and import pyrender.

    Returns
    -------
    module
        The ``pyrender`` module (from the ``pyrender2`` distribution).

    Raises
    ------
    RenderError
        No headless platform works, or pyrender fails to import on the chosen one.
    """
    if "pyrender" in sys.modules:
        return sys.modules["pyrender"]
    platform = select_platform()
    try:
        import pyrender
    except Exception as exc:  # ImportError, OpenGL.error.*: a broken platform
        raise RenderError(
            f"pyrender could not be imported with PYOPENGL_PLATFORM={platform}: {exc}. "
            + no_backend_message({platform: str(exc)})
        ) from exc
    return pyrender


def current_platform() -> str | None:
    """The platform chosen in this process (None before :func:`select_platform`)."""
    return _chosen or os.environ.get("PYOPENGL_PLATFORM") or None
