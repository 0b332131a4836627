"""serve_ready (ros/plumbing/serve.py) on a real rclpy executor and DDS graph."""

from __future__ import annotations

import time

import pytest
from std_msgs.msg import String

from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.qos import RELIABLE
from rollwing_ros.ros.plumbing.serve import serve_ready

pytestmark = pytest.mark.ros


def test_serves_what_is_ready_and_stops_at_the_first_empty_look() -> None:
    with Graph(fresh_domain_id()) as g:
        got: list[str] = []
        g.node.create_subscription(String, "words", lambda m: got.append(m.data), RELIABLE)
        pub = g.node.create_publisher(String, "words", RELIABLE)
        assert g.spin_until(lambda: pub.get_subscription_count() > 0, 30.0)
        assert serve_ready(g.executor, 5) == 0  # nothing there: one look
        for word in ("one", "two", "three"):
            pub.publish(String(data=word))
        deadline = time.monotonic() + 30.0
        while len(got) < 3 and time.monotonic() < deadline:
            time.sleep(0.05)
            got_now = serve_ready(g.executor, 2)
            assert got_now <= 2  # never more than asked
        assert got == ["one", "two", "three"]
        assert serve_ready(g.executor, 5) == 0


def test_a_callbacks_exception_is_raised() -> None:
    with Graph(fresh_domain_id()) as g:

        def boom() -> None:
            raise RuntimeError("from the timer")

        g.node.create_timer(0.01, boom)
        time.sleep(0.05)
        with pytest.raises(RuntimeError, match="from the timer"):
            deadline = time.monotonic() + 10.0
            while time.monotonic() < deadline:
                serve_ready(g.executor, 1)
                time.sleep(0.01)
