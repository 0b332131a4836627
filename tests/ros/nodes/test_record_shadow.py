"""The live shadow's topics recorded by the recorder over a real DDS graph: each with the full
ros2msg schema of its type, the QoS its publisher offered (the latched verdict and estimate are
kept although published before the recorder started), and messages that rosbags, mcap_ros2 and
the project's reader all decode."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
import yaml

from rollwing_ros.bag.reader import read_bag
from rollwing_ros.interfaces.definitions import full_definition
from rollwing_ros.interfaces.qos import Offered, offered, parse_profiles
from rollwing_ros.ros.jobs.experiment import recorder
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess
from rollwing_ros.ros.plumbing.recorded import recorded_count

pytestmark = pytest.mark.ros

#: topic -> (type, reliability and durability offered), as the live shadow publishes them
SHADOW = {
    "/shadow/state": ("rollwing_msgs/msg/ShadowState", "best_effort", "volatile"),
    "/shadow/verdict": ("rollwing_msgs/msg/ShadowVerdict", "reliable", "transient_local"),
    "/shadow/estimate": ("rollwing_msgs/msg/ShadowEstimate", "reliable", "transient_local"),
    "/shadow/margins": ("rollwing_msgs/msg/ShadowMargins", "reliable", "volatile"),
}
BLOCKS = 20
SECONDS = 5


def _stamped(msg: Any, t: float) -> Any:
    msg.header.stamp.sec = int(t)
    msg.header.stamp.nanosec = round((t - int(t)) * 1e9)
    return msg


def test_the_shadow_topics_are_recorded_with_their_schemas_and_qos(tmp_path: Path) -> None:
    from diagnostic_msgs.msg import DiagnosticArray
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rclpy.qos import QoSProfile
    from rollwing_msgs.msg import ShadowEstimate, ShadowMargins, ShadowState, ShadowVerdict
    from rosbags.highlevel import AnyReader

    from rollwing_ros.ros.plumbing.qos import LATCHED, RELIABLE, SENSOR

    domain = fresh_domain_id()
    bag = tmp_path / "shadow"
    rec = NodeProcess(recorder(bag), domain_id=domain, log_path=str(tmp_path / "rec.log"))
    with Graph(domain) as g:
        pubs = {
            "/shadow/state": g.node.create_publisher(ShadowState, "/shadow/state", SENSOR),
            "/shadow/verdict": g.node.create_publisher(ShadowVerdict, "/shadow/verdict", LATCHED),
            "/shadow/estimate": g.node.create_publisher(
                ShadowEstimate, "/shadow/estimate", LATCHED
            ),
            "/shadow/margins": g.node.create_publisher(ShadowMargins, "/shadow/margins", RELIABLE),
        }
        # latched, before the recorder is there
        pubs["/shadow/verdict"].publish(
            _stamped(
                ShadowVerdict(
                    level=ShadowVerdict.WARN,
                    cause="friction",
                    message="stuck 1.4 m/s above the twin",
                    alarm_time=4.75,
                    false_alarm_rate_per_hour=0.01,
                ),
                4.75,
            )
        )
        pubs["/shadow/estimate"].publish(
            _stamped(
                ShadowEstimate(
                    names=["torsional_stiffness", "friction.breakaway_moment"],
                    values=[3.5, 0.012],
                    ci95_low=[3.1, 0.010],
                    ci95_high=[3.9, 0.015],
                    points=12,
                    events=4,
                    fit_seconds=0.35,
                ),
                4.0,
            )
        )
        diag = g.collect(DiagnosticArray, "/diagnostics", QoSProfile(depth=100))

        def counts() -> dict[str, int]:
            out: dict[str, int] = {}
            for m in diag:
                for topic in SHADOW:
                    n = recorded_count(m, topic)
                    if n is not None:
                        out[topic] = max(out.get(topic, 0), n)
            return out

        try:
            rec.start()
            assert g.spin_until(
                lambda: all(p.get_subscription_count() > 0 for p in pubs.values()), 30.0
            ), rec.log()
            for k in range(BLOCKS):
                t = 0.25 * (k + 1)
                pubs["/shadow/state"].publish(
                    _stamped(
                        ShadowState(
                            samples=250,
                            airspeed=10.0 + 0.1 * k,
                            measured_roll_rate=-0.1 * k,
                            predicted_roll_rate=-0.1 * k + 0.01,
                            residual=-0.01,
                            normalised_residual=-0.5,
                            scale=0.02,
                            cusum_high=0.0,
                            cusum_low=0.1 * k,
                            threshold=8.0,
                        ),
                        t,
                    )
                )
                if k % 4 == 3:
                    pubs["/shadow/margins"].publish(
                        _stamped(
                            ShadowMargins(
                                airspeed=10.0 + 0.1 * k,
                                reversal_speed=21.5,
                                divergence_speed=math.nan,
                                reversal_margin=11.5 - 0.1 * k,
                                divergence_margin=math.nan,
                                stop_margin=0.0,
                            ),
                            t,
                        )
                    )
                g.spin_for(0.01)
            want = {
                "/shadow/state": 1,
                "/shadow/verdict": 1,
                "/shadow/estimate": 1,
                "/shadow/margins": SECONDS,
            }
            assert g.spin_until(
                lambda: all(counts().get(t, 0) >= n for t, n in want.items()), 30.0
            ), (counts(), rec.log())
        finally:
            rec.stop()

    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    recorded = {t["topic_metadata"]["name"]: t for t in meta["topics_with_message_count"]}
    for topic, (type_name, reliability, durability) in SHADOW.items():
        tm = recorded[topic]["topic_metadata"]
        assert tm["type"] == type_name
        (profile,) = tm["offered_qos_profiles"]
        assert (profile["reliability"], profile["durability"]) == (reliability, durability), topic
    assert meta["custom_data"]["rollwing.lost/shadow/margins"] == "0"
    counted = {t: recorded[t]["message_count"] for t in SHADOW}
    assert counted["/shadow/verdict"] == counted["/shadow/estimate"] == 1
    assert counted["/shadow/margins"] == SECONDS
    # best effort: what arrived, in order (on one host, all of it as a rule)
    assert 1 <= counted["/shadow/state"] <= BLOCKS

    with open(bag / "shadow_0.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None
        for ch in summary.channels.values():
            if ch.topic in SHADOW:
                schema = summary.schemas[ch.schema_id]
                assert (schema.name, schema.encoding) == (SHADOW[ch.topic][0], "ros2msg")
                assert schema.data.decode() == full_definition(schema.name)
                # what a replayer restores the topic's QoS from
                assert offered(parse_profiles(ch.metadata["offered_qos_profiles"])) == Offered(
                    reliable=SHADOW[ch.topic][1] == "reliable",
                    latched=SHADOW[ch.topic][2] == "transient_local",
                )
        by_mcap = {
            ch.topic: m
            for _, ch, _, m in reader.iter_decoded_messages(topics=list(SHADOW))
            if ch.topic != "/shadow/state"
        }
    assert by_mcap["/shadow/verdict"].cause == "friction"
    assert list(by_mcap["/shadow/estimate"].names)[1] == "friction.breakaway_moment"
    assert math.isnan(by_mcap["/shadow/margins"].divergence_speed)

    # rosbags takes the samples as DDS delivered them (no trailing bytes, unlike serialize_message)
    with AnyReader([bag]) as r:
        conns = [c for c in r.connections if c.topic in SHADOW]
        by_rosbags: dict[str, list[Any]] = {}
        for conn, _, raw in r.messages(connections=conns):
            by_rosbags.setdefault(conn.topic, []).append(r.deserialize(raw, conn.msgtype))
    (estimate,) = by_rosbags["/shadow/estimate"]
    assert list(estimate.values) == [3.5, 0.012] and estimate.header.stamp.sec == 4
    (verdict,) = by_rosbags["/shadow/verdict"]
    assert verdict.level == ShadowVerdict.WARN
    states = by_rosbags["/shadow/state"]
    stamps = [s.header.stamp.sec + s.header.stamp.nanosec * 1e-9 for s in states]
    assert stamps == sorted(stamps) and len(states) == counted["/shadow/state"]
    assert [m.reversal_margin for m in by_rosbags["/shadow/margins"]] == pytest.approx(
        [11.5 - 0.1 * k for k in range(3, BLOCKS, 4)]
    )

    data = read_bag(bag, list(SHADOW))
    assert not data.problems
    assert [m.level for _, m in data.topic("/shadow/verdict")] == [ShadowVerdict.WARN]
    print(
        f"\nrecorded on domain {domain}: "
        + ", ".join(f"{t} {n}" for t, n in counted.items())
        + f" (of {BLOCKS} best-effort states)"
    )
