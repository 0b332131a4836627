"""Reading the twin's bags for analysis: every intact message, whatever happened to the files.

Every file of the bag (``<name>_0.mcap``, ``_1.mcap``, ... as metadata.yaml lists them) is read by
the salvaging scanner (rollwing_ros.bag.salvage): a sound file whole, a file cut off by SIGKILL up
to its last complete chunk, a damaged file with every chunk but the damaged ones. Messages are
decoded with rosbags' CDR deserialiser (types registered from the bag's own ros2msg schemas), or
mcap_ros2's decoder for a schema rosbags does not take. What could not be read is returned as
:class:`BagProblem` lines that name the file and the bytes skipped.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.records import Schema

from rollwing_ros.bag.salvage import Scan, bag_files, scan_bag
from rollwing_ros.interfaces.definitions import SEPARATOR


class BagError(RuntimeError):
    """A bag that cannot be read at all (no such path, no .mcap file)."""


@dataclass
class BagProblem:
    """What went wrong while reading (everything intact was kept)."""

    path: str
    problem: str

    def __str__(self) -> str:
        return f"{self.path}: {self.problem}"


@dataclass
class BagData:
    """Decoded messages by topic, each as (log_time ns, message), and any problem met."""

    path: Path
    messages: dict[str, list[tuple[int, Any]]] = field(default_factory=dict)
    problems: list[BagProblem] = field(default_factory=list)
    #: Files read, and of those how many were finished by their writer and undamaged.
    files: int = 0
    intact_files: int = 0

    def topic(self, name: str) -> list[tuple[int, Any]]:
        return self.messages.get(name, [])

    @property
    def intact(self) -> bool:
        return not self.problems


def mcap_file(path: str | Path) -> Path:
    """The first .mcap of a bag given as its directory or as the file itself."""
    return mcap_files(path)[0]


def mcap_files(path: str | Path) -> list[Path]:
    """Every .mcap of a bag, in order; raises BagError."""
    try:
        return bag_files(path)
    except FileNotFoundError as err:
        raise BagError(str(err)) from err


def read_bag(path: str | Path, topics: Iterable[str] | None = None) -> BagData:
    """Decode the messages of ``topics`` (all if None); never raises for a damaged file."""
    mcap_files(path)  # BagError for a path that is no bag
    data = BagData(Path(path))
    wanted = set(topics) if topics is not None else None
    for sc in scan_bag(path):
        data.files += 1
        data.intact_files += sc.intact
        for line in sc.problems():
            head, _, problem = line.partition(": ")
            data.problems.append(BagProblem(head, problem))
        _decode(sc, data, wanted)
    for m in data.messages.values():
        m.sort(key=lambda x: x[0])
    return data


def _decode(sc: Scan, data: BagData, wanted: set[str] | None) -> None:
    decoders: dict[int, Callable[[bytes], Any] | None] = {}
    for msg in sc.messages:
        ch = sc.channels[msg.channel_id]
        if wanted is not None and ch.topic not in wanted:
            continue
        if ch.id not in decoders:
            decoders[ch.id] = decoder(sc.schemas.get(ch.schema_id), ch.message_encoding)
            if decoders[ch.id] is None:
                data.problems.append(
                    BagProblem(str(sc.path), f"{ch.topic}: no decoder ({ch.message_encoding})")
                )
        dec = decoders[ch.id]
        if dec is None:
            continue
        try:
            value = dec(msg.data)
        except Exception as err:  # a message whose bytes do not fit its type
            data.problems.append(
                BagProblem(str(sc.path), f"{ch.topic}: a message undecodable ({err})")
            )
            continue
        data.messages.setdefault(ch.topic, []).append((msg.log_time, value))


def decoder(schema: Schema | None, encoding: str) -> Callable[[bytes], Any] | None:
    """A CDR decoder for ``schema``: rosbags' if it takes the definitions, else mcap_ros2's."""
    if schema is None or encoding != "cdr":
        return None
    try:
        store = typestore_for(schema)
        name = schema.name
        return lambda raw: store.deserialize_cdr(raw, name)
    except Exception:  # rosbags could not parse the definition: try the other decoder
        pass
    from mcap_ros2.decoder import DecoderFactory

    try:
        dec: Callable[[bytes], Any] | None = DecoderFactory().decoder_for(encoding, schema)
        return dec
    except Exception:
        return None


def typestore_for(schema: Schema) -> Any:
    """A rosbags typestore with the schema's message type and its dependencies."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.EMPTY)
    parts = schema.data.decode().split(SEPARATOR + "\n")
    types = dict(get_types_from_msg(parts[0], schema.name))
    for part in parts[1:]:
        head, _, body = part.partition("\n")
        name = head.removeprefix("MSG: ").strip()
        if "/msg/" not in name:
            name = name.replace("/", "/msg/", 1)
        types.update(get_types_from_msg(body, name))
    store.register(types)
    return store
