"""Soak benchmark: the memory of every long-running process beside a fast twin (prints figures;
not a test).

Starts, each a separate process in a private domain: the twin (own clock, as fast as it goes,
time_scale 0), a manual command tool holding the tunnel at 15 m/s (``rollwing_ros.command --name
holder tunnel 15``: it receives every /tunnel/state and /wing/state the twin sends, thousands a
second of wall time) and the gearing node (claims the surfaces, commands them from each tunnel
state). After a warm-up it takes each process's resident set size (VmRSS from /proc), waits
``--seconds`` (120 by default) and takes it again. Issue 26: the command tool kept every state it
received (201.7 -> 327.1 MB in 120 s); every process must stay flat within 10 MB.

Usage: python scripts/bench/bench_soak.py [--seconds S] [--warmup S]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rollwing_ros.ros.plumbing.graph import fresh_domain_id
from rollwing_ros.ros.plumbing.launch import NodeProcess, NodeSpec, ros_env

#: The largest growth of a process's RSS over the soak that counts as flat, MB.
FLAT_MB = 10.0


def rss_mb(pid: int) -> float:
    """Resident set size of process ``pid``, MB (from /proc/PID/status)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError(f"no VmRSS for pid {pid}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=120.0, help="soak duration, s")
    ap.add_argument("--warmup", type=float, default=20.0, help="before the first figures, s")
    args = ap.parse_args()
    domain = fresh_domain_id()
    logs = Path(tempfile.mkdtemp(prefix="bench_soak_"))
    twin = NodeProcess(
        NodeSpec(
            "rollwing_ros.sim_node",
            parameters={"own_clock": True, "time_scale": 0.0, "reliable_sensors": False},
        ),
        domain_id=domain,
        log_path=str(logs / "sim.log"),
    ).start()
    gearing = NodeProcess(
        NodeSpec("rollwing_ros.gearing_node"), domain_id=domain, log_path=str(logs / "gear.log")
    ).start()
    tool_log = (logs / "command.log").open("w")
    tool = subprocess.Popen(
        [sys.executable, "-m", "rollwing_ros.command", "--name", "holder", "tunnel", "15"],
        env=ros_env(domain),
        stdout=tool_log,
        stderr=subprocess.STDOUT,
    )
    assert twin.proc is not None and gearing.proc is not None
    procs = {"twin (sim_node)": twin.proc, "gearing node": gearing.proc, "command tool": tool}
    try:
        time.sleep(args.warmup)
        dead = [name for name, p in procs.items() if p.poll() is not None]
        if dead:
            print(f"bench_soak: not running after the warm-up: {', '.join(dead)} (logs: {logs})")
            return 1
        start = {name: rss_mb(p.pid) for name, p in procs.items()}
        t0 = time.monotonic()
        time.sleep(args.seconds)
        end = {name: rss_mb(p.pid) for name, p in procs.items() if p.poll() is None}
        took = time.monotonic() - t0
    finally:
        tool.terminate()
        tool.wait(timeout=10)
        tool_log.close()
        gearing.stop()
        twin.stop()
    sim_log = (logs / "sim.log").read_text()
    print(
        f"soak: {took:.0f} s beside a twin at time_scale 0 (own clock; warm-up {args.warmup:g} "
        f"s), domain {domain}"
    )
    print(f"{'process':<18} {'RSS start MB':>12} {'RSS end MB':>11} {'growth MB':>10}")
    flat = True
    for name in procs:
        if name not in end:
            print(f"{name:<18} {start[name]:>12.1f} {'(exited)':>11}")
            flat = False
            continue
        growth = end[name] - start[name]
        flat = flat and growth <= FLAT_MB
        print(f"{name:<18} {start[name]:>12.1f} {end[name]:>11.1f} {growth:>+10.1f}")
    print(f"flat within {FLAT_MB:g} MB: {'yes' if flat else 'NO'}")
    if "taking commands" not in sim_log:
        print("(the twin never took commands: the figures are of an idle graph)")
        return 1
    return 0 if flat else 1


if __name__ == "__main__":
    sys.exit(main())
