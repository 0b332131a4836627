"""A bag replayed into a namespace (``rollwing-replay BAG --namespace NS``): the mapping of the
recorded names, a bad namespace refused, and two replays side by side on one DDS domain."""

from __future__ import annotations

from pathlib import Path

import pytest

from rollwing_ros.ros.nodes.replayer import namespace_problem, namespaced

REF = Path(__file__).resolve().parents[3] / "bags" / "reference" / "ref_r0_flexible"


def test_namespaced_puts_every_recorded_topic_under_the_namespace() -> None:
    for ns in ("rig_a", "/rig_a"):
        assert namespaced("/r30a", ns) == "/rig_a/r30a"
        assert namespaced("/tunnel/state", ns) == "/rig_a/tunnel/state"
        assert namespaced("/r30a/block", ns) == "/rig_a/r30a/block"
        assert namespaced("/rig/description", ns) == "/rig_a/rig/description"
    assert namespaced("/tunnel/state", "/lab/rig_b") == "/lab/rig_b/tunnel/state"
    for root in ("", "/"):  # the recorded names, as they are
        assert namespaced("/r30a/block", root) == "/r30a/block"
        assert namespace_problem(root) is None


@pytest.mark.parametrize(
    "bad", ["rig a", "/rig_a/", "1rig", "/a//b", "~/rig", "{node}", "rig-a", "a\nb"]
)
def test_a_bad_namespace_is_one_line_and_exit_2_before_anything(
    bad: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """Refused before the bag is opened or ROS started (so nothing is published): one line."""
    from rollwing_ros.replay import main

    assert namespace_problem(bad) is not None
    assert main([str(REF), "--namespace", bad]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("replay: --namespace ")
    assert "not a ROS namespace" in err and "Traceback" not in err


@pytest.mark.ros
def test_two_replays_into_namespaces_beside_each_other_on_one_domain(tmp_path: Path) -> None:
    """rig_a plays the whole reference bag under /rig_a (every recorded topic, a recorded /clock
    as /rig_a/clock, the latched ones with their QoS) with --clock on the global /clock; rig_b,
    at the same time on the same domain, a selection by recorded names under /rig_b with the
    blocks expanded to /rig_b/r30a. Nothing is published on a recorded name (but the --clock
    /clock), nor under /rig_b outside the selection. Both loop until this side has seen all
    that (a volatile topic's first messages can go out before this side has discovered their
    writer), then stop on SIGINT, exit 0."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    from rollwing_ros.bag.salvage import scan_bag
    from rollwing_ros.interfaces.types import message_class
    from rollwing_ros.ros.nodes.replayer import restored_qos
    from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
    from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec

    recorded: dict[str, tuple[object, QoSProfile]] = {}  # topic: (message class, its QoS)
    for sc in scan_bag(REF):
        for ch in sc.channels.values():
            cls = message_class(sc.schemas[ch.schema_id].name)
            recorded[ch.topic] = (cls, restored_qos(ch.metadata))
    assert {"/r30a", "/r30a/block", "/rig/description", "/clock"} <= set(recorded)
    selection = ("/tunnel/state", "/rig/description", "/r30a")
    expected = {f"/rig_a{t}" for t in recorded} | {f"/rig_b{t}" for t in selection}

    def replay(name: str, *args: str) -> NodeProcess:
        # each waits for a subscriber on each of its topics (below: every one it publishes)
        arguments = (str(REF), "--loop", "--wait-for-subscribers", "10", *args)
        return NodeProcess(
            NodeSpec("rollwing_ros.replay", arguments=arguments),
            domain_id=domain,
            log_path=str(tmp_path / f"{name}.log"),
        ).start()

    domain = fresh_domain_id()
    with Graph(domain) as g:

        def collect(topic: str, name: str) -> list[object]:
            """What comes on ``name``, with the type and QoS of the recorded ``topic``."""
            cls, qos = recorded[topic]
            return g.collect(cls, name, qos)

        a = {t: collect(t, f"/rig_a{t}") for t in recorded}
        b = {t: collect(t, f"/rig_b{t}") for t in selection}
        outside = [collect(t, f"/rig_b{t}") for t in ("/wing/state", "/r30a/block")]
        root = {t: collect(t, t) for t in recorded if t != "/clock"}
        clock = g.collect(Clock, "/clock", QoSProfile(depth=1000))
        # received: the topics that go on through the bag, and the latched ones
        wanted = {
            f"/rig_a{t}": a[t] for t in ("/tunnel/state", "/rig/description", "/safety/status")
        }
        wanted |= {f"/rig_b{t}": b[t] for t in selection} | {"/clock": clock}
        procs = [
            replay("rig_a", "--namespace", "rig_a", "--clock", "--rate", "10"),
            replay(
                "rig_b", "--namespace", "/rig_b", "--topics", *selection, "--expand-blocks",
                "--duration", "1.5", "--rate", "2",
            ),
        ]  # fmt: skip

        def published(ns: str) -> set[str]:
            """The topics under ``ns`` with a publisher (ours are all subscriptions)."""
            topics = g.node.get_topic_names_and_types()
            return {n for n, _ in topics if n.startswith(ns + "/") and g.node.count_publishers(n)}

        def seen() -> bool:
            """Every publisher of the two replays seen from here, the --clock one's node with
            its namespace, and something on each topic wanted."""
            clocks = g.node.get_publishers_info_by_topic("/clock")
            return (
                all(wanted.values())
                and published("/rig_a") | published("/rig_b") >= expected
                and g.node.count_publishers("/rig_b/r30a") == 2  # recorded and expanded
                and [c.node_namespace for c in clocks] == ["/rig_a"]
            )

        try:
            done = g.spin_until(seen, 20.0)
            names = published("/rig_a") | published("/rig_b")
            info = {t: g.node.get_publishers_info_by_topic(t) for t in recorded}
            latched = g.node.get_publishers_info_by_topic("/rig_a/rig/description")
            for p in procs:
                p.interrupt()
            g.spin_until(lambda: not any(p.alive() for p in procs), 5.0)
        finally:
            codes = [p.stop(interrupted=True) for p in procs]
    logs = [p.log() for p in procs]
    assert done, ([t for t, m in wanted.items() if not m], expected - names, logs)
    assert codes == [0, 0], logs
    assert len(b["/r30a"]) > 47  # the recorded /r30a's 47 and the expanded blocks' samples
    # every recorded topic under /rig_a; rig_b's selection under /rig_b, /r30a/block as /r30a
    assert {n for n in names if n.startswith(("/rig_a/", "/rig_b/"))} == expected
    # nothing on the recorded names: no publisher but the --clock one, no message
    assert {t: len(i) for t, i in info.items() if i} == {"/clock": 1}
    assert all(m == [] for m in root.values()) and outside == [[], []]
    # the latched topic with its recorded QoS
    assert latched[0].qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert latched[0].qos_profile.reliability == ReliabilityPolicy.RELIABLE
