"""Built-in study configs: one resolver, the same files in the checkout's configs/ and the
package data, and paths given by users kept as they are."""

from __future__ import annotations

from pathlib import Path

import pytest

from evakit.config import load_study
from evakit.config.builtin import (
    builtin_config,
    builtin_configs_dir,
    builtin_study_names,
    find_study_config,
)
from evakit.errors import ConfigError

REPO = Path(__file__).resolve().parents[2]


def test_builtin_config_is_package_data():
    path = builtin_config("eva2019")
    assert path == builtin_configs_dir() / "eva2019.yaml"
    assert path.parent.parent.name == "evakit" and path.is_file()
    assert "eva2019" in builtin_study_names()
    for scenario in ("crossing", "garden", "parking", "scifi"):
        assert (path.parent / "scenarios" / f"{scenario}.yaml").is_file()


def test_top_level_configs_is_the_same_folder():
    # configs/ is a symlink to evakit/configs: the README's paths and the package data agree
    link = REPO / "configs"
    assert link.is_symlink() and link.resolve() == builtin_configs_dir().resolve()
    assert (link / "eva2019.yaml").samefile(builtin_config())


def test_name_and_path_load_the_same_study():
    by_name = load_study("eva2019")
    by_path = load_study(REPO / "configs" / "eva2019.yaml")
    assert by_name == by_path
    assert by_name.scenario_ids == ("crossing", "garden", "parking", "scifi")


def test_an_existing_file_wins_over_a_builtin_name(tmp_path, monkeypatch):
    own = tmp_path / "eva2019"
    own.write_text(builtin_config().read_text())
    monkeypatch.chdir(tmp_path)
    assert find_study_config("eva2019") == Path("eva2019")
    assert find_study_config("elsewhere/eva2019") == Path("elsewhere/eva2019")
    assert find_study_config("eva2019.yaml") == Path("eva2019.yaml")  # a file name, not a name


def test_unknown_names_say_what_is_built_in(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError, match=r"eva2020: no such file .*built-in study: eva2019"):
        load_study("eva2020")
    with pytest.raises(ConfigError, match=r"eva2020: no built-in study of that name .*eva2019"):
        builtin_config("eva2020")
    with pytest.raises(ConfigError, match="no built-in study"):
        builtin_config("../configs/eva2019")
