"""Study configs: typed schema and YAML loading."""

from evakit.config.builtin import builtin_config, find_study_config
from evakit.config.load import load_layout, load_study
from evakit.config.schema import Study

__all__ = ["Study", "builtin_config", "find_study_config", "load_study", "load_layout"]
