"""pytest-xdist workers (scripts/test.sh runs two): each takes its own share of the ROS domain
range ROLLWING_DOMAINS, so that two tests running at once are never on one domain
(tests/conftest.py applies it when the worker starts)."""

from __future__ import annotations

import os
from collections.abc import Mapping


def worker_share(lo: int, hi: int, worker: int, workers: int) -> tuple[int, int]:
    """The ``worker``-th of ``workers`` equal, disjoint shares of the domains lo..hi (the last
    id or ids left over go unused); ValueError when the range has fewer ids than workers."""
    size = (hi - lo + 1) // max(workers, 1)
    if size < 1 or not 0 <= worker < workers:
        raise ValueError(f"domains {lo}-{hi} cannot be shared among {workers} workers")
    return lo + worker * size, lo + (worker + 1) * size - 1


def this_worker(env: Mapping[str, str] | None = None) -> tuple[int, int] | None:
    """(index, count) of this pytest-xdist worker (gw0, gw1, ...), or None outside one."""
    environ = os.environ if env is None else env
    name = environ.get("PYTEST_XDIST_WORKER", "")
    if not name.startswith("gw"):
        return None
    return int(name[2:]), int(environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))
