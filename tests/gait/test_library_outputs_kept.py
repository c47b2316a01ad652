"""``evakit gait synth`` and ``evakit gait import`` write ``index.csv`` and ``<gait_id>.npz``
into a folder (``-o``, default ``./gaits``) that may hold a user's own files of those names:
those are never replaced without ``--force``; evakit's own library files are."""

from __future__ import annotations

import hashlib

import pytest
from click.testing import CliRunner

from evakit.cli import cli
from evakit.gait.bvh import export_gaits
from evakit.gait.synth import synthesize_library

MINE = b"gait_id;notes\r\nw1;my own index\r\n"


@pytest.fixture(scope="module")
def bvh_files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bvh")
    written = export_gaits(synthesize_library(2, seed=0), folder)
    return [p for p in written if p.suffix == ".bvh"]


def _synth(out, *more):
    return CliRunner().invoke(cli, ["gait", "synth", "--n", "2", "--seed", "1", "-o", str(out),
                                    *more])


def _import(files, out, *more):
    return CliRunner().invoke(cli, ["gait", "import", *map(str, files), "-o", str(out),
                                    "--allow-irregular", *more])


def _snapshot(root):
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("command", ["synth", "import"])
@pytest.mark.parametrize("name", ["index.csv", "npz"])
def test_a_user_s_file_is_refused_then_forced(tmp_path, bvh_files, command, name):
    out = tmp_path / "gaits"
    out.mkdir()
    run = (lambda *more: _synth(out, *more)) if command == "synth" else (
        lambda *more: _import(bvh_files, out, *more))
    if name == "npz":  # learn the first gait's id from a library made elsewhere
        probe = tmp_path / "probe"
        assert (_synth(probe) if command == "synth" else _import(bvh_files, probe)).exit_code == 0
        name = sorted(p.name for p in probe.glob("*.npz"))[0]
    mine = out / name
    mine.write_bytes(MINE)
    before = _snapshot(out)
    refused = run()
    assert refused.exit_code == 2, refused.output
    assert str(mine) in refused.output and "--force" in refused.output
    assert _snapshot(out) == before

    forced = run("--force")
    assert forced.exit_code == 0, forced.output
    assert mine.read_bytes() != MINE


def test_evakit_s_own_library_is_replaced_and_appended_to(tmp_path, bvh_files):
    out = tmp_path / "gaits"
    assert _synth(out).exit_code == 0
    files = {p.name: p.stat().st_ino for p in out.iterdir() if not p.name.startswith(".")
             and p.suffix in {".csv", ".npz"}}
    again = _synth(out)
    assert again.exit_code == 0, again.output
    assert all((out / n).stat().st_ino != ino for n, ino in files.items())
    # --append: the new gaits' files and the index; the library's gaits stay as they are
    lib = tmp_path / "imported"
    assert _import(bvh_files[:1], lib).exit_code == 0
    first = next(lib.glob("*.npz"))
    inode = first.stat().st_ino
    appended = _import(bvh_files[1:], lib, "--append")
    assert appended.exit_code == 0, appended.output
    assert first.stat().st_ino == inode and len(list(lib.glob("*.npz"))) == 2
