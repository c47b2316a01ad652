"""A copy of the paper's study config in a folder of its own, for tests that edit it
(``tests/`` is on ``sys.path``: the root conftest's folder)."""

from __future__ import annotations

import shutil
from pathlib import Path


def copy_eva_config(eva_config_path: Path, folder: Path, name: str, *,
                    replace: tuple[str, str] | None = None, model: bool = True) -> Path:
    """``eva2019.yaml`` as ``folder/name`` with its layouts (``scenarios/``) and, with
    ``model``, its fitted response model beside it; ``replace`` (old, new) edits its first
    occurrence in the text. Returns the config's path."""
    folder.mkdir(parents=True, exist_ok=True)
    text = eva_config_path.read_text()
    if replace is not None:
        assert replace[0] in text, replace[0]
        text = text.replace(*replace, 1)
    config = folder / name
    config.write_text(text)
    shutil.copytree(eva_config_path.parent / "scenarios", folder / "scenarios")
    if model:
        shutil.copy(eva_config_path.parent / "eva2019.response-model.yaml", folder)
    return config
