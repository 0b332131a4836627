"""QoS profiles as rosbag2 records them (``offered_qos_profiles``), and what they say together.

The recorder writes the profiles its publishers offered; a reader of the bag (the replayer)
restores from them. Both come down to two questions, answered here once: were all of a topic's
publishers reliable, and were they all transient local (latched)?
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import yaml

INFINITE = {"sec": 9223372036, "nsec": 854775807}


def profile_dict(
    reliability: str, durability: str, depth: int = 0, history: str = "unknown"
) -> dict[str, Any]:
    """One offered QoS profile as rosbag2 (metadata version 9) writes it."""
    return {
        "history": history,
        "depth": depth,
        "reliability": reliability,
        "durability": durability,
        "deadline": dict(INFINITE),
        "lifespan": dict(INFINITE),
        "liveliness": "automatic",
        "liveliness_lease_duration": dict(INFINITE),
        "avoid_ros_namespace_conventions": False,
    }


@dataclass(frozen=True)
class Offered:
    """What a topic's publishers offered together."""

    reliable: bool
    latched: bool


def offered(profiles: list[dict[str, Any]]) -> Offered:
    """Reliable (latched) if every profile is; rosbag2 writes policies as names or enum values."""
    return Offered(
        reliable=bool(profiles)
        and all(str(q.get("reliability")) in ("reliable", "1") for q in profiles),
        latched=bool(profiles)
        and all(str(q.get("durability")) in ("transient_local", "1") for q in profiles),
    )


def parse_profiles(text: str) -> list[dict[str, Any]]:
    """The profiles of a channel's ``offered_qos_profiles`` metadata ([] if absent or unreadable)."""
    try:
        profiles = yaml.safe_load(text or "") or []
    except yaml.YAMLError:
        return []
    return [q for q in profiles if isinstance(q, dict)] if isinstance(profiles, list) else []
