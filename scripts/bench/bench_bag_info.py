"""Benchmark: ``rollwing-bag info`` on a large synthetic bag (issue 26, item 9).

Writes a bag of about ``--size-mb`` MB (default 1024) with the project's writer (zstd chunks of
1 MB, as the recorder writes them): R30A-block-sized messages of noisy float64 samples, which
compress about as little as a real channel's noise does. Then times ``bag_info`` three ways: the
default (every chunk read, decompressed, size and CRC checked), ``summary_only`` (the old fast
path) and, once more, the default (the file then in the page cache). Prints the figures.

    .venv/bin/python scripts/bench/bench_bag_info.py [--size-mb 1024] [--dir /tmp]
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from rollwing_ros.bag.info import bag_info
from rollwing_ros.bag.writer import BagWriter
from rollwing_ros.interfaces.qos import profile_dict

PAYLOAD = 64 * 1024  # bytes a message


def write(bag: Path, size_mb: int) -> int:
    rng = np.random.default_rng(1)
    n = size_mb * 1024 * 1024 // PAYLOAD
    t0 = 1_797_134_244_228_991_135
    with BagWriter(bag) as w:
        topic = w.add_topic("/bench", "std_msgs/msg/String", [profile_dict("reliable", "volatile")])
        for i in range(n):
            samples = np.sin(np.arange(PAYLOAD // 8) * 1e-3 + i) + 1e-3 * rng.standard_normal(
                PAYLOAD // 8
            )
            log = t0 + i * 1_000_000
            w.write(topic, samples.tobytes(), log, log)
    return n


def timed(bag: Path, **kw: bool) -> tuple[float, int, bool]:
    t = time.perf_counter()
    info = bag_info(bag, **kw)
    return time.perf_counter() - t, info.count, not info.problems


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size-mb", type=int, default=1024)
    ap.add_argument("--dir", default=tempfile.gettempdir())
    args = ap.parse_args()
    root = Path(tempfile.mkdtemp(prefix="bench_bag_info_", dir=args.dir))
    try:
        bag = root / "big"
        t = time.perf_counter()
        n = write(bag, args.size_mb)
        size = sum(f.stat().st_size for f in bag.glob("*.mcap"))
        print(f"wrote {n} messages, {size / 2**20:.0f} MiB, in {time.perf_counter() - t:.1f} s")
        for label, kw in (
            ("info (verify every chunk)", {}),
            ("info --summary-only", {"summary_only": True}),
            ("info (verify, again)", {}),
        ):
            dt, count, ok = timed(bag, **kw)
            print(
                f"{label:28s} {dt:6.2f} s  {size / 2**20 / dt:7.0f} MiB/s  "
                f"{count} messages  {'no problems' if ok else 'PROBLEMS'}"
            )
    finally:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
