"""The R30A channel of a bag, whichever form it was recorded in: samples, blocks or both.

The twin publishes the R30A channel one sample per message on ``/r30a``
(rollwing_msgs/R30AChannel) and, when it runs faster than real time, a block of consecutive
samples per message on ``/r30a/block`` (rollwing_msgs/R30ABlock: the first sample's stamp, the
sample period and each field as an array; sample k is stamped header.stamp + k * sample_period).
A bag may hold either or both. Every reader of a bag's R30A channel reads both, so that a run
gives the same steady points, calibration and shadow whichever form it was recorded in:

* :func:`decode_blocks`: raw CDR blocks decoded with the codec
  (rollwing_ros.interfaces.r30a_block) into one column per field, a sample per row, by
  concatenating the blocks' arrays (no per-sample Python objects). rollwing_ros.bag.columns reads
  a recording's blocks through it, the replayer expands blocks into samples with it.
* :func:`r30a_roll_rates`: the stamps (s) and roll rates of every sample of a
  rollwing_ros.bag.reader.BagData (rosbags-decoded messages, a block's arrays as numpy arrays),
  for the analysis (rollwing_ros.analysis.steady_points).

A block whose bytes do not decode, or whose sample period cannot place its samples (not finite,
not positive for more than one sample), is left out and said, never raised.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.interfaces.definitions import SEPARATOR
from rollwing_ros.interfaces.r30a_block import ARRAYS, BlockError, decode

#: The per-sample topic and the block topic of the R30A channel.
R30A = "/r30a"
R30A_BLOCK = "/r30a/block"
TOPICS = (R30A, R30A_BLOCK)
BLOCK_TYPE = "rollwing_msgs/msg/R30ABlock"
NS = 1_000_000_000
#: ROS type of each array of a block (as the codec's numpy types).
_ROS_TYPE = {"<f8": "float64", "<i4": "int32", "u1": "uint8"}
_HEADER_TYPES = ("std_msgs/Header", "std_msgs/msg/Header", "Header")


def block_definition_matches(definition: str) -> bool:
    """Whether a recorded R30ABlock definition (a bag's schema) has the fields, in the order and
    of the types, that the codec reads: the header, the sample period, then the arrays of
    rollwing_ros.interfaces.r30a_block.ARRAYS (comments, constants and spacing aside)."""
    fields = []
    for raw in definition.split(SEPARATOR)[0].splitlines():
        line = raw.split("#", 1)[0].strip()
        if line and "=" not in line:
            fields.append(tuple(line.split()[:2]))
    expected = [("float64", "sample_period")] + [(f"{_ROS_TYPE[t]}[]", n) for n, t in ARRAYS]
    return bool(fields) and fields[0][0] in _HEADER_TYPES and fields[1:] == expected


def period_problem(period: float, n: int) -> str | None:
    """Why a block of ``n`` samples ``period`` s apart cannot be placed in time (None: it can)."""
    if not math.isfinite(period):
        return f"a sample period of {period}"
    if n > 1 and not 0.0 < period * (n - 1) < 2**62 / NS:
        return f"{n} samples {period:g} s apart"
    return None


def sample_stamps_ns(
    first_ns: NDArray[np.int64], periods: NDArray[np.float64], counts: NDArray[np.int64]
) -> NDArray[np.int64]:
    """The stamp (ns) of every sample of blocks with these first stamps, sample periods (s) and
    sample counts, block after block: first + k * period, rounded exactly as
    R30ABlockData.stamps_ns rounds it, for all blocks at once."""
    counts = np.asarray(counts, dtype=np.int64)
    starts = np.cumsum(counts) - counts
    k = np.arange(int(counts.sum()), dtype=np.int64) - np.repeat(starts, counts)
    step = np.repeat(np.asarray(periods, dtype=np.float64) * 1e9, counts)
    first = np.repeat(np.asarray(first_ns, dtype=np.int64), counts)
    return first + np.rint(k.astype(np.float64) * step).astype(np.int64)


@dataclass
class Blocks:
    """Blocks decoded and expanded into samples, in the order given (not sorted by stamp)."""

    #: Each sample's stamp (ns) and fields (those of ARRAYS, in the codec's types).
    stamp_ns: NDArray[np.int64]
    fields: dict[str, NDArray[Any]]
    #: Per block given: its sample count (0 for a block left out) and frame_id ("" if left out).
    counts: NDArray[np.int64]
    frame_ids: list[str]
    #: Per block left out: its index among those given and why.
    bad: list[tuple[int, str]] = field(default_factory=list)

    def __len__(self) -> int:
        return int(self.stamp_ns.shape[0])

    def per_sample(self, values: NDArray[Any]) -> NDArray[Any]:
        """A value per block (such as its log time) repeated for each of its samples."""
        return np.repeat(values, self.counts)

    def problem(self, topic: str) -> str | None:
        """The problem line for the blocks left out (None: none was)."""
        if not self.bad:
            return None
        i, why = self.bad[0]
        n = len(self.bad)
        what = "a block" if n == 1 else f"{n} blocks"
        return f"{topic}: {what} undecodable, left out (block {i}: {why})"


def decode_blocks(datas: Sequence[bytes | memoryview]) -> Blocks:
    """The samples of R30ABlock messages (raw CDR), decoded with the codec one block at a time
    and concatenated; a block that does not decode or cannot be placed in time is left out and
    listed in ``bad``."""
    n = len(datas)
    counts = np.zeros(n, dtype=np.int64)
    first = np.zeros(n, dtype=np.int64)
    periods = np.zeros(n, dtype=np.float64)
    frame_ids = [""] * n
    parts: dict[str, list[NDArray[Any]]] = {name: [] for name, _ in ARRAYS}
    bad: list[tuple[int, str]] = []
    for i, data in enumerate(datas):
        try:
            block = decode(data)
        except BlockError as err:
            bad.append((i, str(err)))
            continue
        why = period_problem(block.sample_period, len(block))
        if why is not None:
            bad.append((i, why))
            continue
        counts[i] = len(block)
        first[i] = block.stamp_ns
        periods[i] = block.sample_period
        frame_ids[i] = block.frame_id
        for name, values in block.arrays.items():
            parts[name].append(values)
    fields = {
        name: np.concatenate(parts[name]) if parts[name] else np.zeros(0, dtype=dtype)
        for name, dtype in ARRAYS
    }
    return Blocks(sample_stamps_ns(first, periods, counts), fields, counts, frame_ids, bad)


def r30a_roll_rates(
    data: Any, problems: list[str] | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Stamps (s) and roll rates (rad/s, REP 103 as recorded) of every R30A sample of ``data``,
    from /r30a and /r30a/block alike, in stamp order (per-sample messages first at equal stamps).

    ``data``: a rollwing_ros.bag.reader.BagData, or anything with ``topic(name)`` -> [(log ns,
    message)] (rollwing_ros.bag.columns.ArrayBag). The seconds are ``sec + 1e-9 * nanosec`` as
    rollwing_ros.interfaces.stamps.header_seconds computes them, so a sample has the same stamp
    whichever form it came in. A block whose period cannot place its samples is left out and, if
    ``problems`` is given, said there.
    """
    samples = data.topic(R30A)
    n = len(samples)
    sec = np.fromiter((m.header.stamp.sec for _, m in samples), dtype=np.int64, count=n)
    nsec = np.fromiter((m.header.stamp.nanosec for _, m in samples), dtype=np.int64, count=n)
    stamps = [sec * NS + nsec]
    rates = [np.fromiter((m.roll_rate for _, m in samples), dtype=np.float64, count=n)]
    blocks = data.topic(R30A_BLOCK)
    if blocks:
        first, periods, counts, left_out = [], [], [], []
        for i, (_, m) in enumerate(blocks):
            rate = np.asarray(m.roll_rate, dtype=np.float64).reshape(-1)
            period = float(m.sample_period)
            why = period_problem(period, rate.shape[0])
            if why is not None:
                left_out.append(f"block {i}: {why}")
                continue
            st = m.header.stamp
            first.append(int(st.sec) * NS + int(st.nanosec))
            periods.append(period)
            counts.append(rate.shape[0])
            rates.append(rate)
        stamps.append(
            sample_stamps_ns(
                np.array(first, dtype=np.int64),
                np.array(periods, dtype=np.float64),
                np.array(counts, dtype=np.int64),
            )
        )
        if left_out and problems is not None:
            what = "a block" if len(left_out) == 1 else f"{len(left_out)} blocks"
            problems.append(f"{R30A_BLOCK}: {what} left out ({left_out[0]})")
    stamp_ns = np.concatenate(stamps)
    rate_all = np.concatenate(rates)
    order = np.argsort(stamp_ns, kind="stable")
    stamp_ns, rate_all = stamp_ns[order], rate_all[order]
    seconds = (stamp_ns // NS).astype(np.float64) + 1e-9 * (stamp_ns % NS).astype(np.float64)
    return seconds, rate_all
