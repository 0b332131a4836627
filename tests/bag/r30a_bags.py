"""Bags of the R30A channel in its two forms, for the tests of every reader of it: a short
synthetic sweep (tunnel-state plateaus, a noisy roll rate, wall-clock stamps) whose R30A samples
are written per sample on /r30a, as blocks on /r30a/block, or half each way. Written with the
project's writer (raw CDR, full schemas), blocks with the codec, samples by rclpy."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rclpy.serialization import serialize_message
from rollwing_msgs.msg import R30AChannel, TunnelState

from rollwing_ros.bag.writer import BagWriter
from rollwing_ros.interfaces.qos import profile_dict
from rollwing_ros.interfaces.r30a_block import ARRAYS, encode

#: Wall-clock stamps, as a live twin's (beyond a float's nanosecond range).
ORIGIN_NS = 1_797_134_244_228_991_135
PERIOD = 0.005  # 200 Hz
BLOCK = 20  # samples per block: 0.1 s of stamps
#: (setpoint m/s, REP 103 roll rate rad/s) of each plateau, and its length, s.
PLATEAUS = ((8.0, 0.0), (12.0, -2.0), (16.0, -3.0), (10.0, -1.5), (6.0, 0.0))
SECONDS = 1.5
RELIABLE = [profile_dict("reliable", "volatile")]
FORMS = ("samples", "blocks", "both")


@dataclass
class Sweep:
    """The synthetic sweep's R30A samples (block after block) and tunnel states."""

    stamp_ns: np.ndarray
    fields: dict[str, np.ndarray]
    #: Log time of each block: that of its last sample, as a recorder hears a block.
    block_log_ns: np.ndarray
    tunnel_ns: np.ndarray
    setpoint: np.ndarray

    @property
    def blocks(self) -> int:
        return int(self.stamp_ns.shape[0] // BLOCK)

    def block(self, b: int) -> dict[str, np.ndarray]:
        return {name: v[b * BLOCK : (b + 1) * BLOCK] for name, v in self.fields.items()}

    def sample_log_ns(self) -> np.ndarray:
        """Each sample's log time when recorded per sample: 1 ms after its stamp."""
        return self.stamp_ns + 1_000_000


def sweep(seed: int = 3, pace: float = 1.0) -> Sweep:
    """The sweep; ``pace``: log time per stamp time between blocks (0.25: a twin four times
    faster than real time)."""
    rng = np.random.default_rng(seed)
    n_blocks = round(len(PLATEAUS) * SECONDS / (BLOCK * PERIOD))
    k = np.arange(BLOCK, dtype=np.float64)
    first = ORIGIN_NS + np.arange(n_blocks) * round(BLOCK * PERIOD * 1e9)
    # each sample's stamp as a block holds it: first + k * period, rounded as the codec does
    stamp = (first[:, None] + np.rint(k * (PERIOD * 1e9)).astype(np.int64)).reshape(-1)
    t = (stamp - ORIGIN_NS) * 1e-9
    plateau = np.minimum((t // SECONDS).astype(int), len(PLATEAUS) - 1)
    rate = np.array([p for _, p in PLATEAUS])[plateau] + rng.normal(0.0, 0.02, t.shape[0])
    n = t.shape[0]
    fields = {
        "output_voltage": rng.normal(0.0, 1.0, n),
        "excitation_voltage": rng.normal(3.0, 1e-3, n),
        "adc_code": rng.integers(-32768, 32768, n).astype(np.int32),
        "angle": rng.normal(0.0, 1.0, n),
        "roll_rate": rate,
        "status": rng.integers(0, 3, n).astype(np.uint8),
    }
    last = stamp[BLOCK - 1 :: BLOCK]
    block_log = last[0] + 1_000_000 + np.rint((last - last[0]) * pace).astype(np.int64)
    tunnel = ORIGIN_NS + np.arange(round(len(PLATEAUS) * SECONDS * 100)) * 10_000_000
    tt = (tunnel - ORIGIN_NS) * 1e-9
    setpoint = np.array([u for u, _ in PLATEAUS])[
        np.minimum((tt // SECONDS).astype(int), len(PLATEAUS) - 1)
    ]
    return Sweep(stamp, fields, block_log, tunnel, setpoint)


def sample_message(s: Sweep, i: int) -> bytes:
    """Sample ``i`` as an R30AChannel, serialised by rclpy."""
    m = R30AChannel()
    m.header.frame_id = "r30a"
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(int(s.stamp_ns[i]), 10**9)
    for name, _ in ARRAYS:
        setattr(m, name, s.fields[name][i].item())
    return bytes(serialize_message(m))


def write_sweep(
    path: Path,
    form: str,
    s: Sweep | None = None,
    damaged: tuple[int, ...] = (),
    qos: list[dict] | None = None,
) -> Path:
    """The sweep as a bag: its R30A ``form`` "samples" (/r30a), "blocks" (/r30a/block) or
    "both" (even blocks per sample, odd blocks as blocks); the blocks numbered in ``damaged``
    cut short (bytes that do not decode). ``qos``: the offered QoS of /r30a/block."""
    s = s or sweep()
    msgs: list[tuple[int, str, bytes]] = []
    for j, t in enumerate(s.tunnel_ns.tolist()):
        m = TunnelState()
        m.header.frame_id = "tunnel"
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(t, 10**9)
        m.airspeed = m.airspeed_setpoint = float(s.setpoint[j])
        msgs.append((t + 500_000, "/tunnel/state", bytes(serialize_message(m))))
    logs = s.sample_log_ns()
    for b in range(s.blocks):
        if form == "samples" or (form == "both" and b % 2 == 0):
            for i in range(b * BLOCK, (b + 1) * BLOCK):
                msgs.append((int(logs[i]), "/r30a", sample_message(s, i)))
        else:
            data = encode("r30a", int(s.stamp_ns[b * BLOCK]), PERIOD, s.block(b))
            if b in damaged:
                data = data[: len(data) // 2]
            msgs.append((int(s.block_log_ns[b]), "/r30a/block", data))
    msgs.sort(key=lambda x: x[0])
    types = {
        "/tunnel/state": (
            "rollwing_msgs/msg/TunnelState",
            [profile_dict("best_effort", "volatile")],
        ),
        "/r30a": ("rollwing_msgs/msg/R30AChannel", RELIABLE),
        "/r30a/block": ("rollwing_msgs/msg/R30ABlock", qos or RELIABLE),
    }
    with BagWriter(path) as w:
        infos = {}
        for log, topic, data in msgs:
            if topic not in infos:
                infos[topic] = w.add_topic(topic, *types[topic])
            w.write(infos[topic], data, log, log)
    return path
