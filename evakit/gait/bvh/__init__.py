"""BVH import and export on the canonical 16-joint skeleton.

The package is split by job:

- :mod:`~evakit.gait.bvh.parse`: :func:`parse_bvh` (HIERARCHY and MOTION, errors naming file
  and line) and :func:`forward_kinematics`;
- :mod:`~evakit.gait.bvh.presets` and :mod:`~evakit.gait.bvh.rigs`: the built-in skeleton
  presets, user mapping files (:func:`load_mapping`) and preset detection
  (:func:`detect_preset`);
- :mod:`~evakit.gait.bvh.retarget`: :func:`read_bvh`, which maps a file onto the canonical
  skeleton in metres, Y up, facing +Z;
- :mod:`~evakit.gait.bvh.export`: :func:`write_bvh` and the ``gaits.csv`` sidecar;
- :mod:`~evakit.gait.bvh.ingest`: :func:`import_bvh`, files -> library gaits with their
  walk-cycle values.

Every public name is re-exported here, so ``from evakit.gait.bvh import read_bvh`` works.
"""

from evakit.gait.bvh.export import (
    EMOTION_WORDS,
    EXPORT_META,
    EXPORT_META_COLUMNS,
    emotion_from_filename,
    export_gaits,
    read_export_meta,
    write_bvh,
    write_export_meta,
)
from evakit.gait.bvh.ingest import (
    ImportResult,
    Refusal,
    import_bvh,
    import_bvh_files,
    measure_walk,
)
from evakit.gait.bvh.parse import (
    POSITION_CHANNELS,
    ROTATION_CHANNELS,
    BvhFile,
    BvhJoint,
    forward_kinematics,
    parse_bvh,
)
from evakit.gait.bvh.retarget import (
    HEADING_WINDOW_S,
    HEIGHT_FRACTION,
    TYPICAL_HEIGHT_M,
    detect_units,
    detect_up_axis,
    facing_heading,
    read_bvh,
)
from evakit.gait.bvh.rigs import (
    UNITS,
    SkeletonMapping,
    detect_preset,
    get_preset,
    load_mapping,
    preset_names,
    resolve_skeleton,
)

__all__ = [
    "EMOTION_WORDS",
    "EXPORT_META",
    "EXPORT_META_COLUMNS",
    "HEADING_WINDOW_S",
    "HEIGHT_FRACTION",
    "POSITION_CHANNELS",
    "ROTATION_CHANNELS",
    "TYPICAL_HEIGHT_M",
    "UNITS",
    "BvhFile",
    "BvhJoint",
    "ImportResult",
    "Refusal",
    "SkeletonMapping",
    "detect_preset",
    "detect_units",
    "detect_up_axis",
    "emotion_from_filename",
    "export_gaits",
    "facing_heading",
    "forward_kinematics",
    "get_preset",
    "import_bvh",
    "import_bvh_files",
    "load_mapping",
    "measure_walk",
    "parse_bvh",
    "preset_names",
    "read_bvh",
    "read_export_meta",
    "resolve_skeleton",
    "write_bvh",
    "write_export_meta",
]
