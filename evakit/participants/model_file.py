"""Fitted response-model files: read one into an ``OrdinalModel``.

A study config points at its fitted model with ``simulation.responses.model_file`` (a path
relative to the config's folder: ``configs/eva2019.yaml`` names
``eva2019.response-model.yaml``), and :meth:`OrdinalModel.from_study` then uses it; the file's
schema is :class:`evakit.config.response_model.FittedResponseModel`. The writer is
:mod:`evakit.power.model_file` (a fit's result belongs to power/).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from evakit.errors import ConfigError


def model_file_path(study) -> Path | None:
    """The study's fitted model file (resolved against the config's folder), or None."""
    name = study.simulation.responses.model_file
    if name is None:
        return None
    path = Path(name)
    if not path.is_absolute() and study.source is not None:
        path = Path(study.source).parent / path
    return path


def load_fitted_model(path, study):
    """Read a fitted model file and check it against ``study``.

    Returns
    -------
    (OrdinalModel, FittedResponseModel)
        The model (``missing_rate`` from the study's config) and the file's contents
        (provenance, per-cell fit records).

    Raises
    ------
    ConfigError
        The file is missing or invalid (file, line, key path), or names other scenarios,
        items or conditions than the study, or has cut-points that do not fit an item's
        scale.
    """
    from evakit.config.load import load_response_model_file

    path = Path(path)
    if not path.is_file() and path == model_file_path(study):
        where = study.source if study.source is not None else f"study {study.name}"
        raise ConfigError(
            f"{where}: simulation.responses.model_file: no such file: {path} (expected a "
            "fitted response-model YAML, relative to the config: copy it beside the config, "
            "e.g. configs/eva2019.response-model.yaml, or remove model_file)"
        )
    fitted = load_response_model_file(path)
    return model_from_file(fitted, study), fitted


def model_from_file(fitted, study):
    """The :class:`OrdinalModel` of a loaded :class:`FittedResponseModel` for ``study``.

    The file must cover every scenario, item and condition of the study; cells it has beyond
    them are left out (a study of one scenario of eva2019 can use the eva2019 fit).
    """
    from evakit.participants.responses import OrdinalModel

    where = str(fitted.source) if fitted.source is not None else "response model"
    S, I, C = study.scenario_ids, study.item_ids, study.condition_ids

    def same_keys(key: str, found, expected) -> None:
        # a study may use a subset of the fitted cells (e.g. one scenario of eva2019)
        missing = [k for k in expected if k not in found]
        if missing:
            raise ConfigError(f"{where}: {key}: missing {', '.join(missing)}; the study "
                              f"{study.name} needs {', '.join(expected)} (the file has "
                              f"{', '.join(map(str, found))})")

    same_keys("item_effects", fitted.item_effects, I)
    same_keys("scenario_effects", fitted.scenario_effects, S)
    same_keys("cutpoints", fitted.cutpoints, I)
    same_keys("cell_effects", fitted.cell_effects, S)
    cell = np.zeros((len(S), len(I), len(C)))
    for s, scen in enumerate(S):
        same_keys(f"cell_effects.{scen}", fitted.cell_effects[scen], I)
        for i, item in enumerate(I):
            row = fitted.cell_effects[scen][item]
            same_keys(f"cell_effects.{scen}.{item}", row, C)
            cell[s, i] = [row[c] for c in C]
    points = [study.item_scale(i).points for i in I]
    cuts = np.full((len(I), max(points) - 1), np.inf)
    for i, item in enumerate(I):
        given = fitted.cutpoints[item]
        if len(given) != points[i] - 1:
            raise ConfigError(f"{where}: cutpoints.{item}: {len(given)} cut-point(s); the "
                              f"item's {points[i]}-point scale needs {points[i] - 1}")
        cuts[i, : len(given)] = given
    mins = np.array([study.item_scale(i).min for i in I], dtype=np.int64)
    return OrdinalModel(
        scenarios=S, items=I, conditions=C,
        participant_sd=float(fitted.participant_sd), noise_sd=float(fitted.noise_sd),
        item_effects=np.array([fitted.item_effects[i] for i in I], dtype=float),
        scenario_effects=np.array([fitted.scenario_effects[s] for s in S], dtype=float),
        condition_effects=np.zeros((len(I), len(C))),
        scenario_condition_scale=np.ones(len(S)),
        cutpoints=cuts, scale_min=mins,
        missing_rate=float(study.simulation.responses.missing_rate),
        cell_effects=cell,
    )
