"""An independent count of what a damaged MCAP file still holds, for the bag tools' and the
replayer's tests: the ``mcap`` library's own record reader (``StreamReader``, chunks emitted whole)
and its chunk decoding (``breakup_chunk``, CRC validated), never the package's salvaging scanner or
its chunk verifier, so that a bug in those shows as a difference."""

from __future__ import annotations

from io import BytesIO
from pathlib import Path

from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk


def intact_messages(path: Path, original: Path) -> list[tuple[str, int]]:
    """(topic, log time) of every message in the chunks of ``path`` that decode and pass their
    CRC, in file order. A record the reader cannot parse (the file cut short, or damaged between
    chunks) ends the walk; an empty file holds nothing. Channel ids are named by the summary of
    ``original``, the undamaged file ``path`` was made from (a damaged chunk may hold a channel
    record)."""
    with open(original, "rb") as fh:
        summary = make_reader(fh).get_summary()
    assert summary is not None
    topics = {cid: ch.topic for cid, ch in summary.channels.items()}
    out: list[tuple[str, int]] = []
    data = Path(path).read_bytes()
    if not data:
        return out
    try:
        for record in StreamReader(BytesIO(data), emit_chunks=True).records:
            if isinstance(record, Chunk):
                try:
                    inner = breakup_chunk(record, validate_crc=True)
                except Exception:  # a damaged chunk: not decodable, or its CRC fails
                    continue
                for r in inner:
                    if isinstance(r, Channel):
                        topics.setdefault(r.id, r.topic)
                    elif isinstance(r, Message):
                        out.append((topics[r.channel_id], r.log_time))
            elif isinstance(record, Message):
                out.append((topics[record.channel_id], record.log_time))
    except Exception:  # cut short, or a damaged record outside the chunks: the rest is lost
        pass
    return out
