"""Full ``ros2msg`` message definitions (with every dependency) for MCAP schemas, as rosbag2 writes.

The .msg texts come from the installed interface packages: <prefix>/share/<pkg>/msg/<Type>.msg.
"""

from __future__ import annotations

import re
import sys
from functools import cache
from pathlib import Path

SEPARATOR = "=" * 80
#: The ROS 2 primitive field types.
PRIMITIVES = {
    "bool",
    "byte",
    "char",
    "float32",
    "float64",
    "int8",
    "uint8",
    "int16",
    "uint16",
    "int32",
    "uint32",
    "int64",
    "uint64",
    "string",
    "wstring",
}
_FIELD = re.compile(r"^\s*([A-Za-z0-9_/]+)(\[[^\]]*\])?(<=\d+)?\s+[A-Za-z0-9_]+")


class DefinitionError(LookupError):
    """A message definition that cannot be found."""


def share_dirs() -> list[Path]:
    """Where interface packages install their share/ directories (the venv, then AMENT_PREFIX_PATH)."""
    import os

    dirs = [Path(sys.prefix) / "share"]
    for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        if p:
            dirs.append(Path(p) / "share")
    return dirs


@cache
def msg_text(type_name: str) -> str:
    """The .msg text of ``pkg/msg/Type`` (or ``pkg/Type``)."""
    pkg, _, name = _split(type_name)
    for d in share_dirs():
        f = d / pkg / "msg" / f"{name}.msg"
        if f.exists():
            return f.read_text()
    raise DefinitionError(f"no definition of {type_name} under {', '.join(map(str, share_dirs()))}")


def _split(type_name: str) -> tuple[str, str, str]:
    parts = type_name.split("/")
    if len(parts) == 3:
        return parts[0], parts[1], parts[2]
    if len(parts) == 2:
        return parts[0], "msg", parts[1]
    raise DefinitionError(f"not a ROS type name: {type_name}")


def field_types(pkg: str, text: str) -> list[str]:
    """The non-primitive field types of a definition's text (a .msg, or one part of a .srv), as
    pkg/Type, ``pkg`` the package its bare type names belong to."""
    out = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line or "=" in line.split()[1 if len(line.split()) > 1 else 0]:
            continue
        m = _FIELD.match(line)
        if not m:
            continue
        t = m.group(1)
        if t in PRIMITIVES:
            continue
        if t == "Header":
            t = "std_msgs/Header"
        elif "/" not in t:
            t = f"{pkg}/{t}"
        out.append(t)
    return out


def dependencies(type_name: str) -> list[str]:
    """The non-primitive field types of a message, as pkg/Type."""
    return field_types(_split(type_name)[0], msg_text(type_name))


def definition_of(pkg: str, text: str) -> str:
    """``text`` (of package ``pkg``) followed by each message it uses (depth first, once),
    rosbag2 style: a message's full definition, or a service request's or response's."""
    seen: list[str] = []

    def walk(deps: list[str]) -> None:
        for dep in deps:
            key = "/".join(_split(dep)[::2])
            if key not in seen:
                seen.append(key)
                walk(dependencies(dep))

    walk(field_types(pkg, text))
    parts = [text.rstrip("\n")]
    for dep in seen:
        parts.append(f"{SEPARATOR}\nMSG: {dep}\n{msg_text(dep).rstrip(chr(10))}")
    return "\n".join(parts) + "\n"


def full_definition(type_name: str) -> str:
    """The message's text followed by each dependency (depth first, once), rosbag2 style."""
    return definition_of(_split(type_name)[0], msg_text(type_name))


def layout(text: str) -> list[str]:
    """The declarations of a full definition (every section), without comments and spacing: two
    definitions with the same layout serialise alike, whatever their comments say."""
    out = []
    for line in text.splitlines():
        body = line.split("#", 1)[0].strip()
        if body.startswith("MSG:") or (body and set(body) != {"="}):
            out.append(" ".join(body.split()))
    return out
