"""The re-identification beside the shadow, in a process of its own: a fit takes 10-50 ms (seconds
while few points make it ill-posed, rollwing_ros.shadow_live.estimate), and the residuals must not
wait for it (in a thread of the same process its numpy and Python work held the interpreter's
lock: the residuals' latency went to 1.2-1.6 s at p99 at 50 times real time).

The shadow hands the measured columns to :meth:`Refit.add` as they come (a pipe); the worker
appends them to its rollwing_ros.shadow_live.estimate.OnlineEstimate and calls ``update()``;
:meth:`Refit.poll` takes the estimates it sends back. Fits that
fall behind are not queued one per plateau: each update fits on every point settled so far, and
at most one fit starts per :data:`FIT_PERIOD` s of wall time (at 50 times real time a point
settles every 0.1 s of wall time; a fit every time would take the residuals' core).
Margins (rollwing_ros.shadow_live.margins) are evaluated at the newest estimate, or at the
start's values before there is one.
"""

from __future__ import annotations

import queue
import threading
import time
from typing import Any

from rollwing_ros.ros.jobs.calibrate_job import CalibrationInputError
from rollwing_ros.shadow_live.estimate import Estimate, OnlineEstimate
from rollwing_ros.shadow_live.margins import MarginModel, Margins

#: Least wall time between the starts of two fits, s.
FIT_PERIOD = 0.5


def online_estimate(description: Any, params_file: str | None) -> tuple[OnlineEstimate, str]:
    """The estimate calibrate would start for this rig: with its description checked as
    calibrate checks a bag's; one that calibrate would refuse (a parameter the fit does not
    take, recorded with another value: a fault schedule, say) is left out, and the note says so."""
    try:
        return OnlineEstimate.for_description(description, params_file=params_file), ""
    except CalibrationInputError as err:
        if description is None:
            raise
        est = OnlineEstimate.for_description(None, params_file=params_file)
        return est, f"the rig description is not used for the estimate ({err})"


def _serve(conn: Any, params_file: str | None) -> None:
    """The worker process: the rig's description, then columns in, estimates out, until told
    to stop. A Ctrl-C (to the process group) is the node's to handle: it closes the pipe, and
    the worker ends on that."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        kind, description = conn.recv()
    except EOFError:
        return
    if kind != "start":
        return
    est, note = online_estimate(description, params_file)
    if note:
        conn.send(("note", note))
    add: dict[str, Any] = {"tunnel": est.add_tunnel, "r30a": est.add_r30a, "wing": est.add_wing}
    last: Estimate | None = None
    last_fit = -FIT_PERIOD
    final = False
    pending = False
    while True:
        timeout = max(last_fit + FIT_PERIOD - time.monotonic(), 0.0) if pending else None
        if conn.poll(timeout):
            while conn.poll():
                try:
                    kind, cols = conn.recv()
                except EOFError:
                    return
                if kind == "stop":
                    return
                if kind == "final":
                    final = True
                else:
                    add[kind](*cols)
                pending = True
            if time.monotonic() - last_fit < FIT_PERIOD and not final:
                continue
        if not pending:
            continue
        last_fit = time.monotonic()
        pending = False
        try:
            got = est.update(final=final)
        except (ValueError, ArithmeticError) as err:  # a fit that fails says so
            conn.send(("error", f"re-fit failed: {err}"))
            continue
        final = False
        if got is not None and got is not last:
            last = got
            conn.send(("estimate", got))


class Refit:
    """The estimate, fitted in a worker process (module docstring)."""

    def __init__(self, params_file: str | None, top_speed: float | None = None):
        """Start the worker (its imports take a few seconds: before the rig's data comes);
        :meth:`start` tells it the rig's description."""
        import multiprocessing

        self.params_file = params_file
        self.estimate, _ = online_estimate(None, params_file)
        self.margin_model = MarginModel.of(self.estimate.start, None, top_speed)
        self.latest: Estimate | None = None
        self.error: str | None = None
        self.note = ""
        self.fits = 0
        ctx = multiprocessing.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(target=_serve, args=(child, params_file), daemon=True)
        self._proc.start()
        self._outbox: queue.SimpleQueue[Any] = queue.SimpleQueue()
        #: The pipe broke (the worker is gone): what would be sent is dropped, not queued.
        self._gone = False
        self._thread = threading.Thread(target=self._sender, name="refit-sender", daemon=True)
        self._thread.start()
        # the first margins build the stick model's caches (about a second): now, not when the
        # first residuals are waiting
        self.margins(0.0, 0.0, 0.0)

    def start(self, description: Any) -> None:
        """Fit as calibrate would for a rig with this description (None: the configuration;
        one calibrate would refuse is left out, and :attr:`note` says so once the worker has)."""
        self._send(("start", description))

    def _send(self, item: Any) -> None:
        """Hand ``item`` to the sender thread: a write to the pipe blocks while the worker does
        not read (its imports at start, a long fit), and the residuals must not wait for it;
        dropped once the worker is gone (nothing would take it)."""
        if not self._gone:
            self._outbox.put(item)

    def _sender(self) -> None:
        while True:
            item = self._outbox.get()
            try:
                self._conn.send(item)
            except (BrokenPipeError, OSError):
                self.error = "the re-fit process is gone"
                self._gone = True
                return
            if item[0] == "stop":
                return

    def add(self, kind: str, *columns: Any) -> None:
        """Columns of ``tunnel``, ``r30a`` or ``wing`` (OnlineEstimate.add_*'s arguments)."""
        self._send((kind, columns))

    def finish(self) -> None:
        """Fit once more with the last plateau taken as ended (the end of a run)."""
        self.add("final")

    def poll(self) -> Estimate | None:
        """Take what the worker sent; the newest estimate."""
        try:
            while self._conn.poll():
                kind, value = self._conn.recv()
                if kind == "estimate":
                    self.latest = value
                    self.fits += 1
                elif kind == "note":
                    self.note = value
                else:
                    self.error = value
        except (EOFError, OSError):
            self.error = "the re-fit process is gone"
            self._gone = True
        return self.latest

    def close(self, timeout: float = 5.0) -> None:
        self._send(("stop", ()))
        self._thread.join(timeout)
        self._proc.join(timeout)
        if self._proc.is_alive():
            self._proc.terminate()

    def margins(self, airspeed: float, eta_te: float, eta_le: float) -> Margins:
        """Margins at the newest estimate (or the start's values)."""
        latest = self.latest
        if latest is not None:
            return self.margin_model.for_estimate(latest, airspeed, eta_te, eta_le)
        return self.margin_model.margins(self.estimate.theta0, airspeed, eta_te, eta_le)
