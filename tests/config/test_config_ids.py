"""Ids in a study config that evakit's own files could not carry are config errors.

Found in a walkthrough: a condition id ``../../x`` made ``simulate trial`` write outside
``trials/``; an item id ``Q1.1`` made every wide answer column of that item "ignored" (the wide
layout splits ``<scenario>.<condition>.<item>`` on dots); an id starting with ``-``/``=``/``+``/
``@`` is written to evakit's CSVs with a leading quote (spreadsheet-safe), so evakit's own
``responses.csv`` then failed to ingest against its own schedule.
"""

from __future__ import annotations

import re

import pytest
from test_config_hostile import LAYOUT
from test_config_hostile import MINIMAL as HOSTILE_MINIMAL

from evakit.config import load_study
from evakit.errors import ConfigError

# the hostile-config tests' minimal study, with emotions of its own to rename
MINIMAL = HOSTILE_MINIMAL.replace("name: mini\n", "name: mini\nemotions: [happy, sad]\n", 1)
assert "emotions:" in MINIMAL


def _load(tmp_path, text):
    (tmp_path / "room.yaml").write_text(LAYOUT)
    path = tmp_path / "study.yaml"
    path.write_text(text)
    return load_study(path)


@pytest.mark.parametrize(("old", "new", "pattern"), [
    ("{id: b, name: Second}", '{id: "../../x", name: Second}',
     r"study.yaml:10: conditions\[1\].id: the id '../../x' of conditions: expected letters"),
    ("{id: Q1, text:", '{id: "Q1.1", text:',
     r"study.yaml:12: questionnaire\[0\].id: the id 'Q1.1' .* <scenario>.<condition>.<item>"),
    ("{id: room, agents", '{id: "=room", agents',
     r"study.yaml:7: scenarios\[0\].id: the id '=room'"),
    ("{id: room, agents", '{id: "my__room", agents',
     r"study.yaml:7: scenarios\[0\].id: .* holds '__'"),
    ("emotions: [happy, sad]", "emotions: [happy, '@sad']",
     r"study.yaml:2: emotions\[1\]: the id '@sad'"),
    ("{id: b, name: Second}", '{id: "b c", name: Second}',
     r"conditions\[1\].id: the id 'b c'"),
    ('id_format: "P{:02d}"', 'id_format: "-P{:02d}"',
     r"study.yaml:5: participants.id_format: '-P\{:02d\}' makes the id '-P01', which starts "
     r"with '-'"),
    ('id_format: "P{:02d}"', 'id_format: "=P{:02d}"',
     r"participants.id_format: .* '=P01'"),
])
def test_ids_evakit_files_cannot_carry_are_errors(tmp_path, old, new, pattern):
    assert old in MINIMAL
    with pytest.raises(ConfigError) as info:
        _load(tmp_path, MINIMAL.replace(old, new, 1))
    assert re.search(pattern, str(info.value)), str(info.value)


@pytest.mark.parametrize(("old", "new"), [
    ("{id: b, name: Second}", "{id: eva-g_2, name: Second}"),
    ('id_format: "P{:02d}"', 'id_format: "{:03d}"'),
    ('id_format: "P{:02d}"', 'id_format: "-{:02d}"'),   # a plain number: written unchanged
    ('id_format: "P{:02d}"', 'id_format: "_p{:d}"'),
])
def test_plain_ids_stay_valid(tmp_path, old, new):
    study = _load(tmp_path, MINIMAL.replace(old, new, 1))
    assert study.participants.count == 12
