"""Python message classes by ROS type name."""

from __future__ import annotations

import importlib
from typing import Any


def message_class(type_name: str) -> Any:
    """The Python class of ``pkg/msg/Type``.

    Raises:
        ValueError: not a ``pkg/kind/Type`` name.
        ImportError, AttributeError: the interface package or type is not installed.
    """
    parts = type_name.split("/")
    if len(parts) != 3:
        raise ValueError(f"not a ROS type name of the form pkg/msg/Type: {type_name!r}")
    pkg, kind, name = parts
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)
