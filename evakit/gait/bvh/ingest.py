"""Importing BVH files into a gait library (:func:`import_bvh`)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from evakit.errors import GaitError
from evakit.gait.bvh.export import emotion_from_filename, read_export_meta
from evakit.gait.bvh.retarget import read_bvh
from evakit.gait.bvh.rigs import SkeletonMapping, resolve_skeleton
from evakit.gait.library import Gait


def import_bvh(
    paths: Iterable[str | Path],
    *,
    skeleton: str | Path | SkeletonMapping | None = None,
    gender: str | None = None,
    emotion: str | None = None,
    subject: str | None = None,
) -> list[Gait]:
    """Read BVH files as library gaits, with their walk-cycle values in ``meta``.

    Parameters
    ----------
    paths : iterable of str or Path
        BVH files.
    skeleton : str, Path, SkeletonMapping or None, default None
        As in :func:`read_bvh` (None = detect per file).
    gender : str or None, default None
        Recorded in every gait's ``gender``; None = the gait's row of :data:`EXPORT_META`
        beside the file (written by ``evakit gait export``), else ``"unknown"``.
    emotion : str or None, default None
        Intended emotion of every gait; None = the gait's row of :data:`EXPORT_META`, else
        read from each file name (:func:`emotion_from_filename`), ``""`` when it names none.
    subject : str or None, default None
        Subject id for every gait; None = the gait's row of :data:`EXPORT_META`, else the
        file stem.

    Returns
    -------
    list of Gait
        ``meta`` has the library index fields: ``source, subject, gender, intended_emotion,
        speed_mps`` (eq. 5 over all complete strides), ``cycle_s`` and ``stride_m`` (eq. 2 over
        the central walk cycle), plus the cycle's frames and :func:`read_bvh`'s fields.

    Raises
    ------
    GaitError
        A file cannot be read, or holds no complete stride.
    """
    from evakit.gait.cycle import cycle_summary

    mapping = resolve_skeleton(skeleton)
    gaits = []
    sidecars: dict[Path, dict[str, dict[str, str]]] = {}
    for path in paths:
        gait = read_bvh(path, skeleton=mapping)
        try:
            summary = cycle_summary(gait.positions, gait.fps)
        except GaitError as exc:
            raise GaitError(f"{path}: {exc.message}", bad_input=True) from exc
        folder = Path(path).parent
        if folder not in sidecars:
            sidecars[folder] = read_export_meta(folder)
        known = sidecars[folder].get(gait.gait_id, {})
        meta = dict(gait.meta)
        meta.update(
            subject=subject if subject is not None else (known.get("subject") or gait.gait_id),
            gender=gender or known.get("gender") or "unknown",
            intended_emotion=emotion if emotion is not None else (
                known.get("intended_emotion") if "intended_emotion" in known
                else emotion_from_filename(str(path)) or ""
            ),
            **summary,
        )
        gaits.append(Gait(gait.gait_id, gait.positions, gait.fps, meta))
    return gaits
