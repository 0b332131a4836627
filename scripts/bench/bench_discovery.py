"""Benchmark of DDS discovery between the project's processes (prints figures; not a test).

Processes on one fresh domain (localhost discovery) create their node at the experiment's offsets
(by default 0, 1.3, 1.7 and 2.0 s: the experiment's own node, the recorder, the sweep, the twin);
the last one publishes /probe, the others look for it every 10 ms. Printed per observer: how long
after the publisher's creation it first saw /probe (median and max over the trials), with the
project's Fast DDS profile (rollwing_ros.ros.plumbing.discovery) and without it (Fast DDS's defaults).

Usage: python scripts/bench/bench_discovery.py [--trials N] [--offsets 0,1.3,1.7,2.0]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from timing import figure

from rollwing_ros.ros.plumbing.discovery import PROFILE, PROFILE_ENV
from rollwing_ros.ros.plumbing.graph import fresh_domain_id
from rollwing_ros.ros.plumbing.launch import ros_env

#: One participant: create the node at ``start`` (epoch s), publish /probe or look for it.
CHILD = """
import json, sys, time
import rclpy
from std_msgs.msg import String
role, start, end = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
time.sleep(max(start - time.time(), 0.0))
rclpy.init()
node = rclpy.create_node("probe_" + role)
created, seen = time.time(), None
if role == "pub":
    node.create_publisher(String, "probe", 10)
while time.time() < end:
    if role == "sub" and seen is None and node.count_publishers("/probe") > 0:
        seen = time.time()
    time.sleep(0.01)
print(json.dumps({"role": role, "created": created, "seen": seen}))
"""
#: Fast DDS's defaults, as a profile file (so that the project's is not set).
PLAIN = """<?xml version="1.0" encoding="UTF-8"?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="plain" is_default_profile="true"><rtps></rtps></participant>
</profiles>
"""


def trial(offsets: list[float], profile: Path, hold: float = 4.0) -> list[float]:
    """The delays (s) of the observers in one trial on a fresh domain."""
    env = ros_env(fresh_domain_id(), {PROFILE_ENV: str(profile)})
    start = time.time() + 2.5  # (the processes' imports)
    end = start + offsets[-1] + hold
    roles = ["sub"] * (len(offsets) - 1) + ["pub"]
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", CHILD, role, str(start + dt), str(end)],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
        )
        for role, dt in zip(roles, offsets, strict=True)
    ]
    out = [
        json.loads(p.communicate(timeout=end - time.time() + 30)[0].splitlines()[-1]) for p in procs
    ]
    created = out[-1]["created"]
    return [(r["seen"] - created) if r["seen"] else float("inf") for r in out[:-1]]


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--trials", type=int, default=8)
    ap.add_argument("--offsets", default="0,1.3,1.7,2.0", help="creation times (s); last publishes")
    args = ap.parse_args()
    offsets = [float(x) for x in args.offsets.split(",")]
    if args.trials < 1 or len(offsets) < 2 or offsets != sorted(offsets):
        ap.error("--trials >= 1 and at least two increasing --offsets")
    with tempfile.TemporaryDirectory() as d:
        plain = Path(d) / "plain.xml"
        plain.write_text(PLAIN)
        for name, profile in (("without the profile", plain), ("with the profile", PROFILE)):
            runs = [trial(offsets, profile) for _ in range(args.trials)]
            parts = []
            for k in range(len(offsets) - 1):
                ms = sorted(1e3 * r[k] for r in runs)
                parts.append(
                    f"created at {offsets[k]:g} s: median {statistics.median(ms):.0f} ms, "
                    f"max {ms[-1]:.0f} ms, {sum(m > 500 for m in ms)} over 0.5 s"
                )
            figure(
                f"discovery {name}, {args.trials} trials, publisher created at {offsets[-1]:g} s; "
                "observers " + "; ".join(parts)
            )


if __name__ == "__main__":
    main()
