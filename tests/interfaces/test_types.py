"""Message classes by ROS type name."""

from __future__ import annotations

import pytest

from rollwing_ros.interfaces.types import message_class


def test_message_class_by_type_name() -> None:
    from rollwing_msgs.msg import R30AChannel

    assert message_class("rollwing_msgs/msg/R30AChannel") is R30AChannel


@pytest.mark.parametrize("name", ["R30AChannel", "nopkg/msg/X", "rollwing_msgs/msg/Nope"])
def test_unknown_type_names_are_errors(name: str) -> None:
    with pytest.raises((ValueError, ImportError, AttributeError)):
        message_class(name)
