"""Whole streams decoded at once (rollwing_ros.bag.flat_cdr) agree with rclpy."""

from __future__ import annotations

import numpy as np
from rclpy.serialization import deserialize_message, serialize_message
from rollwing_msgs.msg import R30AChannel, SafetyStatus, WingState

from rollwing_ros.bag.flat_cdr import decode_flat, message_fields
from rollwing_ros.interfaces.definitions import full_definition
from rollwing_ros.ros.plumbing.cdr_batch import R30ACdr


def test_wing_states_decode_as_rclpy_does() -> None:
    msgs = []
    for i in range(5):
        w = WingState()
        w.header.stamp.sec, w.header.stamp.nanosec = 100 + i, 7 * i
        w.header.frame_id = "wing"
        w.roll_rate, w.twist, w.eta_le = 0.5 * i, -1e-3 * i, 0.1
        w.spring_locked, w.regime = bool(i % 2), i % 3
        msgs.append(bytes(serialize_message(w)))
    cols = decode_flat(
        msgs,
        full_definition("rollwing_msgs/msg/WingState"),
        lambda d: deserialize_message(d, WingState),
    )
    assert cols is not None and cols.frame_id == "wing"
    assert cols.stamp_ns.tolist() == [(100 + i) * 10**9 + 7 * i for i in range(5)]
    np.testing.assert_array_equal(cols.fields["roll_rate"], 0.5 * np.arange(5))
    assert cols.fields["spring_locked"].tolist() == [0, 1, 0, 1, 0]
    assert cols.fields["regime"].tolist() == [0, 1, 2, 0, 1]


def test_r30a_batches_decode_back() -> None:
    cdr = R30ACdr("r30a")
    n = 50
    t = 1.7e9 + 1e-3 * np.arange(n)
    rate = np.sin(np.arange(n))
    blob = cdr.serialize(t, rate, rate, np.arange(n), rate, rate, np.arange(n) % 3)
    datas = [blob[i * cdr.size : (i + 1) * cdr.size] for i in range(n)]
    cols = decode_flat(
        datas,
        full_definition("rollwing_msgs/msg/R30AChannel"),
        lambda d: deserialize_message(d, R30AChannel),
    )
    assert cols is not None
    np.testing.assert_array_equal(cols.fields["roll_rate"], rate)
    assert cols.fields["adc_code"].tolist() == list(range(n))


def test_what_is_not_flat_is_left_to_the_library() -> None:
    assert message_fields(full_definition("rollwing_msgs/msg/SafetyStatus")) is None  # strings
    m = SafetyStatus()
    assert (
        decode_flat(
            [bytes(serialize_message(m))], full_definition("rollwing_msgs/msg/SafetyStatus")
        )
        is None
    )
    # a frame_id that changes from one message to the next
    a, b = WingState(), WingState()
    a.header.frame_id, b.header.frame_id = "wing", "gniw"
    datas = [bytes(serialize_message(a)), bytes(serialize_message(b))]
    assert decode_flat(datas, full_definition("rollwing_msgs/msg/WingState")) is None
    # a decoder that disagrees
    wrong = lambda d: deserialize_message(d, WingState).__class__(roll_rate=1.0)  # noqa: E731
    assert decode_flat(datas[:1], full_definition("rollwing_msgs/msg/WingState"), wrong) is None
