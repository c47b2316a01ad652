"""Study configs: typed schema and YAML loading."""

from evakit.config.load import load_layout, load_study
from evakit.config.schema import Study

__all__ = ["Study", "load_study", "load_layout"]
