"""Offered QoS profiles as rosbag2 records them, and what they say together."""

from __future__ import annotations

import yaml

from rollwing_ros.interfaces.qos import Offered, offered, parse_profiles, profile_dict


def test_reliable_and_latched_only_when_every_publisher_is() -> None:
    rel_latched = profile_dict("reliable", "transient_local")
    best_effort = profile_dict("best_effort", "volatile")
    assert offered([rel_latched, rel_latched]) == Offered(reliable=True, latched=True)
    assert offered([rel_latched, best_effort]) == Offered(reliable=False, latched=False)
    assert offered([]) == Offered(reliable=False, latched=False)


def test_enum_values_count_as_names() -> None:
    # rosbag2 versions before metadata 9 wrote the policies as their enum values
    assert offered([{"reliability": 1, "durability": 1}]) == Offered(True, True)


def test_profiles_from_channel_metadata() -> None:
    text = yaml.safe_dump([profile_dict("reliable", "volatile")])
    assert parse_profiles(text)[0]["reliability"] == "reliable"
    assert parse_profiles("") == [] and parse_profiles("[unclosed") == []
    assert parse_profiles("just a string") == []
