"""Full message definitions for MCAP schemas, as rosbag2 writes them."""

from __future__ import annotations

import array
from typing import Any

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


#: The live shadow's messages (rollwing_msgs, published on /shadow/*).
SHADOW_TYPES = [
    "rollwing_msgs/msg/ShadowState",
    "rollwing_msgs/msg/ShadowVerdict",
    "rollwing_msgs/msg/ShadowEstimate",
    "rollwing_msgs/msg/ShadowMargins",
]


def _shadow_message(type_name: str) -> object:
    from rollwing_ros.interfaces.types import message_class

    msg = message_class(type_name)()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 250_000_000
    msg.header.frame_id = "shadow"
    values = {
        "samples": 250,
        "measured_roll_rate": -2.0,
        "predicted_roll_rate": -1.5,
        "cusum_low": 7.5,
        "level": 1,
        "cause": "friction",
        "message": "stuck 1.4 m/s above the twin",
        "names": ["torsional_stiffness", "friction.breakaway_moment"],
        "values": [3.5, 0.012],
        "points": 12,
        "reversal_margin": 6.5,
        "divergence_margin": -0.5,
    }
    for name, value in values.items():
        if hasattr(msg, name):
            setattr(msg, name, value)
    return msg


@pytest.mark.parametrize("type_name", SHADOW_TYPES, ids=lambda t: t.rsplit("/", 1)[1])
def test_the_shadow_types_have_full_definitions_that_parse(type_name: str) -> None:
    """What the recorder and the bridge write as the ros2msg schema of a /shadow/* topic: the
    message and each dependency once. mcap_ros2 decodes from it what rclpy serialises; rosbags
    encodes from it what rclpy decodes back to the same message."""
    import numpy as np
    from mcap.records import Schema
    from mcap_ros2.decoder import DecoderFactory
    from rclpy.serialization import deserialize_message, serialize_message
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    from rollwing_ros.interfaces.definitions import SEPARATOR, msg_text

    text = full_definition(type_name)
    assert text.startswith(msg_text(type_name).rstrip("\n"))
    heads = [line for line in text.splitlines() if line.startswith("MSG: ")]
    assert heads == ["MSG: std_msgs/Header", "MSG: builtin_interfaces/Time"]
    assert text.count(SEPARATOR) == 2

    msg: Any = _shadow_message(type_name)
    fields = list(type(msg).get_fields_and_field_types())[1:]  # after the header
    schema = Schema(id=1, name=type_name, encoding="ros2msg", data=text.encode())
    decoder = DecoderFactory().decoder_for("cdr", schema)
    assert decoder is not None
    decoded = decoder(bytes(serialize_message(msg)))
    assert decoded.header.stamp.sec == 12 and decoded.header.frame_id == "shadow"
    for name in fields:
        assert list(np.atleast_1d(getattr(decoded, name))) == list(
            np.atleast_1d(getattr(msg, name))
        ), name

    # (not rosbags decoding rclpy's bytes: rclpy's serialize_message leaves a few bytes past the
    # end of a message with sequences, more than rosbags accepts; a DDS sample has none)
    store = get_typestore(Stores.EMPTY)
    first, *rest = text.split(SEPARATOR + "\n")
    types = dict(get_types_from_msg(first, type_name))
    for part in rest:
        head, _, body = part.partition("\n")
        types.update(get_types_from_msg(body, head.removeprefix("MSG: ").replace("/", "/msg/")))
    store.register(types)
    Time = store.types["builtin_interfaces/msg/Time"]
    Header = store.types["std_msgs/msg/Header"]
    values = {
        name: np.array(v) if isinstance(v, array.array) else v
        for name in fields
        for v in [getattr(msg, name)]
    }
    ours = store.types[type_name](
        header=Header(stamp=Time(sec=12, nanosec=250_000_000), frame_id="shadow"), **values
    )
    assert deserialize_message(bytes(store.serialize_cdr(ours, type_name)), type(msg)) == msg
