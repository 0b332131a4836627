"""Credit-based flow control between the twin and the readers that ask for lossless delivery.

The twin runs as fast as its slowest such reader takes its R30A stream, not at a rate tuned to
one machine. A reader (the recorder, the sweep controller) publishes a
rollwing_msgs/FlowCredit on ``/flow/credit`` as it takes samples: the acquisition stamp of the
newest R30A sample it has (from /r30a or the last sample of a /r30a/block). The twin
(:class:`CreditGate`) keeps at most its window of sim time of samples published ahead of the
slowest reader's credit, and waits (still taking commands and serving its services) while it is
that far ahead. Nobody asking means nobody waited for: the twin runs unpaced.

What the window bounds is what DDS holds unacknowledged for a reader, so it must stay below the
reliable history depth of the stream (rollwing_ros.ros.plumbing.qos.SENSOR_RELIABLE): the twin caps it at
:data:`MAX_WINDOW_MESSAGES` messages (a thousand per-sample messages is one second at 1 kHz; the
same second in 20 ms blocks is fifty).

Liveness: a reader only holds the twin back once it has taken a sample (its first credit may come
after the twin has run ahead: it then catches up with what DDS delivers). A reader whose credit has
not advanced for ``timeout`` wall seconds while the twin waits for it is let go with a logged
error (it has stalled or died without saying so; what it misses it counts as lost itself), and is
followed again when its credit next advances. A reader that stops says so (``final``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from rclpy.node import Node
from rclpy.qos import QoSProfile, QoSReliabilityPolicy
from rollwing_msgs.msg import FlowCredit

from rollwing_ros.interfaces.r30a_block import BlockError, last_stamp_ns
from rollwing_ros.interfaces.stamps import ns_to_time
from rollwing_ros.ros.plumbing.inbox import Inbox

TOPIC = "flow/credit"
#: Credits are few and each matters (reliable); a burst between two polls of the twin fits.
QOS = QoSProfile(depth=1000, reliability=QoSReliabilityPolicy.RELIABLE)
#: The R30A topics a credit counts, and how to read the newest sample's stamp from their bytes.
R30A_TOPICS = ("/r30a", "/r30a/block")
#: The most messages the window may hold (half the reliable history depth of the sensor streams).
MAX_WINDOW_MESSAGES = 1000
#: Wall seconds between two credits of a reader while its progress advances. A window of a second
#: of sim time lasts 10 ms of wall time at 100 times real time: five credits. At 5 ms the twin
#: waited twice as long for its readers in the main job and recorded about 10 % slower
#: (docs/benchmarks/bench_main_job.txt); a credit costs each side tens of microseconds.
CREDIT_PERIOD = 0.002


def newest_stamp_ns(topic: str, data: bytes) -> int | None:
    """The acquisition stamp (ns) of the newest sample in a serialised /r30a or /r30a/block
    message; None for another topic or bytes that are not one."""
    if len(data) < 12:
        return None
    try:
        if topic.endswith("/r30a"):
            return int.from_bytes(data[4:8], "little", signed=True) * 10**9 + int.from_bytes(
                data[8:12], "little"
            )
        if topic.endswith("/r30a/block"):
            return last_stamp_ns(data)
    except (BlockError, ValueError):
        return None
    return None


@dataclass
class _Reader:
    stamp_ns: int
    advanced: float  # wall time (monotonic) the credit last advanced
    let_go: bool = False


class CreditGate:
    """The twin's side: who asks for lossless delivery, and whether the twin must wait."""

    def __init__(
        self,
        owner: Node,
        window: float,
        timeout: float,
        log: Callable[[str], None],
        clock: Callable[[], float] = time.monotonic,
    ):
        self.window_ns = round(window * 1e9)
        self.timeout = timeout
        self.log = log
        self.clock = clock
        self.readers: dict[str, _Reader] = {}
        self.waited = 0.0  # wall s spent waiting, for the diagnostics
        self._inbox = Inbox(owner, FlowCredit, TOPIC, QOS)

    def take(self) -> None:
        """Apply every credit that has arrived."""
        now = self.clock()
        for msg in self._inbox.take():
            self.credit(msg.reader, msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec, now)
            if msg.final:
                self.readers.pop(msg.reader, None)

    def credit(self, reader: str, stamp_ns: int, now: float) -> None:
        r = self.readers.get(reader)
        if r is None:
            self.readers[reader] = _Reader(stamp_ns, now)
        elif stamp_ns > r.stamp_ns:
            if r.let_go:
                self.log(f"flow control: {reader} takes samples again; the twin follows it")
            r.stamp_ns, r.advanced, r.let_go = stamp_ns, now, False

    def ahead_of(self, published_ns: int, message_period_ns: int) -> str | None:
        """The reader the twin must wait for, having published up to ``published_ns`` in
        messages ``message_period_ns`` apart; None if it may go on."""
        window = min(self.window_ns, MAX_WINDOW_MESSAGES * max(message_period_ns, 1))
        now = self.clock()
        slowest: tuple[int, str] | None = None
        for name, r in self.readers.items():
            if r.let_go or r.stamp_ns <= 0:
                continue
            if published_ns - r.stamp_ns <= window:
                continue
            if now - r.advanced > self.timeout:
                r.let_go = True
                self.log(
                    f"flow control: {name} has taken nothing for {self.timeout:g} s of wall time "
                    f"({(published_ns - r.stamp_ns) / 1e9:.3f} s of sim time behind): no longer "
                    "waited for"
                )
                continue
            if slowest is None or r.stamp_ns < slowest[0]:
                slowest = (r.stamp_ns, name)
        return None if slowest is None else slowest[1]

    def destroy(self) -> None:
        self._inbox.destroy()


class CreditSender:
    """A reader's side: report the newest R30A stamp taken, at most every CREDIT_PERIOD s."""

    def __init__(self, owner: Node, reader: str | None = None):
        self.reader = reader or owner.get_name()
        self.newest_ns = 0
        self._sent_ns = 0
        self._next = 0.0
        self._pub = owner.create_publisher(FlowCredit, TOPIC, QOS)

    def took(self, stamp_ns: int) -> None:
        if stamp_ns > self.newest_ns:
            self.newest_ns = stamp_ns

    def took_bytes(self, topic: str, data: bytes) -> None:
        stamp = newest_stamp_ns(topic, data)
        if stamp is not None:
            self.took(stamp)

    def send(self, now: float | None = None) -> None:
        """Publish a credit if the progress advanced and CREDIT_PERIOD has passed."""
        now = time.monotonic() if now is None else now
        if self.newest_ns <= self._sent_ns or now < self._next:
            return
        self._publish(False)
        self._sent_ns, self._next = self.newest_ns, now + CREDIT_PERIOD

    def final(self) -> None:
        """The reader stops: the twin no longer waits for it."""
        self._publish(True)

    def _publish(self, final: bool) -> None:
        msg = FlowCredit(reader=self.reader, final=final)
        msg.header.stamp = ns_to_time(self.newest_ns)
        self._pub.publish(msg)
