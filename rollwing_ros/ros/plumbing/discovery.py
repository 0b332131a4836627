"""Discovery between the project's processes without a 3.5 s wait: a Fast DDS participant profile.

What it mends (scripts/bench/bench_discovery.py, docs/benchmarks/bench_discovery.txt): of
processes on one host, one created before another often saw the newer one's topics only about
3.5 s after its own creation, not within milliseconds. A new participant announces itself
(DATA(p)) at once, then 5 times 100 ms apart, then every 3 s. An older participant answers a
newcomer's first announcement only, and in Fast DDS 2.14 that answer can arrive before the
newcomer has registered its receivers (it sends its first announcement first) and is dropped;
nothing repairs it until the older one's next periodic announcement. In many main jobs the
recorder saw the twin's topics 1.2-2.4 s after the twin was up.

The profile (:data:`PROFILE`, ``fast_discovery.xml``) announces every 100 ms for the first 5 s
and every 0.5 s afterwards, so that a lost answer is made up within 100 ms at start-up and within
half a second for a process that joins later (observers created up to 2 s before a publisher saw
it within 8-11 ms median and 0.34 s at most, against 1.2 s median and 2.7 s at most without).
Discovery stays where ROS_AUTOMATIC_DISCOVERY_RANGE puts it (rmw_fastrtps applies it on top of
the profile): domains stay apart, LOCALHOST stays on the host. The cost is a few hundred small
localhost packets a second per domain (an idle participant: 30 ms of CPU in 8 s, against 10 ms).

Fast DDS 2.14 reads the default profile from FASTRTPS_DEFAULT_PROFILES_FILE (not 3.x's
FASTDDS_DEFAULT_PROFILES_FILE, which it ignores) when a process creates its first participant: so
every process initialises rclpy through :func:`rclpy_init`, which sets it first, and child
processes inherit it (rollwing_ros.ros.plumbing.launch.ros_env). A profile file of the user's own is left
alone.
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping
from pathlib import Path
from typing import Any

#: The variable Fast DDS 2.x reads its default profiles file from.
PROFILE_ENV = "FASTRTPS_DEFAULT_PROFILES_FILE"
#: The project's profile.
PROFILE = Path(__file__).with_name("fast_discovery.xml")


def use_fast_discovery(env: MutableMapping[str, str] | None = None) -> None:
    """Point Fast DDS at :data:`PROFILE` in ``env`` (this process's environment by default), unless
    a profiles file is set there already. Call it before the process's first rclpy.init."""
    target = os.environ if env is None else env
    target.setdefault(PROFILE_ENV, str(PROFILE))


def rclpy_init(**kwargs: Any) -> None:
    """``rclpy.init(**kwargs)`` with the project's profile set first (:func:`use_fast_discovery`)."""
    import rclpy

    use_fast_discovery()
    rclpy.init(**kwargs)
