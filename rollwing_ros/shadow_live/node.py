"""The live shadow node (``rollwing-shadow --live --measured NS``): the twin beside a running rig.

Subscribes to the rig's measured topics under the namespace NS (``NS/tunnel/state``,
``NS/wing/state``, ``NS/r30a`` and ``NS/r30a/block``, ``NS/rig/description`` if the rig has one)
and runs rollwing_ros.shadow_live.core.ShadowCore on them; publishes, at the root:

    /shadow/state      rollwing_msgs/ShadowState     one per residual block (sensor QoS)
    /shadow/verdict    rollwing_msgs/ShadowVerdict   latched, on every change
    /shadow/estimate   rollwing_msgs/ShadowEstimate  latched, after every re-fit
    /shadow/margins    rollwing_msgs/ShadowMargins   once per second of sim time
    /diagnostics       a status ``shadow: NS`` (OK / WARN / ERROR with the cause), 1 Hz wall
and serves ``/shadow/reset`` (std_srvs/Trigger: clear a latched verdict).

The node converts messages to arrays and back; it holds no physics. Messages are taken without
the executor (rollwing_ros.ros.plumbing.inbox, take_message on raw subscriptions: an R30A block
is decoded from its bytes) every :data:`POLL` s of wall time. An R30A sample is predicted at once when it leads the
newest /tunnel/state by at most :data:`LEAD` s of sim time; further ahead it waits for the tunnel
(so that the twin's tunnel is the measured one there, whatever the speed-up), or for ``hold`` s
of wall time of silence on /tunnel/state. The latency of a block (from the DDS source time of
the message that brought its last sample to the publication of its residual; a block closes as
soon as its last sample is in) is counted from the twin's start on (what came before it is the
start-up's backlog) and reported in /diagnostics.

With ``stop_margin`` M > 0 (m/s) the node calls ``NS/tunnel/estop`` once when the divergence
margin under the current estimate falls below M: the rig's interlock stops the tunnel before the
rig gets there.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from rclpy.qos import QoSHistoryPolicy, QoSProfile, QoSReliabilityPolicy
from rclpy.serialization import deserialize_message
from rollwing_msgs.msg import (
    R30ABlock,
    R30AChannel,
    ShadowEstimate,
    ShadowMargins,
    ShadowState,
    ShadowVerdict,
    TunnelState,
    WingState,
)
from std_msgs.msg import String
from std_srvs.srv import Trigger

from rollwing_ros.interfaces import r30a_block
from rollwing_ros.interfaces.rig_description import DescriptionError, RigDescription
from rollwing_ros.interfaces.stamps import header_seconds, to_time
from rollwing_ros.ros.plumbing import qos
from rollwing_ros.ros.plumbing.inbox import Inbox, take_all
from rollwing_ros.shadow_live.core import BLOCK, LEVEL_NAMES, BlockResult, ShadowCore
from rollwing_ros.shadow_live.refit import Refit
from rollwing_ros.shadow_live.scales import scales_for
from rollwing_ros.shadow_live.start import origin_of, read_description, twin_setup

NODE_NAME = "rollwing_shadow"
#: Wall seconds between polls of the inboxes.
POLL = 0.002
#: Sim seconds an R30A sample may lead the newest /tunnel/state and be predicted at once (one
#: state period at 20 Hz): the twin's own tunnel law carries the airspeed that far, and a
#: correction that comes later is applied by its offset (shadow_live.twin). Further ahead, a
#: sample waits for the tunnel (up to ``hold`` wall s of silence on /tunnel/state).
LEAD = 0.05
#: Wall seconds between /diagnostics.
DIAGNOSTICS_PERIOD = 1.0
#: Wall seconds the node waits for the rig's /rig/description before it starts without one
#: (counted from the first R30A sample).
DESCRIPTION_WAIT = 1.0


@dataclass(frozen=True)
class ShadowOptions:
    measured: str
    params_file: str | None = None
    calibration: str | None = None
    hold: float = 0.1
    follow_spring: bool = False
    rigid_check: bool = True
    stop_margin: float = 0.0
    #: The rig's R30A rate (Hz), if known: the twin is built before the first sample.
    r30a_rate: float | None = None
    #: A CSV file for every block's latency at exit (wall s since the start, latency s).
    latency_log: str | None = None


def _best_effort(depth: int) -> QoSProfile:
    return QoSProfile(
        history=QoSHistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=QoSReliabilityPolicy.BEST_EFFORT,
    )


class ShadowNode(Node):
    """The live shadow (module docstring)."""

    def __init__(self, options: ShadowOptions):
        super().__init__(NODE_NAME)
        self.options = options
        ns = "/" + options.measured.strip("/") if options.measured.strip("/") else ""
        self.ns = ns or "/"
        self._tunnel = Inbox(self, TunnelState, f"{ns}/tunnel/state", _best_effort(2000))
        self._wing = Inbox(self, WingState, f"{ns}/wing/state", _best_effort(2000))
        self._r30a = Inbox(self, R30AChannel, f"{ns}/r30a", _best_effort(5000), raw=True)
        self._blocks = Inbox(self, R30ABlock, f"{ns}/r30a/block", _best_effort(2000), raw=True)
        self._desc = Inbox(self, String, f"{ns}/rig/description", qos.LATCHED)
        self.pub_state = self.create_publisher(ShadowState, "/shadow/state", qos.SENSOR)
        self.pub_verdict = self.create_publisher(ShadowVerdict, "/shadow/verdict", qos.LATCHED)
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.pub_estimate = self.create_publisher(ShadowEstimate, "/shadow/estimate", qos.LATCHED)
        self.pub_margins = self.create_publisher(ShadowMargins, "/shadow/margins", qos.RELIABLE)
        self.estop = self.create_client(Trigger, f"{ns}/tunnel/estop")
        self.refit: Refit | None = None
        self._refit_error: str | None = None
        self._noted = False
        #: Wall time the twin started; samples taken before it are the start-up's backlog and
        #: not counted in the latency.
        self.started_wall = math.inf
        self.published_fit: Any = None
        self.next_margins = 0.0
        self.stopped = False
        self.surfaces = (0.0, 0.0)
        self.rig_description: RigDescription | None = None
        self.create_service(Trigger, "/shadow/reset", self.on_reset)
        self.core: ShadowCore | None = None
        self.description: Any = None
        self.first_wall: float | None = None
        self.sample_rate: float | None = None
        # pending R30A samples: stamps (s), rate, angle, code, DDS source time and the wall time
        # it was taken (s)
        self._pending: list[tuple[np.ndarray, ...]] = []
        self._early: list[tuple[str, Any]] = []
        self.latency: list[float] = []
        self.latency_at: list[float] = []  # wall s since the twin started, of each latency
        self.bad_blocks = 0
        self.tunnel_until = -math.inf
        self._tunnel_wall = time.time()
        self.last_diag = 0.0
        self._verdict_key: tuple[int, str] | None = None
        self.get_logger().info(
            f"shadowing the rig under {self.ns} (twin: "
            + (options.params_file or "the nominal parameters")
            + ")"
        )
        self._built: tuple[Any, Any, float] | None = None  # (setup, core, rate) built ahead
        if options.r30a_rate is not None:
            self._built = self._build(None, options.r30a_rate)
        self.refit = Refit(options.params_file)  # (its process imports while nothing comes)

    # ------------------------------------------------------------------ taking
    def poll(self) -> None:
        """Take what came, feed the core, publish what it gives."""
        for msg in self._desc.take():
            if self.description is None:
                self.description = read_description(msg.data) or False
                try:
                    self.rig_description = RigDescription.from_yaml(msg.data)
                except DescriptionError:
                    self.rig_description = None
        tunnel = self._tunnel.take()
        wing = self._wing.take()
        self._take_r30a()
        if self.core is None and not self._start():
            self._early.extend(("t", m) for m in tunnel)
            self._early.extend(("w", m) for m in wing)
            return
        core = self.core
        assert core is not None
        if self._early:
            early, self._early = self._early, []
            self._feed([m for k, m in early if k == "t"], [m for k, m in early if k == "w"])
        self._feed(tunnel, wing)
        if tunnel:
            self._tunnel_wall = time.time()
        self._predict(core)
        self._estimate_and_margins(core)
        now = time.monotonic()
        if now - self.last_diag >= DIAGNOSTICS_PERIOD:
            self.last_diag = now
            self.publish_diagnostics()

    def _take_r30a(self) -> None:
        for data, info in take_all(self._r30a._sub, R30AChannel, True):
            m = deserialize_message(data, R30AChannel)
            t = header_seconds(m)
            src = info["source_timestamp"] * 1e-9
            self._pending.append(
                (
                    np.array([t]),
                    np.array([m.roll_rate]),
                    np.array([m.angle]),
                    np.array([m.adc_code], dtype=np.int64),
                    np.array([src]),
                    np.array([time.time()]),
                )
            )
            if self.sample_rate is None and m.header.stamp.sec >= 0:
                self._first_stamps = [*getattr(self, "_first_stamps", []), t]
                if len(self._first_stamps) >= 3:
                    d = float(np.median(np.diff(self._first_stamps)))
                    self.sample_rate = 1.0 / d if d > 0 else None
        for data, info in take_all(self._blocks._sub, R30ABlock, True):
            try:
                b = r30a_block.decode(data)
            except r30a_block.BlockError:
                self.bad_blocks += 1
                continue
            if len(b) == 0:
                continue
            if self.sample_rate is None and b.sample_period > 0:
                self.sample_rate = 1.0 / b.sample_period
            a = b.arrays
            n = len(b)
            self._pending.append(
                (
                    b.stamps_ns() * 1e-9,
                    np.asarray(a["roll_rate"], dtype=float),
                    np.asarray(a["angle"], dtype=float),
                    np.asarray(a["adc_code"], dtype=np.int64),
                    np.full(n, info["source_timestamp"] * 1e-9),
                    np.full(n, time.time()),
                )
            )
        if self._pending and self.first_wall is None:
            self.first_wall = time.monotonic()

    def _build(
        self, desc: Any, rate: float | None, ts: Any = None
    ) -> tuple[Any, ShadowCore, float]:
        """The twin (``ts``, or set up for the R30A at ``rate`` Hz), its scales and the core
        (origin set later)."""
        ts = ts or twin_setup(self.options.params_file, desc, rate)
        scales = scales_for(ts.twin.r30a, BLOCK, self.options.calibration)
        core = ShadowCore(
            ts.cfg,
            ts.twin,
            0.0,
            scales,
            rigid_check=self.options.rigid_check,
            follow_spring=self.options.follow_spring,
        )
        return ts, core, float(ts.twin.r30a.sample_rate)

    def _start(self) -> bool:
        """Build the core once the R30A's rate is known and the description came or is late
        (or take the one built ahead, if it was built for that R30A)."""
        if not self._pending or self.sample_rate is None:
            return False
        assert self.first_wall is not None
        if self.description is None and time.monotonic() - self.first_wall < DESCRIPTION_WAIT:
            return False
        desc = self.description or None
        ahead = self._built
        self._built = None
        setup = twin_setup(self.options.params_file, desc, self.sample_rate)
        wanted = setup.twin.r30a
        if ahead is not None and ahead[0].twin.r30a == wanted:
            ts, core, _ = ahead
        else:
            if ahead is not None:
                self.get_logger().warning(
                    f"the rig's R30A is not the one the twin was built for ahead "
                    f"({wanted.sample_rate:g} Hz against --r30a-rate {ahead[2]:g}): built again"
                )
            ts, core, _ = self._build(desc, self.sample_rate, setup)
        first = min(float(p[0][0]) for p in self._pending)
        origin = origin_of(desc, first, 1.0 / ts.twin.r30a.sample_rate)
        core.origin = origin
        scales = core.scales
        self.core = core
        self.get_logger().info(
            f"twin started: origin {origin:.6f} s ({'the rig description' if desc else 'the first sample'}), "
            f"R30A {ts.twin.r30a.sample_rate:g} Hz, scales from {scales.source}; designed "
            f"false-alarm rate {self.core.false_alarm_rate:.3g} per hour"
        )
        self.publish_verdict(force=True)
        if self.refit is None:
            self.refit = Refit(self.options.params_file)
        self.refit.start(self.rig_description)
        self.started_wall = time.time()
        return True

    def _feed(self, tunnel: list[Any], wing: list[Any]) -> None:
        core = self.core
        assert core is not None
        if tunnel:
            st = np.array([header_seconds(m) for m in tunnel])
            core.tunnel(
                st,
                np.array([m.airspeed_setpoint for m in tunnel]),
                np.array([m.airspeed for m in tunnel]),
            )
            self.tunnel_until = max(self.tunnel_until, float(st.max()))
            if self.refit is not None:
                self.refit.add(
                    "tunnel",
                    st,
                    np.array([m.airspeed_setpoint for m in tunnel]),
                    np.array([m.airspeed for m in tunnel]),
                )
        if wing:
            sw = np.array([header_seconds(m) for m in wing])
            core.wing(
                sw,
                np.array([m.eta_te for m in wing]),
                np.array([m.eta_le for m in wing]),
                np.array([m.spring_locked for m in wing]),
            )
            self.surfaces = (float(wing[-1].eta_te), float(wing[-1].eta_le))
            if self.refit is not None:
                self.refit.add(
                    "wing",
                    sw,
                    np.array([m.eta_te for m in wing]),
                    np.array([m.eta_le for m in wing]),
                    np.array([m.spring_locked for m in wing]),
                )

    def _predict(self, core: ShadowCore) -> None:
        if not self._pending:
            return
        cols = [np.concatenate(c) for c in zip(*self._pending, strict=True)]
        order = np.argsort(cols[0], kind="stable")
        t, rate, ang, code, src, taken = (c[order] for c in cols)
        ready = t <= self.tunnel_until + LEAD
        silent = time.time() - self._tunnel_wall
        if not np.all(ready) and silent > self.options.hold:
            ready[:] = True  # the tunnel is silent: go on with its last known state
        n = int(np.sum(ready))  # (t ascending: the ready ones come first)
        if n == 0:
            return
        rest = (t[n:], rate[n:], ang[n:], code[n:], src[n:], taken[n:])
        self._pending = [rest] if n < t.shape[0] else []
        blocks = core.r30a(t[:n], rate[:n], ang[:n], code[:n])
        self._publish_blocks(blocks, t[:n], src[:n], taken[:n])
        if self.refit is not None:
            self.refit.add("r30a", t[:n], rate[:n], ang[:n])

    # ------------------------------------------------------------------ publishing
    def _publish_blocks(
        self, blocks: list[BlockResult], t: np.ndarray, src: np.ndarray, taken: np.ndarray
    ) -> None:
        for b in blocks:
            m = ShadowState(
                samples=b.samples,
                airspeed=b.airspeed,
                measured_roll_rate=b.measured,
                predicted_roll_rate=b.predicted,
                residual=b.residual,
                normalised_residual=b.z,
                scale=b.scale,
                cusum_high=b.cusum_high,
                cusum_low=b.cusum_low,
                threshold=b.threshold,
                predicted_regime=b.regime,
            )
            m.header.stamp = to_time(max(b.stamp, 0.0))
            m.header.frame_id = "r30a"
            self.pub_state.publish(m)
            j = int(np.searchsorted(t, b.stamp - 1e-9))
            if j < src.shape[0] and taken[j] >= self.started_wall:
                now = time.time()
                self.latency.append(now - float(src[j]))
                self.latency_at.append(now - self.started_wall)
            self.publish_verdict(b.verdict)

    def _estimate_and_margins(self, core: ShadowCore) -> None:
        refit = self.refit
        if refit is None:
            return
        est = refit.poll()
        if refit.note and not self._noted:
            self._noted = True
            self.get_logger().warning(refit.note)
        if refit.error and refit.error != self._refit_error:
            self._refit_error = refit.error
            self.get_logger().warning(refit.error)
        if est is not None and est is not self.published_fit:
            self.published_fit = est
            m = ShadowEstimate(
                names=list(est.values),
                values=[float(v) for v in est.values.values()],
                ci95_low=[est.interval(k)[0] for k in est.values],
                ci95_high=[est.interval(k)[1] for k in est.values],
                points=est.points,
                events=est.events,
                fit_seconds=est.fit_seconds,
            )
            m.header.stamp = to_time(max(est.stamp, 0.0))
            self.pub_estimate.publish(m)
        if core.twin.time < self.next_margins:
            return
        self.next_margins = core.twin.time + 1.0
        g = refit.margins(core.airspeed, *self.surfaces)
        nan = math.nan
        mm = ShadowMargins(
            airspeed=g.airspeed,
            reversal_speed=nan if g.reversal_speed is None else g.reversal_speed,
            divergence_speed=nan if g.divergence_speed is None else g.divergence_speed,
            reversal_margin=nan if g.reversal_margin is None else g.reversal_margin,
            divergence_margin=nan if g.divergence_margin is None else g.divergence_margin,
            stop_margin=self.options.stop_margin,
        )
        mm.header.stamp = to_time(max(core.origin + core.twin.time, 0.0))
        self.pub_margins.publish(mm)
        margin = g.divergence_margin
        if (
            self.options.stop_margin > 0.0
            and margin is not None
            and margin < self.options.stop_margin
            and not self.stopped
        ):
            self.stopped = True
            why = (
                f"divergence margin {margin:.2f} m/s at {g.airspeed:.2f} m/s is below the stop "
                f"margin {self.options.stop_margin:g} m/s (divergence at {g.divergence_speed:.2f} "
                "m/s under the current estimate): emergency stop of the tunnel"
            )
            self.get_logger().error(why)
            if self.estop.service_is_ready():
                self.estop.call_async(Trigger.Request())
            else:
                self.get_logger().error(f"{self.estop.srv_name} is not there: the stop is not sent")

    def publish_verdict(self, verdict: Any = None, force: bool = False) -> None:
        """/shadow/verdict when it changed (``verdict``: the one a block closed with, else the
        core's now)."""
        core = self.core
        if core is None:
            return
        v = verdict if verdict is not None else core.verdict
        if not force and v.key() == self._verdict_key:
            return
        if v.key() != self._verdict_key and v.level > 0:
            # (one call site per severity: rclpy refuses a site whose severity changes)
            line = f"shadow {LEVEL_NAMES[v.level]} ({v.cause}): {v.message}"
            if v.level == 2:
                self.get_logger().error(line)
            else:
                self.get_logger().warning(line)
        self._verdict_key = v.key()
        m = ShadowVerdict(
            level=v.level,
            cause=v.cause,
            message=v.message,
            alarm_time=v.alarm_time,
            false_alarm_rate_per_hour=core.false_alarm_rate,
        )
        m.header.stamp = to_time(max(v.stamp, 0.0))
        self.pub_verdict.publish(m)
        self.publish_diagnostics()

    def latency_quantiles(self) -> tuple[float, float, float]:
        if not self.latency:
            return math.nan, math.nan, math.nan
        a = np.asarray(self.latency[-20000:])
        return tuple(float(np.quantile(a, q)) for q in (0.5, 0.99, 1.0))  # type: ignore[return-value]

    def publish_diagnostics(self) -> None:
        core = self.core
        st = DiagnosticStatus(name=f"shadow: {self.ns}", hardware_id="rollwing_shadow")
        if core is None:
            st.level, st.message = DiagnosticStatus.WARN, "waiting for the rig's R30A"
        else:
            v = core.verdict
            st.level = bytes([v.level])
            st.message = v.message if v.level == 0 else f"{v.cause}: {v.message}"
            p50, p99, pmax = self.latency_quantiles()
            values = {
                "cause": v.cause,
                "alarm_time": f"{v.alarm_time:.3f}",
                "blocks": str(core.blocks),
                "samples": str(core.samples),
                "unpaired": str(core.unpaired),
                "rejected": str(core.rejected),
                "late_events": str(core.twin.late_events),
                "cusum_high": f"{core.cusum.high:.3f}",
                "cusum_low": f"{core.cusum.low:.3f}",
                "threshold": f"{core.cusum.h:g}",
                "false_alarm_rate_per_hour": f"{core.false_alarm_rate:.4g}",
                "twin_time": f"{core.twin.time:.3f}",
                "latency_p50_ms": f"{1e3 * p50:.3f}",
                "latency_p99_ms": f"{1e3 * p99:.3f}",
                "latency_max_ms": f"{1e3 * pmax:.3f}",
                "bad_blocks": str(self.bad_blocks),
            }
            st.values = [KeyValue(key=k, value=val) for k, val in values.items()]
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.pub_diag.publish(arr)

    def summary(self) -> str:
        """One line: what the shadow saw and said."""
        core = self.core
        if core is None:
            return "no R30A sample came: the shadow never started"
        p50, p99, _pmax = self.latency_quantiles()
        v = core.verdict
        return (
            f"{core.samples} R30A samples in {core.blocks} blocks ({core.unpaired} unpaired, "
            f"{core.rejected} rejected, {core.twin.late_events} late tunnel/wing samples); "
            f"twin time {core.twin.time:.1f} s; latency p50 {1e3 * p50:.2f} ms, p99 "
            f"{1e3 * p99:.2f} ms; verdict {LEVEL_NAMES[v.level]}"
            + (f" ({v.cause}) from t = {v.alarm_time:.2f} s" if v.level else "")
        )

    def destroy_node(self) -> None:
        self.get_logger().info(self.summary())
        if self.options.latency_log:
            with open(self.options.latency_log, "w") as f:
                f.write("since_start_s,latency_s\n")
                for a, b in zip(self.latency_at, self.latency, strict=True):
                    f.write(f"{a:.6f},{b:.6f}\n")
        if self.refit is not None:
            self.refit.close()
        super().destroy_node()

    def on_reset(self, _req: Trigger.Request, resp: Trigger.Response) -> Trigger.Response:
        if self.core is None:
            resp.success, resp.message = False, "the shadow has not started (no R30A yet)"
            return resp
        was = self.core.verdict
        self.core.reset()
        self.publish_verdict(force=True)
        resp.success = True
        resp.message = f"verdict cleared (was {LEVEL_NAMES[was.level]} {was.cause})".strip()
        self.get_logger().info(resp.message)
        return resp


def loop(node: ShadowNode, executor: Any) -> None:
    """Poll the inboxes every POLL s; serve the services between polls."""
    from rollwing_ros.ros.plumbing.runner import PENDING

    while not PENDING:
        # a signal inside take_message surfaces as RuntimeError or TypeError: run_node takes it
        # as the stop it was
        node.poll()
        executor.spin_once(timeout_sec=POLL)
