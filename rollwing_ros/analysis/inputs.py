"""What compare is given, checked before anything is read or written: each bag path must be a
bag. Light on purpose (no analysis, no plotting imported), so that a mistyped path is answered at
once."""

from __future__ import annotations

from rollwing_ros.bag.reader import BagError, mcap_files
from rollwing_ros.bag.salvage import MAGIC


def not_a_bag(path: str) -> str | None:
    """Why ``path`` is no bag compare can read, in words naming it (None: it is one).

    A bag is a rosbag2 directory with at least one .mcap file, or one .mcap file; each of its
    files must open, and at least one must carry the MCAP magic at its start or its end. That is
    all: a file cut off or damaged inside is still a bag (the salvaging reader keeps every intact
    chunk and reports the rest), but a missing path, an empty directory or a file that is not
    MCAP at all is a mistake on the command line, said before anything is written.
    """
    try:
        files = mcap_files(path)
    except BagError as err:
        return str(err)
    marked = False
    for f in files:
        try:
            with f.open("rb") as fh:
                head = fh.read(len(MAGIC))
                size = fh.seek(0, 2)
                tail = b""
                if size >= 2 * len(MAGIC):
                    fh.seek(size - len(MAGIC))
                    tail = fh.read(len(MAGIC))
        except OSError as err:
            return f"{f}: cannot read: {err.strerror or err}"
        marked = marked or MAGIC in (head, tail)
    if not marked:
        what = "an empty file" if all(f.stat().st_size == 0 for f in files) else "no MCAP magic"
        return f"{path}: not an MCAP bag ({what})"
    return None
