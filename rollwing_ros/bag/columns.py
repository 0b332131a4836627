"""A recorded run as arrays: the bag a shadow replay follows, read once.

A finished, sound file of the bag is read fast through its summary's chunk index
and message indexes (rollwing_ros.bag.mcap_walk); any other file by the salvaging scanner
(rollwing_ros.bag.salvage), so a bag cut off by a kill or damaged in the middle gives every intact
chunk, and what was skipped is kept as problem lines. The bulk streams (/r30a, /tunnel/state,
/wing/state) are decoded all at once into columns (:mod:`rollwing_ros.bag.flat_cdr`), falling back
to the message-by-message decoder of rollwing_ros.bag.reader when a stream is not flat; the few
commands, safety reports and descriptions are decoded one by one.

The R30A channel recorded as blocks (/r30a/block, rollwing_msgs/R30ABlock) is expanded into the
/r30a stream (rollwing_ros.bag.r30a.decode_blocks: each block's arrays concatenated, each
sample's stamp from its block's, each sample's log time its block's) and merged in stamp order
with any per-sample /r30a messages, so that a reader of the stream sees the same samples
whichever form the twin published them in; a block that does not decode is a problem line.
``counts`` says what the bag holds: messages per recorded topic (blocks, for /r30a/block).

Times are kept as integer nanoseconds (the stamps of a wall-clock twin are about 1.8e18 ns,
beyond a float's exact range).

:class:`ArrayBag` shows columns as rollwing_ros.bag.reader.BagData does (``topic(name)`` ->
[(log time ns, message)], with ``msg.header.stamp.sec/nanosec`` and the fields), so that
rollwing_ros.analysis.steady_points reads a recording or a shadow the same way as any bag.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.bag.flat_cdr import decode_block, decode_flat
from rollwing_ros.bag.mcap_walk import Channel, walk
from rollwing_ros.bag.r30a import R30A, R30A_BLOCK, block_definition_matches, decode_blocks
from rollwing_ros.bag.reader import BagError, decoder, mcap_files
from rollwing_ros.bag.salvage import channel_hint, read_metadata, scan
from rollwing_ros.interfaces.rig_states import TUNNEL_FIELDS, WING_FIELDS

BULK = ("/r30a", "/tunnel/state", "/wing/state")
#: Topics of blocks, each expanded into the bulk stream it names.
BLOCKS = {R30A_BLOCK: R30A}
FEW = (
    "/tunnel/command",
    "/surfaces/command",
    "/safety/status",
    "/rig/description",
    "/sweep/result",
)
#: The fields each bulk stream is read for (absent ones in an older definition are zeros).
BULK_FIELDS: dict[str, tuple[str, ...]] = {
    "/r30a": (
        "output_voltage",
        "excitation_voltage",
        "adc_code",
        "angle",
        "roll_rate",
        "status",
    ),
    "/tunnel/state": TUNNEL_FIELDS,
    "/wing/state": WING_FIELDS,
}


@dataclass
class Stream:
    """One topic as columns, in stamp order: header stamps and log times (ns), and fields."""

    stamp_ns: NDArray[np.int64]
    log_ns: NDArray[np.int64]
    fields: dict[str, NDArray[Any]]
    #: True if the columns came from the all-at-once decoder.
    fast: bool = True

    def __len__(self) -> int:
        return int(self.stamp_ns.shape[0])

    def __getitem__(self, name: str) -> NDArray[Any]:
        return self.fields[name]

    @staticmethod
    def empty(names: Iterable[str]) -> Stream:
        z = np.zeros(0, dtype=np.int64)
        return Stream(z, z.copy(), {n: np.zeros(0) for n in names})


@dataclass
class Recording:
    """What a shadow replay needs of a bag."""

    path: Path
    streams: dict[str, Stream]
    #: The few messages, decoded: topic -> [(log time ns, message)].
    messages: dict[str, list[tuple[int, Any]]]
    problems: list[str] = field(default_factory=list)
    counts: dict[str, int] = field(default_factory=dict)

    def stream(self, topic: str) -> Stream:
        return self.streams.get(topic) or Stream.empty(BULK_FIELDS.get(topic, ()))

    def topic(self, name: str) -> list[tuple[int, Any]]:
        return self.messages.get(name, [])


def read_recording(path: str | Path) -> Recording:
    """Read ``path`` (a bag directory or one .mcap); raises BagError for a path that is no bag.

    A finished, sound file is read through its summary's chunk index and its message indexes
    (rollwing_ros.bag.mcap_walk); any other through the salvaging scanner.
    """
    files = mcap_files(path)
    wanted = {*BULK, *BLOCKS, *FEW}
    parts: dict[str, list[Channel]] = {t: [] for t in wanted}
    schemas: dict[str, Any] = {}
    problems: list[str] = []
    counts: dict[str, int] = {}
    meta = read_metadata(files[0].parent) if Path(path).is_dir() else None

    def take(topic: str, encoding: str, schema: Any, part: Channel) -> None:
        if topic not in parts or encoding != "cdr" or len(part) == 0:
            return
        parts[topic].append(part)
        if topic not in schemas and schema is not None:
            schemas[topic] = schema

    for f in files:
        try:
            walked = walk(f, wanted)
            if walked is not None:
                for cid, ch in walked.channels.items():
                    counts[ch.topic] = counts.get(ch.topic, 0) + walked.counts.get(cid, 0)
                    if cid in walked.messages:
                        schema = walked.schemas.get(ch.schema_id)
                        take(ch.topic, ch.message_encoding, schema, walked.messages[cid])
                continue
            sc = scan(f, channel_hint(meta, f.name))
        except OSError as err:
            raise BagError(f"{f}: cannot be read: {err.strerror or err}") from err
        problems += sc.problems()
        per: dict[int, list[Any]] = {}
        for msg in sc.messages:
            per.setdefault(msg.channel_id, []).append(msg)
        for cid, msgs in per.items():
            ch = sc.channels.get(cid)
            if ch is None:
                continue
            counts[ch.topic] = counts.get(ch.topic, 0) + len(msgs)
            part = Channel(
                np.array([m.log_time for m in msgs], dtype=np.int64),
                datas=[bytes(m.data) for m in msgs],
            )
            take(ch.topic, ch.message_encoding, sc.schemas.get(ch.schema_id), part)
    rec = Recording(Path(path), {}, {}, problems, counts)
    for topic in BULK:
        if parts[topic]:
            rec.streams[topic] = _bulk(topic, parts[topic], schemas.get(topic), problems)
    for block_topic, topic in BLOCKS.items():
        if parts[block_topic]:
            blocks = _blocks(block_topic, parts[block_topic], schemas.get(block_topic), problems)
            if blocks is not None and len(blocks):
                rec.streams[topic] = _merge(rec.streams.get(topic), blocks)
    for topic in FEW:
        if parts[topic]:
            items = [
                (int(t), d)
                for p in parts[topic]
                for t, d in zip(p.log_ns, p.messages(), strict=True)
            ]
            rec.messages[topic] = _few(topic, items, schemas.get(topic), problems)
    return rec


def _bulk(topic: str, parts: list[Channel], schema: Any, problems: list[str]) -> Stream:
    """A bulk stream as columns (all at once if flat, else message by message), stamp-sorted."""
    names = BULK_FIELDS[topic]
    log = np.concatenate([p.log_ns for p in parts])
    dec = decoder(schema, "cdr") if schema is not None else None
    cols = None
    blocks = [p.block for p in parts]
    if schema is not None and all(b is not None for b in blocks):
        if len({b.shape[1] for b in blocks if b is not None}) == 1:
            block = np.concatenate([b for b in blocks if b is not None])
            cols = decode_block(block, schema.data.decode(), dec)
    elif schema is not None:
        cols = decode_flat([d for p in parts for d in p.messages()], schema.data.decode(), dec)
    if cols is not None:
        stamp = cols.stamp_ns
        fields = {n: cols.fields.get(n, np.zeros(log.shape[0])) for n in names}
        fast = True
    else:
        stamps, rows, keep = [], [], []
        for i, d in enumerate(d for p in parts for d in p.messages()):
            try:
                m = dec(d) if dec is not None else None
            except Exception:
                m = None
            if m is None:
                continue
            st = m.header.stamp
            stamps.append(int(st.sec) * 1_000_000_000 + int(st.nanosec))
            rows.append([float(getattr(m, n, 0.0)) for n in names])
            keep.append(i)
        if len(keep) < log.shape[0]:
            problems.append(f"{topic}: {log.shape[0] - len(keep)} messages undecodable")
        stamp = np.array(stamps, dtype=np.int64)
        log = log[keep]
        arr = np.array(rows, dtype=float).reshape(len(rows), len(names))
        fields = {n: arr[:, j] for j, n in enumerate(names)}
        fast = False
    order = np.argsort(stamp, kind="stable")
    if not np.all(order == np.arange(order.shape[0])):
        stamp, log = stamp[order], log[order]
        fields = {n: v[order] for n, v in fields.items()}
    return Stream(stamp, log, fields, fast)


def _blocks(topic: str, parts: list[Channel], schema: Any, problems: list[str]) -> Stream | None:
    """The samples of a topic of R30ABlock messages as the columns of the per-sample stream
    (every field of BULK_FIELDS["/r30a"]), each sample logged at its block's log time; None if
    the bag's definition of the block is not the one the codec reads."""
    n = sum(len(p) for p in parts)
    if schema is not None and not block_definition_matches(schema.data.decode(errors="replace")):
        what = "1 block" if n == 1 else f"{n} blocks"
        problems.append(
            f"{topic}: {what} not read: recorded with another definition of {schema.name} than "
            "the one this reader decodes"
        )
        return None
    blocks = decode_blocks([d for p in parts for d in p.messages()])
    line = blocks.problem(topic)
    if line is not None:
        problems.append(line)
    log = blocks.per_sample(np.concatenate([p.log_ns for p in parts]))
    names = BULK_FIELDS[BLOCKS[topic]]
    fields = {k: blocks.fields.get(k, np.zeros(len(blocks))) for k in names}
    return Stream(blocks.stamp_ns, log, fields)


def _merge(samples: Stream | None, blocks: Stream) -> Stream:
    """Per-sample messages and expanded blocks as one stream in stamp order (the per-sample
    messages first at equal stamps)."""
    parts = [blocks] if samples is None or len(samples) == 0 else [samples, blocks]
    stamp = np.concatenate([p.stamp_ns for p in parts])
    log = np.concatenate([p.log_ns for p in parts])
    fields = {k: np.concatenate([p.fields[k] for p in parts]) for k in blocks.fields}
    order = np.argsort(stamp, kind="stable")
    if not np.all(order == np.arange(order.shape[0])):
        stamp, log = stamp[order], log[order]
        fields = {k: v[order] for k, v in fields.items()}
    return Stream(stamp, log, fields, all(p.fast for p in parts))


def _few(
    topic: str, items: list[tuple[int, bytes]], schema: Any, problems: list[str]
) -> list[tuple[int, Any]]:
    dec = decoder(schema, "cdr") if schema is not None else None
    if dec is None:
        problems.append(f"{topic}: no decoder for its {len(items)} messages")
        return []
    out = []
    for log_ns, d in items:
        try:
            out.append((int(log_ns), dec(d)))
        except Exception:
            problems.append(f"{topic}: a message undecodable")
    out.sort(key=lambda x: x[0])
    return out


# --------------------------------------------------------------------- BagData-like view
def _row_class(names: tuple[str, ...]) -> type:
    """A light message class: ``Row(sec, nanosec, *values)`` with ``header.stamp.sec`` (the row
    is its own header and stamp) and ``names`` as attributes; its ``__init__`` is generated, as
    collections.namedtuple does, because a million rows are built at once."""
    if not all(n.isidentifier() and n not in ("header", "stamp", "sec", "nanosec") for n in names):
        raise ValueError(f"not usable as field names: {names}")
    args = ", ".join(("sec", "nanosec", *names))
    body = "".join(f"    self.{n} = {n}\n" for n in ("sec", "nanosec", *names))
    src = f"def __init__(self, {args}):\n    self.header = self\n    self.stamp = self\n{body}"
    space: dict[str, Any] = {}
    exec(src, space)
    return type(
        "Row",
        (),
        {"__slots__": ("header", "stamp", "sec", "nanosec", *names), "__init__": space["__init__"]},
    )


class ArrayBag:
    """Streams seen as a rollwing_ros.bag.reader.BagData: ``topic(name)`` -> [(log ns, msg)]
    with ``msg.header.stamp`` and the stream's fields (built on first use, then kept)."""

    def __init__(self, streams: Mapping[str, Stream], fields: Mapping[str, tuple[str, ...]]):
        self.streams = streams
        self.fields = fields
        self._cache: dict[str, list[tuple[int, Any]]] = {}

    def topic(self, name: str) -> list[tuple[int, Any]]:
        if name in self._cache:
            return self._cache[name]
        s = self.streams.get(name)
        if s is None or len(s) == 0:
            return []
        names = tuple(self.fields.get(name, tuple(s.fields)))
        row = _row_class(names)
        sec = (s.stamp_ns // 1_000_000_000).tolist()
        nsec = (s.stamp_ns % 1_000_000_000).tolist()
        cols = [s.fields[n].tolist() for n in names]
        rows = map(row, sec, nsec, *cols)
        out = list(zip(s.log_ns.tolist(), rows, strict=True))
        self._cache[name] = out
        return out
