"""Study config: schema (pydantic, frozen), YAML loading with file/field/line errors."""

from trustscout.study.config.loader import ConfigError, Issue, load_file, parse_text
from trustscout.study.config.schema import StudyConfig

__all__ = ["ConfigError", "Issue", "StudyConfig", "load_file", "parse_text"]
