"""``evakit serve`` finds the viewer's three.js (``$EVAKIT_THREE_DIR``, else the checkout's
``node_modules/three``) or refuses at start, before binding a port, saying what is missing and
how to install it."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from evakit._cli.root import cli
from evakit.errors import ServeError
from evakit.web import three_js
from evakit.web.app import ServerSettings, create_app
from evakit.web.three_js import ENV_VAR, REQUIRED_FILES, THREE_VERSION, find_three

REPO = Path(__file__).resolve().parents[2]
CHECKOUT_THREE = REPO / "node_modules" / "three"
needs_npm = pytest.mark.skipif(not (CHECKOUT_THREE / "build" / "three.module.js").is_file(),
                               reason="three.js not installed in node_modules (npm ci)")


def _copy_of_three(tmp_path: Path, version: str = THREE_VERSION, drop: str | None = None) -> Path:
    """The files the viewer loads, copied from the checkout's install (optionally one left
    out, or another version written into package.json)."""
    folder = tmp_path / "node_modules" / "three"
    for name in REQUIRED_FILES:
        if name != drop:
            (folder / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(CHECKOUT_THREE / name, folder / name)
    if drop != "package.json":
        data = json.loads((folder / "package.json").read_text())
        data["version"] = version
        (folder / "package.json").write_text(json.dumps(data))
    return folder


def test_the_pinned_version_is_package_lock_s():
    lock = json.loads((REPO / "package-lock.json").read_text())
    assert lock["packages"]["node_modules/three"]["version"] == THREE_VERSION


@needs_npm
def test_the_checkout_s_npm_install_is_found(monkeypatch):
    monkeypatch.delenv(ENV_VAR, raising=False)
    assert find_three() == CHECKOUT_THREE


@needs_npm
def test_the_variable_wins(monkeypatch, tmp_path):
    folder = _copy_of_three(tmp_path)
    monkeypatch.setenv(ENV_VAR, str(folder))
    assert find_three() == folder


def test_an_installed_wheel_without_the_variable_says_how_to_install(monkeypatch):
    monkeypatch.delenv(ENV_VAR, raising=False)
    monkeypatch.setattr(three_js, "checkout_root", lambda: None)  # as from site-packages
    with pytest.raises(ServeError) as err:
        find_three()
    message = err.value.message
    assert f"needs three.js {THREE_VERSION}" in message
    assert f"${ENV_VAR} is not set" in message and "installed package" in message
    assert f"npm install --prefix DIR three@{THREE_VERSION}" in message
    assert f"export {ENV_VAR}=DIR/node_modules/three" in message
    assert "scripts/setup.sh" not in message.split(";")[0]  # not the checkout's advice first
    assert err.value.exit_code == 2


@needs_npm
@pytest.mark.parametrize("drop", ["build/three.module.js", "examples/jsm/webxr/VRButton.js",
                                  "package.json"])
def test_a_variable_at_an_incomplete_install_names_the_missing_file(monkeypatch, tmp_path, drop):
    folder = _copy_of_three(tmp_path, drop=drop)
    monkeypatch.setenv(ENV_VAR, str(folder))
    with pytest.raises(ServeError, match=rf"\${ENV_VAR}={folder} lacks {drop} \(expected"):
        find_three()


@needs_npm
def test_another_version_is_refused(monkeypatch, tmp_path):
    monkeypatch.setenv(ENV_VAR, str(_copy_of_three(tmp_path, version="0.150.0")))
    with pytest.raises(ServeError, match=rf"holds 0.150.0; install three.js {THREE_VERSION}"):
        find_three()


def test_a_checkout_without_npm_ci_says_run_npm_ci(monkeypatch, tmp_path):
    monkeypatch.delenv(ENV_VAR, raising=False)
    monkeypatch.setattr(three_js, "checkout_root", lambda: tmp_path)
    with pytest.raises(ServeError) as err:
        find_three()
    assert f"the checkout's {tmp_path / 'node_modules' / 'three'} lacks package.json, " \
           "build/three.module.js" in err.value.message
    assert "run `npm ci` there" in err.value.message


def test_create_app_refuses_before_anything_else(monkeypatch, tmp_path, study):
    # even with no gait library: three.js is checked first
    monkeypatch.setenv(ENV_VAR, str(tmp_path / "nothing"))
    with pytest.raises(ServeError, match="needs three.js"):
        create_app(ServerSettings(study=study, experiment_dir=tmp_path))


def test_serve_refuses_at_start_without_binding(monkeypatch, tmp_path, exp):
    bound = []
    monkeypatch.setattr("evakit.web.serve.bind", lambda *a: bound.append(a))
    monkeypatch.setenv(ENV_VAR, str(tmp_path / "no-three"))
    result = CliRunner().invoke(cli, ["serve", "eva2019", "-e", str(exp), "--port", "0"])
    assert result.exit_code == 2, result.output
    assert f"${ENV_VAR}={tmp_path / 'no-three'} lacks package.json" in result.output
    assert "Traceback" not in result.output
    assert bound == []  # refused before any port was bound
