"""Full message definitions for MCAP schemas, as rosbag2 writes them."""

from __future__ import annotations

import pytest

from rollwing_ros.interfaces.definitions import DefinitionError, dependencies, full_definition


def test_full_definition_carries_every_dependency_once() -> None:
    text = full_definition("rollwing_msgs/msg/SweepResult")
    assert text.count("MSG: std_msgs/Header") == 1
    assert "MSG: rollwing_msgs/SweepPoint" in text and "MSG: builtin_interfaces/Time" in text
    with pytest.raises(DefinitionError):
        full_definition("rollwing_msgs/msg/Nope")


def test_dependencies_are_the_non_primitive_fields() -> None:
    assert dependencies("rollwing_msgs/msg/TunnelState") == ["std_msgs/Header"]
