"""Reading the project's YAML files (rig configurations, ramp profiles) with errors that name the file."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml


def resolve(path: str | Path, directory: Path) -> Path:
    """A bare name (no suffix, no directory) stands for ``directory/<name>.yaml``."""
    p = Path(path)
    if p.suffix == "" and p.parent == Path("."):
        return directory / f"{p.name}.yaml"
    return p


def read_mapping(path: Path, error: type[Exception]) -> dict[str, Any]:
    """The top-level mapping of a YAML file; ``error`` (with the file's name) if there is none."""
    try:
        raw = yaml.safe_load(path.read_text())
    except OSError as err:
        raise error(f"{path}: cannot read: {err.strerror}") from err
    except yaml.YAMLError as err:
        raise error(f"{path}: not valid YAML: {err}") from err
    if not isinstance(raw, dict):
        raise error(f"{path}: expected a mapping at the top level")
    return raw
