"""OpenGL platform selection and the message when none works."""

from __future__ import annotations

import pytest

from evakit.errors import RenderError
from evakit.render import backend


def forget_platform(monkeypatch) -> None:
    """No user choice, nothing chosen yet in this process; both come back afterwards.

    ``select_platform`` writes ``os.environ`` itself, and monkeypatch restores only what it
    changed: a bare ``delenv`` of an unset variable records nothing, and the ``osmesa`` that
    :func:`test_falls_back_to_osmesa` chose stayed for the rest of the session (every later
    render then ran on OSMesa, several times slower than EGL). Setting it first records its
    old value (or its absence) for the undo.
    """
    monkeypatch.setenv("PYOPENGL_PLATFORM", "")
    monkeypatch.delenv("PYOPENGL_PLATFORM")
    monkeypatch.setattr(backend, "_chosen", None)


@pytest.fixture()
def fresh(monkeypatch):
    """:func:`forget_platform` for one test."""
    forget_platform(monkeypatch)


def test_no_backend_names_debian_packages(fresh, monkeypatch):
    calls = []

    def failing(platform, **kw):
        calls.append(platform)
        return False, f"{platform} says no"

    monkeypatch.setattr(backend, "probe_platform", failing)
    with pytest.raises(RenderError) as err:
        backend.select_platform()
    msg = str(err.value)
    assert calls == ["egl", "osmesa"]
    for pkg in ("libegl1", "libegl-mesa0", "libgl1", "libosmesa6"):
        assert pkg in msg
    assert "egl says no" in msg and "osmesa says no" in msg
    assert "PYOPENGL_PLATFORM" in msg


def test_falls_back_to_osmesa(fresh, monkeypatch):
    import os

    monkeypatch.setattr(backend, "probe_platform",
                        lambda p, **kw: (p == "osmesa", "" if p == "osmesa" else "no EGL"))
    assert backend.select_platform() == "osmesa"
    assert os.environ["PYOPENGL_PLATFORM"] == "osmesa"


def test_user_choice_is_honoured_without_probing(fresh, monkeypatch):
    monkeypatch.setenv("PYOPENGL_PLATFORM", "osmesa")

    def boom(*a, **k):
        raise AssertionError("must not probe when the user chose a platform")

    monkeypatch.setattr(backend, "probe_platform", boom)
    assert backend.select_platform() == "osmesa"


def test_probe_of_unknown_platform_fails_in_a_subprocess():
    ok, why = backend.probe_platform("no-such-platform", timeout_s=60)
    assert not ok
    assert why


def test_a_real_platform_works_here():
    # The machines this runs on have Mesa EGL and/or OSMesa (see docs/rendering.md).
    pr = backend.import_pyrender()
    assert backend.current_platform() in ("egl", "osmesa")
    assert hasattr(pr, "OffscreenRenderer")


def test_a_fallback_chosen_in_a_test_does_not_outlive_it(monkeypatch):
    """The undo of ``fresh``: the platform before the test comes back after it."""
    import os

    monkeypatch.setattr(backend, "_chosen", None)
    before = os.environ.get("PYOPENGL_PLATFORM")
    inner = pytest.MonkeyPatch()
    try:
        forget_platform(inner)
        inner.setattr(backend, "probe_platform", lambda p, **kw: (p == "osmesa", "no EGL"))
        assert backend.select_platform() == "osmesa"
    finally:
        inner.undo()
    assert os.environ.get("PYOPENGL_PLATFORM") == before
    assert backend._chosen is None
