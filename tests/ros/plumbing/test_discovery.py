"""The project's Fast DDS participant profile (rollwing_ros.ros.plumbing.discovery): every process gets it,
Fast DDS reads it, and an older participant sees a newer one's topics at once, not at its next
announcement seconds later."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from rollwing_ros.ros.plumbing.discovery import PROFILE, PROFILE_ENV, use_fast_discovery
from rollwing_ros.ros.plumbing.graph import Graph, fresh_domain_id
from rollwing_ros.ros.plumbing.launch import ros_env

pytestmark = pytest.mark.ros

#: A participant that creates a node and a publisher on /probe, says when, and lingers.
PUBLISHER = """
import sys, time
import rclpy
from std_msgs.msg import String
rclpy.init()
node = rclpy.create_node("probe")
node.create_publisher(String, "probe", 10)
print(time.time(), flush=True)
time.sleep(float(sys.argv[1]))
"""


def test_every_child_gets_the_profile_and_a_profile_of_the_users_own_is_kept(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    assert PROFILE.is_file()
    monkeypatch.delenv(PROFILE_ENV, raising=False)
    assert ros_env(7)[PROFILE_ENV] == str(PROFILE)
    monkeypatch.setenv(PROFILE_ENV, "/etc/my_profiles.xml")
    assert ros_env(7)[PROFILE_ENV] == "/etc/my_profiles.xml"
    env: dict[str, str] = {}
    use_fast_discovery(env)
    assert env == {PROFILE_ENV: str(PROFILE)}


def _start_publisher(domain: int, profile: Path, linger: float = 0.5) -> subprocess.Popen[str]:
    env = ros_env(domain, {PROFILE_ENV: str(profile)})
    return subprocess.Popen(
        [sys.executable, "-c", PUBLISHER, str(linger)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _created(p: subprocess.Popen[str]) -> float:
    """When the publisher's node and publisher were created (its first line that is a number)."""
    assert p.stdout is not None
    for line in p.stdout:
        try:
            return float(line)
        except ValueError:
            continue  # (Fast DDS logs on stdout)
    raise AssertionError(p.stderr.read() if p.stderr is not None else "no output")


def test_fast_dds_reads_the_profile_and_would_say_if_it_could_not(tmp_path: Path) -> None:
    """Fast DDS 2.14 ignores a whole profile with an element it does not know, and says so in its
    log (XMLPARSER, on stdout): the project's profile draws no such complaint; the same profile
    with the element spelled as in Fast DDS 3.x does."""
    broken = tmp_path / "broken.xml"
    broken.write_text(
        PROFILE.read_text()
        .replace("<leaseAnnouncement>", "<leaseDuration_announcementperiod>")
        .replace("</leaseAnnouncement>", "</leaseDuration_announcementperiod>")
    )
    outputs = {}
    for name, profile in (("ours", PROFILE), ("broken", broken)):
        p = _start_publisher(fresh_domain_id(), profile)
        out, err = p.communicate(timeout=60)
        assert p.returncode == 0, err
        outputs[name] = out + err
    assert "XMLPARSER" not in outputs["ours"], outputs["ours"]
    assert "XMLPARSER" in outputs["broken"], outputs["broken"]


def test_an_older_participant_sees_a_newer_ones_topics_at_once() -> None:
    """Three observers, each on its own domain, are created 4 s before a publisher joins it (past
    their first second of frequent announcements, as the recorder is when the twin comes up).
    Without the profile an observer's answer to the newcomer was sometimes lost and it saw /probe
    only at its next announcement, about 2 s after the publisher's creation here (one observer in
    three, in two runs of three); with it, within a few hundred milliseconds. Every observer must
    see it within 1.5 s."""
    domains = [fresh_domain_id() for _ in range(3)]
    graphs = [Graph(d) for d in domains]
    try:
        time.sleep(4.0)
        pubs = [_start_publisher(d, PROFILE, linger=8.0) for d in domains]
        created = [_created(p) for p in pubs]
        seen: dict[int, float] = {}
        t_end = time.monotonic() + 6.0
        while len(seen) < 3 and time.monotonic() < t_end:
            for k, g in enumerate(graphs):
                if k not in seen and g.node.count_publishers("/probe") > 0:
                    seen[k] = time.time()
            time.sleep(0.005)
        for p in pubs:
            p.kill()
            p.wait(timeout=10)
    finally:
        for g in graphs:
            g.close()
    delays = [seen.get(k, float("inf")) - created[k] for k in range(3)]
    print(f"\ndiscovery of a newer participant: {', '.join(f'{d:.3f}' for d in delays)} s")
    assert max(delays) < 1.5, delays
