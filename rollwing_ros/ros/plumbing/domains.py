"""Which ROS domain a run, a tool or a test is on: the one a user names, else a private one.

The order, wherever a command starts ROS processes or joins a graph:

1. ``--domain N`` on its command line;
2. ``ROS_DOMAIN_ID`` in the environment (what every ROS 2 tool reads: a bridge, a command tool
   and an experiment on the same ``ROS_DOMAIN_ID`` find each other with nothing else set);
3. for a command that starts a graph of its own (the experiment, a launch file), a private
   domain drawn from the range ``ROLLWING_DOMAINS`` (``A-B``, default 1-100), so that two runs
   on one machine keep apart; for a tool that joins a graph, domain 0, as in ROS 2.

The chosen domain and where it came from are printed at start (:func:`describe`), and the
recorder writes it into the bag's metadata (``custom_data``: ``rollwing.ros_domain_id``).
A domain id is 0..232: the ids Fast DDS maps to UDP ports (the RTPS port formula with the default
port base). Anything else is a ValueError naming where it came from (one line, exit 2).
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Mapping
from dataclasses import dataclass

#: The variable naming the ROS domain ids the project may pick from, as ``A-B`` (inclusive;
#: default 1-100), so that two suites or campaigns on one machine keep apart.
DOMAINS_VARIABLE = "ROLLWING_DOMAINS"
#: ROS 2's own variable.
ROS_VARIABLE = "ROS_DOMAIN_ID"
DEFAULT_DOMAINS = (1, 100)
#: The largest domain id Fast DDS can map to ports.
MAX_DOMAIN = 232

_counter = itertools.count()


def check_domain(value: int | str, source: str) -> int:
    """``value`` as a domain id; ValueError naming ``source`` unless an integer 0..MAX_DOMAIN."""
    try:
        domain = int(str(value).strip())
    except ValueError:
        domain = -1
    if not 0 <= domain <= MAX_DOMAIN:
        raise ValueError(f"{source} {value!r}: a ROS domain id is an integer 0..{MAX_DOMAIN}")
    return domain


def domain_range(text: str | None = None, source: str = DOMAINS_VARIABLE) -> tuple[int, int]:
    """The domain range ``A-B`` from ``text`` (default: the ROLLWING_DOMAINS variable, else 1-100).

    Raises ValueError naming ``source`` (the variable, or an option such as ``--domains``) for
    anything but two integers 0 <= A <= B <= 232."""
    if text is None:
        text = os.environ.get(DOMAINS_VARIABLE, "")
    if not text.strip():
        return DEFAULT_DOMAINS
    parts = text.strip().split("-")
    try:
        lo, hi = (int(parts[0]), int(parts[-1])) if len(parts) in (1, 2) else (-1, -1)
    except ValueError:
        lo, hi = -1, -1
    if not 0 <= lo <= hi <= MAX_DOMAIN:
        raise ValueError(
            f"{source}={text!r}: expected a range A-B of ROS domain ids, "
            f"0 <= A <= B <= {MAX_DOMAIN}"
        )
    return lo, hi


def fresh_domain_id() -> int:
    """A domain id for one test or run: unique within this process (until the range wraps), spread
    by pid across processes, within ``domain_range()``."""
    lo, hi = domain_range()
    return lo + (os.getpid() * 7 + next(_counter)) % (hi - lo + 1)


@dataclass(frozen=True)
class Domain:
    """A chosen domain id and where it came from (``--domain``, ``ROS_DOMAIN_ID``, private)."""

    id: int
    source: str

    def describe(self) -> str:
        """``ROS domain 42 (ROS_DOMAIN_ID)``: the line a command prints at start."""
        return f"ROS domain {self.id} ({self.source})"


def choose_domain(
    option: int | None = None,
    private: bool = True,
    env: Mapping[str, str] | None = None,
) -> Domain:
    """The domain a command runs on (module docstring): ``option`` (``--domain``), else
    ``ROS_DOMAIN_ID``, else a fresh private one from ROLLWING_DOMAINS (``private``) or 0.

    Raises ValueError naming ``--domain`` or ``ROS_DOMAIN_ID`` for an id that is not 0..232."""
    environ = os.environ if env is None else env
    if option is not None:
        return Domain(check_domain(option, "--domain"), "--domain")
    raw = environ.get(ROS_VARIABLE, "").strip()
    if raw:
        return Domain(check_domain(raw, ROS_VARIABLE), ROS_VARIABLE)
    if private:
        return Domain(fresh_domain_id(), f"private, from {DOMAINS_VARIABLE} {range_text()}")
    return Domain(0, "the ROS default")


def range_text() -> str:
    """The domain range in force, as ``A-B``."""
    lo, hi = domain_range()
    return f"{lo}-{hi}"
