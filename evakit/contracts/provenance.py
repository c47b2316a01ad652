"""The provenance sidecar: ``<file>.provenance.json`` beside a data file says where it came from.

Simulators write one beside every file they produce (ratings, answers, a gait library's
``index.csv``); ingests store it in the database and reports mark their results as simulated
when any input says ``"simulated": true``. This module is the one writer and the one reader.

The sidecar is a JSON object: ``simulated`` (bool, required), ``generator`` (the program that
wrote the file), ``seed`` (int or null), ``model`` (the simulator's parameters) and any further
keys the writer adds, written with sorted keys and two-space indent (UTF-8).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from evakit.errors import EvakitError

SIDECAR_SUFFIX = ".provenance.json"
"""Appended to a data file's whole name: ``ratings.csv`` -> ``ratings.csv.provenance.json``."""


class ProvenanceError(EvakitError):
    """A provenance sidecar exists but is not what :func:`read_provenance` expects."""

    bad_input_default = True


@dataclass(frozen=True)
class Provenance:
    """Where a data file came from, as its sidecar says.

    Attributes
    ----------
    simulated : bool
        True when a simulator wrote the file (reports then say so on their first line).
    generator : str
        The program that wrote it (empty when unknown).
    seed : int or None
        The simulator's seed, if recorded.
    path : Path or None
        The sidecar read, or None when there is none.
    data : dict
        The whole JSON object (empty when there is no sidecar).
    """

    simulated: bool = False
    generator: str = ""
    seed: int | None = None
    path: Path | None = None
    data: dict[str, Any] = field(default_factory=dict)


def sidecar_path(path: str | Path) -> Path:
    """``<path>.provenance.json``: the sidecar of the data file ``path``."""
    path = Path(path)
    return path.with_name(path.name + SIDECAR_SUFFIX)


def write_provenance(
    path: str | Path,
    *,
    generator: str,
    seed: int | None,
    model: Mapping[str, Any] | None = None,
    simulated: bool = True,
    **extra: Any,
) -> Path:
    """Write the sidecar of the data file ``path``.

    Parameters
    ----------
    path : str or Path
        The data file (not the sidecar).
    generator : str
        The program that wrote the file (e.g. ``"evakit simulate responses"``).
    seed : int or None
        The seed it used.
    model : mapping, optional
        The simulator's parameters (JSON-able values).
    simulated : bool, default True
        Whether the file holds simulated data.
    **extra
        Further JSON-able keys (``study``, ``config``, ``layout``, ...).

    Returns
    -------
    Path
        The sidecar written.
    """
    payload: dict[str, Any] = {"simulated": bool(simulated), "generator": generator, "seed": seed}
    if model is not None:
        payload["model"] = dict(model)
    payload.update(extra)
    side = sidecar_path(path)
    side.write_text(json.dumps(payload, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    return side


def is_evakit_sidecar(side: str | Path) -> bool:
    """Whether the file ``side`` is a sidecar evakit wrote: a JSON object whose ``generator``
    names an evakit program (every :func:`write_provenance` call does). A sidecar a user wrote
    by hand, or any other file of that name, is not (:func:`evakit.contracts.overwrite.
    refuse_to_replace_foreign` then keeps it without ``--force``)."""
    try:
        data = json.loads(Path(side).read_text(encoding="utf-8"))
    except (OSError, ValueError):  # a folder, unreadable, not UTF-8, not JSON
        return False
    generator = data.get("generator") if isinstance(data, dict) else None
    return isinstance(generator, str) and generator.startswith("evakit")


def read_provenance(path: str | Path) -> Provenance:
    """Read the sidecar of the data file ``path``.

    Parameters
    ----------
    path : str or Path
        The data file (not the sidecar).

    Returns
    -------
    Provenance
        ``Provenance()`` (not simulated) when there is no sidecar.

    Raises
    ------
    ProvenanceError
        (bad input) The sidecar exists but cannot be read, is not valid JSON, or is not an
        object with a boolean ``simulated``.
    """
    side = sidecar_path(path)
    if not side.is_file():
        return Provenance()
    try:
        data = json.loads(side.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ProvenanceError(
            f"{side}: not valid JSON ({exc}); expected an object like "
            '{"simulated": true, "generator": "...", "seed": 1}'
        ) from exc
    if not isinstance(data, dict) or not isinstance(data.get("simulated"), bool):
        found = data.get("simulated") if isinstance(data, dict) else type(data).__name__
        raise ProvenanceError(f"{side}: key 'simulated': expected true or false, found {found!r}")
    seed = data.get("seed")
    return Provenance(
        simulated=data["simulated"],
        generator=str(data.get("generator") or ""),
        seed=seed if isinstance(seed, int) and not isinstance(seed, bool) else None,
        path=side,
        data=data,
    )
