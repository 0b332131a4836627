"""Credit-based flow control (rollwing_ros.ros.plumbing.flow) and the R30A block stream, over a real DDS
graph: the twin in its own process, a reader in the test's, private domain, localhost discovery.

Each test measures in the twin's time (its stamps), never in wall time, so that a loaded machine
slows it without failing it.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.qos import QoSProfile, QoSReliabilityPolicy

from rollwing_ros.interfaces.r30a_block import decode
from rollwing_ros.ros.nodes.sim_node import FAST_CHUNK
from rollwing_ros.ros.plumbing.flow import CreditSender
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.inbox import take_all
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec
from rollwing_ros.ros.plumbing.qos import SENSOR_RELIABLE

pytestmark = pytest.mark.ros

PERIOD_NS = 1_000_000  # the R30A at 1 kHz
#: Sim seconds per wall second of a reader that takes one block (one chunk) per 20 ms.
HELD = FAST_CHUNK / 0.02
TWIN = {
    "own_clock": True,
    "time_scale": 0.0,
    "reliable_sensors": True,
    "safety.command_timeout": 0.0,
}


def start_twin(tmp_path: Path, domain: int, **params: object) -> NodeProcess:
    return NodeProcess(
        NodeSpec("rollwing_ros.sim_node", parameters={**TWIN, **params}),
        domain_id=domain,
        log_path=str(tmp_path / f"sim_{domain}.log"),
    ).start()


class BlockReader:
    """A lossless reader of /r30a/block in the test's graph: takes raw blocks, keeps every
    sample stamp, and (if ``credit``) reports its progress on /flow/credit."""

    def __init__(self, g: Graph, credit: bool, name: str = "test_reader", depth: int | None = None):
        from rollwing_msgs.msg import R30ABlock

        self.cls = R30ABlock
        # a node no executor spins, so that nothing but take() takes the blocks
        self.node = Node(name, context=g.context, start_parameter_services=False)
        qos = (
            SENSOR_RELIABLE
            if depth is None
            else QoSProfile(depth=depth, reliability=QoSReliabilityPolicy.RELIABLE)
        )
        self.sub = self.node.create_subscription(
            R30ABlock, "/r30a/block", lambda _m: None, qos, raw=True
        )
        self.credit = CreditSender(self.node, name) if credit else None
        self.stamps: list[np.ndarray] = []
        self.seq_gaps = 0
        self._last_seq: int | None = None

    def take(self, limit: int | None = None) -> int:
        """Take up to ``limit`` blocks; credit what was taken."""
        n = 0
        for data, info in take_all(self.sub, self.cls, True):
            seq = int(info.get("publication_sequence_number", 0))
            if self._last_seq is not None and seq != self._last_seq + 1:
                self.seq_gaps += 1
            self._last_seq = seq
            self.stamps.append(decode(data).stamps_ns())
            n += 1
            if limit is not None and n >= limit:
                break
        if self.credit is not None and self.stamps:
            self.credit.took(int(self.stamps[-1][-1]))
            self.credit.send()
        return n

    def newest_ns(self) -> int:
        return int(self.stamps[-1][-1]) if self.stamps else 0

    def all_stamps(self) -> np.ndarray:
        return np.concatenate(self.stamps) if self.stamps else np.zeros(0, dtype=np.int64)


def twin_diagnostics(g: Graph) -> list[dict[str, str]]:
    out: list[dict[str, str]] = []

    def on(msg: DiagnosticArray) -> None:
        for st in msg.status:
            if st.name.startswith("rollwing_sim"):
                out.append({kv.key: kv.value for kv in st.values})

    g.node.create_subscription(DiagnosticArray, "/diagnostics", on, 10)
    return out


def test_a_slow_lossless_reader_holds_the_twin_to_its_window_and_loses_nothing(
    tmp_path: Path,
) -> None:
    """A reader that takes one block per 20 ms of wall time and credits it: the twin never runs
    more than its flow window (plus one chunk) ahead of the reader's credit, every sample arrives
    exactly once and in order, and the twin says whom it waits for."""
    domain = fresh_domain_id()
    window = 0.5
    sim = start_twin(tmp_path, domain, flow_window=window)
    try:
        with Graph(domain) as g:
            reader = BlockReader(g, credit=True)
            diags = twin_diagnostics(g)
            assert g.spin_until(lambda: reader.take(1) > 0, 20.0), sim.log()
            t_end = time.monotonic() + 4.0
            while time.monotonic() < t_end:
                g.spin_for(0.02)
                reader.take(1)
            g.spin_for(0.6)
            # what the twin published beyond the reader's last credit: drained, not credited
            assert reader.credit is not None
            last_credit = reader.credit.newest_ns
            reader.credit = None
            while reader.take() > 0:
                g.spin_for(0.05)
            ahead = reader.newest_ns() - last_credit
            backlog = reader.newest_ns() - reader.all_stamps()[0]
    finally:
        sim.stop()
    stamps = reader.all_stamps()
    steps = np.diff(stamps)
    print(
        f"\n{len(stamps)} samples over {backlog / 1e9:.2f} s of sim time in about 4.6 s of wall "
        f"time; published beyond the last credit: {ahead / 1e9:.3f} s (window {window} s)"
    )
    assert reader.seq_gaps == 0
    assert len(stamps) > 500 and np.all(steps == PERIOD_NS), "every sample exactly once, in order"
    # one block (a chunk) per 20 ms wall: the reader holds the twin near HELD s of sim per s
    assert backlog / 1e9 < 4.6 * HELD * 1.5 + window + 1.0
    # the window, plus the chunk in hand when the credit came (FAST_CHUNK as fast as possible)
    assert window * 1e9 * 0.5 < ahead <= (window + FAST_CHUNK) * 1e9 + PERIOD_NS
    waiting = [d for d in diags if d.get("flow_waiting_for") == "test_reader"]
    assert waiting, "the twin's diagnostics name the reader it waits for"
    assert float(diags[-1]["flow_wait_s"]) > 1.0


def test_without_a_credit_the_twin_is_not_held(tmp_path: Path) -> None:
    """The same slow reader without credit: the twin runs on (sim time far beyond what one
    block per 20 ms would give), and a reliable keep-last history overwrites what the reader
    could not take: lossless delivery is what credit buys. (The reader keeps a history of
    DEPTH blocks, so that the loss comes once the twin is DEPTH chunks ahead whatever the load,
    not after the 2000 of the twin's own history: 500 s of sim time in 250 ms chunks; a loaded
    CI saw a twin that had not got that far.)"""
    depth = 100
    domain = fresh_domain_id()
    sim = start_twin(tmp_path, domain)
    try:
        with Graph(domain) as g:
            reader = BlockReader(g, credit=False, depth=depth)
            diags = twin_diagnostics(g)
            assert g.spin_until(lambda: reader.take(1) > 0, 20.0), sim.log()

            def far_ahead() -> bool:
                """The twin has published twice DEPTH blocks more than the reader took."""
                published = float(diags[-1]["sim_time"]) / FAST_CHUNK if diags else 0.0
                return published > len(reader.stamps) + 2 * depth

            t0 = time.monotonic()
            while time.monotonic() - t0 < 3.0 or not far_ahead():
                g.spin_for(0.02)
                reader.take(1)
                assert time.monotonic() - t0 < 60.0, "the twin did not get far ahead in 60 s"
            g.spin_until(lambda: len(diags) > 1, 5.0)
    finally:
        sim.stop()
    sim_time = float(diags[-1]["sim_time"])
    print(
        f"\nunheld twin: {sim_time:.1f} s of sim time; the reader took {len(reader.stamps)} blocks"
    )
    assert diags[-1]["flow_readers"] == ""
    assert sim_time > 3.0 * HELD * 2
    assert np.any(np.diff(reader.all_stamps()) > PERIOD_NS), "the reader fell behind and lost"


def test_a_reader_whose_credit_stands_still_is_let_go_after_flow_timeout(tmp_path: Path) -> None:
    """A reader that credits once and then takes nothing: the twin waits flow_timeout s of wall
    time, logs that it no longer waits (naming the reader), and runs on; a final credit from
    another reader lets the twin go at once."""
    domain = fresh_domain_id()
    sim = start_twin(tmp_path, domain, flow_window=0.2, flow_timeout=1.0)
    try:
        with Graph(domain) as g:
            stalled = BlockReader(g, credit=True, name="stalled_reader")
            diags = twin_diagnostics(g)
            assert g.spin_until(lambda: stalled.take(1) > 0, 20.0), sim.log()
            held_at = stalled.newest_ns()
            # held: the sim time stays within the window of the one credit
            assert g.spin_until(
                lambda: any(d.get("flow_waiting_for") == "stalled_reader" for d in diags), 10.0
            ), sim.log()
            # let go after the timeout: the sim time runs far beyond the credit
            assert g.spin_until(
                lambda: bool(diags) and float(diags[-1]["sim_time"]) > held_at / 1e9 + 5.0, 15.0
            ), sim.log()
            quitter = BlockReader(g, credit=True, name="quitter")
            assert g.spin_until(lambda: quitter.take(1) > 0, 10.0)
            assert g.spin_until(
                lambda: "quitter" in diags[-1].get("flow_readers", "").split(), 10.0
            ), sim.log()
            assert quitter.credit is not None
            quitter.credit.final()
            assert g.spin_until(
                lambda: "quitter" not in diags[-1].get("flow_readers", "").split(), 10.0
            ), sim.log()
    finally:
        sim.stop()
    log = sim.log()
    assert "stalled_reader has taken nothing for 1 s of wall time" in log
    assert "no longer waited for" in log


def test_blocks_faster_than_real_time_samples_in_real_time_one_unbroken_stream(
    tmp_path: Path,
) -> None:
    """r30a_stream auto: blocks as fast as possible, per-sample /r30a at time_scale 1, and the
    sample stamps run on without a gap or a repeat across the switch (to the nanosecond). (The
    twin also keeps real time, per sample, until it takes commands: those samples come before
    the blocks.)"""
    from rollwing_msgs.msg import R30AChannel

    domain = fresh_domain_id()
    sim = start_twin(tmp_path, domain, flow_window=0.3)
    try:
        with Graph(domain) as g:
            reader = BlockReader(g, credit=False)
            samples = g.collect(R30AChannel, "/r30a", SENSOR_RELIABLE)
            assert g.spin_until(lambda: reader.take() >= 0 and len(reader.stamps) > 20, 20.0)
            n0 = len(samples)  # (per sample before the blocks: real time at the start)
            assert g.set_parameters("rollwing_sim", {"time_scale": 1.0}) == []
            assert g.spin_until(lambda: reader.take() >= 0 and len(samples) > n0 + 300, 20.0)
    finally:
        sim.stop()
    blocks = reader.all_stamps()
    stamps = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in samples])
    early, per_sample = stamps[stamps < blocks[0]], stamps[stamps > blocks[-1]]
    assert early.size + per_sample.size == stamps.size, "no sample repeats one of a block"
    assert len(blocks) > 20 * 50 and len(per_sample) > 300
    both = np.concatenate([blocks, per_sample])
    steps = np.diff(both)
    # (a sample's stamp is the rig's sample instant rounded to the ns; a block places its later
    # samples from its first stamp and the period, which can differ from that rounding by 1 ns)
    bad = np.flatnonzero(np.abs(steps - PERIOD_NS) > 1)
    where = [(int(i) - len(blocks) + 1, int(steps[i])) for i in bad[:5]]
    assert bad.size == 0, (
        f"one stream: no gap, no repeat (at sample, step ns from the switch): {where}"
    )


def test_a_bad_r30a_stream_is_refused_at_start(tmp_path: Path) -> None:
    domain = fresh_domain_id()
    sim = start_twin(tmp_path, domain, r30a_stream="bursts")
    assert sim.proc is not None
    assert sim.proc.wait(timeout=60) == 2, sim.log()
    assert "Traceback" not in sim.log()
    assert "r30a_stream 'bursts': must be one of auto, samples, blocks" in sim.log()
