"""An archived study folder (a read-only file system) can still be read: status and report.

The database runs in WAL mode; SQLite cannot create the shared-memory file such a database
needs in a read-only folder, so a plain or ``mode=ro`` open fails there ("unable to open
database file"). Needs a tmpfs mounted read-only: skipped where the tests may not mount.
"""

from __future__ import annotations

import shutil
import subprocess

import pytest
from click.testing import CliRunner

from evakit.cli import cli
from evakit.errors import StoreError
from evakit.store.database import open_database, read_responses
from evakit.store.ingest import ingest_file


@pytest.fixture
def read_only_mount(tmp_path):
    mount = tmp_path / "archive"
    mount.mkdir()
    if shutil.which("mount") is None:
        pytest.skip("no mount command: cannot make a read-only file system")
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64m", "tmpfs", str(mount)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here (needs root): {done.stderr.strip()}")

    def seal():
        subprocess.run(["mount", "-o", "remount,ro", str(mount)], check=True)

    yield mount, seal
    subprocess.run(["umount", str(mount)], check=False)


def test_status_and_report_of_a_read_only_study(tmp_path, eva_study, eva_config_path, exp,
                                                answers, read_only_mount):
    path = tmp_path / "a.csv"
    answers.to_csv(path, index=False)
    ingest_file(path, eva_study, kind="responses", experiment_dir=exp)
    mount, seal = read_only_mount
    archived = mount / "eva2019"
    shutil.copytree(exp, archived)
    seal()
    assert len(read_responses(archived / "study.sqlite")) == 360
    status = CliRunner().invoke(cli, ["status", "-e", str(archived)])
    assert status.exit_code == 0, status.output
    assert "Traceback" not in status.output
    out = tmp_path / "report"
    report = CliRunner().invoke(cli, ["report", str(eva_config_path), "-e", str(archived),
                                      "-o", str(out)])
    assert report.exit_code == 0, report.output
    assert (out / "report.md").is_file()
    with pytest.raises(StoreError, match="read-only"):
        open_database(archived / "study.sqlite")
    refused = CliRunner().invoke(cli, ["ingest", "responses", str(path), "--config",
                                       str(eva_config_path), "-e", str(archived)])
    assert refused.exit_code != 0 and "read-only" in refused.output
    assert "Traceback" not in refused.output
