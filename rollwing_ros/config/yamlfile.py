"""Reading the project's YAML files (rig configurations, ramp profiles) with errors that name the file,
and typed values: a boolean is a boolean, a number a finite number (see "typed values" below)."""

from __future__ import annotations

import math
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


# ------------------------------------------------------------------ typed values
# A YAML file is typed: ``spring_locked: "false"`` is a string, and bool("false") is True, so a
# flag read with bool() would run the rigid case; float(".nan") and int(".inf") are no checks
# either. These readers take a value of the type the key needs, and say the key otherwise
# (``where``: the key's section, e.g. "structure.", as the message names it).


def boolean(
    raw: dict[str, Any], key: str, default: bool, error: type[Exception], where: str = ""
) -> bool:
    """``raw[key]`` (``default`` if absent) as YAML's true or false, nothing else."""
    v = raw.get(key, default)
    if not isinstance(v, bool):
        raise error(f"{where}{key} must be true or false (got {v!r})")
    return v


def number(
    raw: dict[str, Any],
    key: str,
    default: float,
    error: type[Exception],
    lo: float = -math.inf,
    hi: float = math.inf,
    positive: bool = False,
    where: str = "",
) -> float:
    """``raw[key]`` (``default`` if absent) as a finite number in ``lo..hi`` (above 0 if
    ``positive``); a string, a boolean, NaN or an infinity is refused."""
    v = raw.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise error(f"{where}{key} must be a number (got {v!r})")
    x = float(v)
    if not math.isfinite(x):
        raise error(f"{where}{key} must be finite (got {v!r})")
    if positive and not x > 0.0:
        raise error(f"{where}{key} must be positive (got {v!r})")
    if not lo <= x <= hi:
        raise error(f"{where}{key} = {v!r} is outside {lo:g}..{hi:g}")
    return x


def integer(
    raw: dict[str, Any],
    key: str,
    default: int,
    error: type[Exception],
    lo: int | None = None,
    hi: int | None = None,
    where: str = "",
) -> int:
    """``raw[key]`` (``default`` if absent) as a whole number in ``lo..hi`` (a float such as
    ``2.0`` is taken; ``2.5``, ``.inf``, a string or a boolean is refused)."""
    v = raw.get(key, default)
    if isinstance(v, float) and v.is_integer():
        v = int(v)
    if isinstance(v, bool) or not isinstance(v, int):
        raise error(f"{where}{key} must be a whole number (got {v!r})")
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        shown = f"{'' if lo is None else lo}..{'' if hi is None else hi}"
        raise error(f"{where}{key} = {v} is outside {shown}")
    return v


def mapping(
    raw: dict[str, Any], key: str, error: type[Exception], where: str = ""
) -> dict[str, Any]:
    """``raw[key]`` as a mapping (``{}`` if absent or empty)."""
    v = raw.get(key)
    if v is None:
        return {}
    if not isinstance(v, dict):
        raise error(f"{where}{key} must be a mapping (got {v!r})")
    return v
