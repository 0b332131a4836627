"""Reading the twin's bags for analysis, robust to truncated or corrupted files.

A sound bag is read with rosbags (AnyReader, fast CDR decoding). A bag that lost its summary (cut
off by SIGKILL) or is damaged is read again sequentially with mcap's StreamReader and
mcap_ros2's decoder, up to its last complete record or the damage. Either way what could be read
is returned, with a :class:`BagProblem` that names the file and what is wrong.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory


class BagError(RuntimeError):
    """A bag that cannot be read at all."""


@dataclass
class BagProblem:
    """What went wrong while reading (the messages before it were kept)."""

    path: str
    problem: str


@dataclass
class BagData:
    """Decoded messages by topic, each as (log_time ns, message), and any problem met."""

    path: Path
    messages: dict[str, list[tuple[int, Any]]] = field(default_factory=dict)
    problems: list[BagProblem] = field(default_factory=list)

    def topic(self, name: str) -> list[tuple[int, Any]]:
        return self.messages.get(name, [])


def mcap_file(path: str | Path) -> Path:
    """The .mcap of a bag given as its directory or as the file itself."""
    p = Path(path)
    if p.is_dir():
        files = sorted(p.glob("*.mcap"))
        if not files:
            raise BagError(f"{p}: no .mcap file in this bag directory")
        return files[0]
    if not p.exists():
        raise BagError(f"{p}: no such bag")
    return p


def read_bag(path: str | Path, topics: Iterable[str] | None = None) -> BagData:
    """Decode the messages of ``topics`` (all if None)."""
    f = mcap_file(path)
    data = BagData(f)
    wanted = list(topics) if topics is not None else None
    try:
        _read_rosbags(f, data, wanted)
    except Exception as err:
        data.messages.clear()
        data.problems.append(
            BagProblem(
                str(f),
                f"no readable summary ({type(err).__name__}: {err}); read sequentially instead",
            )
        )
        try:
            _read_stream(f, data, wanted)
        except Exception as err2:
            n = sum(len(v) for v in data.messages.values())
            data.problems.append(
                BagProblem(str(f), f"unreadable after {n} messages: {type(err2).__name__}: {err2}")
            )
    return data


def _read_rosbags(path: Path, data: BagData, wanted: list[str] | None) -> None:
    from rosbags.highlevel import AnyReader

    with AnyReader([path]) as reader:
        conns = [c for c in reader.connections if wanted is None or c.topic in wanted]
        for conn, log_time, raw in reader.messages(connections=conns):
            data.messages.setdefault(conn.topic, []).append(
                (log_time, reader.deserialize(raw, conn.msgtype))
            )


def _read_stream(path: Path, data: BagData, wanted: list[str] | None) -> None:
    """Record by record (no summary needed); stops with an exception at the first damage."""
    factory = DecoderFactory()
    schemas: dict[int, Any] = {}
    channels: dict[int, Any] = {}
    decoders: dict[int, Any] = {}
    with open(path, "rb") as f:
        for rec in StreamReader(f, skip_magic=False, validate_crcs=True).records:
            if isinstance(rec, Schema):
                schemas[rec.id] = rec
            elif isinstance(rec, Channel):
                channels[rec.id] = rec
            elif isinstance(rec, Message):
                ch = channels[rec.channel_id]
                if wanted is not None and ch.topic not in wanted:
                    continue
                dec = decoders.get(ch.id)
                if dec is None:
                    dec = factory.decoder_for(ch.message_encoding, schemas[ch.schema_id])
                    if dec is None:
                        raise ValueError(f"no decoder for {ch.topic} ({ch.message_encoding})")
                    decoders[ch.id] = dec
                data.messages.setdefault(ch.topic, []).append((rec.log_time, dec(rec.data)))
