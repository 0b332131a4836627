"""The twin's fixed-layout serialiser (ros/plumbing/cdr_fixed.py) against rclpy and rosbags."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rollwing_msgs.msg import R30ABlock, TunnelState, WingState

from rollwing_ros.interfaces.rig_states import TUNNEL_FIELDS, WING_FIELDS
from rollwing_ros.ros.plumbing.cdr_fixed import FixedCdr

SPEC = Path(__file__).resolve().parents[3] / "msgs_spec" / "rollwing_msgs" / "msg"


def _values(fields: tuple[str, ...], types: dict[str, str], rng: np.random.Generator) -> list:
    out: list = []
    for name in fields:
        t = types[name]
        out.append(
            bool(rng.integers(2))
            if t == "boolean"
            else int(rng.integers(0, 3))
            if t == "uint8"
            else float(rng.normal(0.0, 1e3))
        )
    return out


def _message(msg_type, frame: str, sec: int, nanosec: int, fields, values):
    m = msg_type()
    m.header.frame_id = frame
    m.header.stamp.sec, m.header.stamp.nanosec = sec, nanosec
    for name, v in zip(fields, values, strict=True):
        setattr(m, name, v)
    return m


def _reads_the_same(data: bytes, i: int, msg_type, want) -> bool:
    """Whether byte ``i`` of ``data`` can change without changing the message (padding)."""
    probe = bytearray(data)
    probe[i] = 0x5A
    try:
        return bool(deserialize_message(bytes(probe), msg_type) == want)
    except Exception:  # (the string's terminator: rclpy refuses the bytes)
        return False


@pytest.mark.parametrize(("msg_type", "frame"), [(TunnelState, "tunnel"), (WingState, "wing")])
def test_bytes_are_rclpys_message(msg_type, frame: str) -> None:
    """Same length as rclpy's serialisation, the same bytes wherever rclpy writes a value (its
    padding is uninitialised; ours is zero), and rclpy reads back the message field for field."""
    cdr = FixedCdr(msg_type, frame)
    types = msg_type.get_fields_and_field_types()
    rng = np.random.default_rng(1)
    for sec, nanosec in ((0, 0), (1, 999_999_999), (2**31 - 1, 123_456_789)):
        values = _values(cdr.fields, types, rng)
        ours = cdr.encode(sec, nanosec, *values)
        want = _message(msg_type, frame, sec, nanosec, cdr.fields, values)
        theirs = serialize_message(want)
        assert len(ours) == len(theirs) == cdr.size
        assert deserialize_message(ours, msg_type) == want
        # every byte that is not padding is rclpy's: set each padding byte and see nothing move
        for i, byte in enumerate(ours):
            if byte == 0 and _reads_the_same(ours, i, msg_type, want):
                continue  # padding
            assert theirs[i] == byte, f"byte {i}"


def test_an_independent_reader_decodes_the_bytes() -> None:
    """rosbags, from the message definition alone, reads what the twin publishes."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(
        get_types_from_msg((SPEC / "WingState.msg").read_text(), "rollwing_msgs/msg/WingState")
    )
    cdr = FixedCdr(WingState, "wing")
    values = [0.1 * (k + 1) for k in range(10)] + [True, 2]
    msg = store.deserialize_cdr(cdr.encode(7, 8, *values), "rollwing_msgs/msg/WingState")
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id) == (7, 8, "wing")
    assert [getattr(msg, f) for f in cdr.fields] == values


def test_the_twin_knows_the_built_interfaces_fields() -> None:
    """publish_state writes TUNNEL_FIELDS and WING_FIELDS in order: they are the messages'."""
    assert FixedCdr(TunnelState, "t").fields == TUNNEL_FIELDS
    assert FixedCdr(WingState, "w").fields == WING_FIELDS


def test_a_message_that_is_not_of_fixed_layout_is_refused() -> None:
    with pytest.raises(ValueError, match="not a std_msgs/Header followed by fixed-size primitives"):
        FixedCdr(R30ABlock, "r30a")
