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


def test_layout_ignores_comments_and_sees_fields() -> None:
    from rollwing_ros.interfaces.definitions import full_definition, layout

    text = full_definition("rollwing_msgs/msg/SweepStatus")
    recommented = "\n".join(
        line.split("#")[0] + ("  # another comment" if line.strip() else "")
        for line in text.splitlines()
    )
    assert layout(recommented) == layout(text)
    assert layout(text.replace("string reason", "")) != layout(text)
    assert "MSG: std_msgs/Header" in layout(text)
