"""The twin on ROS 2: ``python -m rollwing_ros.sim_node [--ros-args -p name:=value --params-file F]``.

Subscribes  /tunnel/command   rollwing_msgs/TunnelCommand   (reliable, a queue of 10,000)
            /surfaces/command rollwing_msgs/SurfaceCommand  (reliable, a queue of 10,000)
Publishes   /r30a             rollwing_msgs/R30AChannel     (sensor data QoS, at the R30A rate)
            /r30a/block       rollwing_msgs/R30ABlock       (the same samples a chunk at a time,
                                                             instead of /r30a: r30a_stream)
            /tunnel/state     rollwing_msgs/TunnelState     (sensor QoS as /r30a, state_rate)
            /wing/state       rollwing_msgs/WingState       (sensor data QoS, state_rate; the truth)
            /diagnostics      diagnostic_msgs/DiagnosticArray
            /clock            rosgraph_msgs/Clock           (when own_clock is true)
            /safety/status    rollwing_msgs/SafetyStatus    (latched)
            /flow/credit      rollwing_msgs/FlowCredit      (readers' progress: flow control)
Services    /sim/reset        std_srvs/Trigger
            /sim/lock_spring  std_srvs/SetBool              (true: rigid, false: flexible)
            /tunnel/estop, /tunnel/reset, /tunnel/claim     (rollwing_ros.ros.nodes.safety_services)

A thin adapter: the rig (rollwing_ros.rig) does all the physics and its interlock
(rollwing_ros.rig.safety) all the safety logic; the node converts messages and parameters, owns
time and QoS, and rejects bad commands with a logged reason. Every command that reaches it is
applied, or rejected and counted; a gap in a controller's sequence numbers is counted as dropped.
Faster than real time it runs as fast as its slowest lossless reader takes the R30A stream
(credit-based flow control, rollwing_ros.ros.plumbing.flow) and, with ``r30a_stream:=auto``, publishes the
stream as blocks (rollwing_ros.interfaces.r30a_block): per-sample /r30a stays the form at
time_scale 1, as a live transducer channel is.
Scheduled faults (the ``faults.*`` parameters, rollwing_ros.rig.faults: the spring locking
uncommanded, the R30A's code sticking, its reading jumping, its noise changing; each at a time in
s since the rig's reset, 0: off) take effect between chunks: a chunk ends at the first step
boundary at or after the next fault's time, the fault is applied then, once, and logged with its
sim time; a spring lock also publishes /wing/state at once. /rig/description records the schedule
with the other rig parameters, and /sim/reset makes the faults due again after the reset.
An unknown parameter at start-up is an error that names the nearest valid one. Started by the
experiment (rollwing_ros.ros.plumbing.supervision), it runs the tunnel down and exits when the experiment
dies. A second twin on a domain that has one refuses to run.
"""

from __future__ import annotations

import difflib
import math
import sys
import time
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import SetParametersResult
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rollwing_msgs.msg import (
    R30ABlock,
    R30AChannel,
    SurfaceCommand,
    TunnelCommand,
    TunnelState,
    WingState,
)
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger

from rollwing_ros.aeroelastic.config import ConfigError, load_config
from rollwing_ros.interfaces import r30a_block
from rollwing_ros.interfaces.rig_description import RigDescription
from rollwing_ros.interfaces.rig_states import (
    TUNNEL_FIELDS,
    WING_FIELDS,
    tunnel_values,
    wing_values,
)
from rollwing_ros.interfaces.stamps import sec_nanosec, to_time
from rollwing_ros.rig.faults import SPRING_LOCK, FaultInjector
from rollwing_ros.rig.rig import CommandRejected, Rig
from rollwing_ros.rig.safety import (
    STATE_ESTOP,
    STATE_NAMES,
    STATE_WATCHDOG,
    Interlock,
    in_sender_order,
)
from rollwing_ros.rig.twin_config import twin_from_dict
from rollwing_ros.rig.warm import compile_kernels
from rollwing_ros.ros.nodes import rig_params
from rollwing_ros.ros.nodes.safety_services import DuplicateTwin, SafetyServices
from rollwing_ros.ros.plumbing import qos
from rollwing_ros.ros.plumbing.cdr_batch import R30ACdr
from rollwing_ros.ros.plumbing.cdr_fixed import FixedCdr
from rollwing_ros.ros.plumbing.flow import CreditGate
from rollwing_ros.ros.plumbing.inbox import Inbox
from rollwing_ros.ros.plumbing.node_cli import NodeCli, Section
from rollwing_ros.ros.plumbing.node_params import declare
from rollwing_ros.ros.plumbing.runner import run_node
from rollwing_ros.ros.plumbing.supervision import ParentWatch

#: How long (wall s) a new twin looks for an older one on its domain before it takes commands,
#: and how long at most while it sees another status publisher whose status has not arrived
#: (from the node's creation: the search overlaps the build of the rig). Until then it keeps real
#: time whatever its time_scale (SimNode.pace_scale).
DUPLICATE_CHECK = 1.5
DUPLICATE_WAIT = 6.0


NODE_NAME = "rollwing_sim"
#: The forms of the R30A stream (parameter r30a_stream).
R30A_STREAMS = ("auto", "samples", "blocks")


def parameter_sections() -> list[Section]:
    """The node's parameters as it declares them: its own, then the rig's with the defaults of
    the default rig configuration (the ``config`` parameter's default)."""
    config = next(p.default for p in rig_params.NODE_PARAMS if p.name == "config")
    cfg = load_config(config)
    twin = twin_from_dict(cfg.extra.get("twin"))
    return [
        ("parameters of the node", rig_params.NODE_PARAMS),
        (
            f"parameters of the rig (defaults: rollwing_ros/config/{config}.yaml)",
            rig_params.rig_node_params(cfg, twin),
        ),
    ]


CLI = NodeCli(
    NODE_NAME,
    "rollwing_ros.sim_node",
    "The digital twin of the wind-tunnel rolling-wing model (node rollwing_sim): it runs the "
    "rig (tunnel, wing, friction, the R30A channel and the interlock) and publishes /r30a (or "
    "/r30a/block faster than real time), "
    "/tunnel/state, /wing/state, /safety/status, /diagnostics and, with own_clock, /clock; it "
    "takes /tunnel/command and /surfaces/command and serves /sim/reset, /sim/lock_spring and "
    "the tunnel's estop, reset and claim services. Every rig parameter defaults to the rig "
    "configuration; an unknown parameter at start-up is an error.",
    parameter_sections,
)


class SimNode(Node):
    """The digital twin of the tunnel rig."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME, automatically_declare_parameters_from_overrides=False)
        # the search for an older twin counts from here: DDS discovery runs while the rig builds
        self.started = time.monotonic()
        node_values = declare(self, rig_params.NODE_PARAMS)
        cfg = load_config(node_values["config"])
        twin = twin_from_dict(cfg.extra.get("twin"))
        values = declare(self, rig_params.rig_node_params(cfg, twin))
        self._refuse_unknown_parameters()
        cfg, twin = rig_params.apply(cfg, twin, values)
        self.rig = Rig(cfg, twin, seed=int(node_values["seed"]))
        # compiled before anything is advertised: once the topics exist the twin answers at once
        compile_kernels(self.rig)
        self.interlock = Interlock(self.rig, twin.safety)
        self.faults = FaultInjector(twin.faults)
        self.own_clock = bool(node_values["own_clock"])
        self.time_scale = float(node_values["time_scale"])
        self.state_period = 1.0 / float(node_values["state_rate"])
        self.diag_period = 1.0 / float(node_values["diagnostics_rate"])
        self.rejected: dict[str, int] = {"tunnel": 0, "surfaces": 0, "parameters": 0}
        self.published = 0
        self.origin = 0.0 if self.own_clock else time.time()
        self.safety = SafetyServices(self, self.interlock, lambda: self.origin + self.rig.time)
        self.parent = ParentWatch()
        self.checked_duplicates = False
        self._next_duplicate_check = 0.0

        # An optional cap on the reliable sensor streams' wall rate (flow control does the pacing).
        self.sensor_budget = (
            float(node_values["max_reliable_rate"]) if node_values["reliable_sensors"] else 0.0
        )
        sensor_qos = qos.SENSOR_RELIABLE if node_values["reliable_sensors"] else qos.SENSOR
        self.r30a_stream = str(node_values["r30a_stream"])
        if self.r30a_stream not in R30A_STREAMS:
            raise ValueError(
                f"r30a_stream '{self.r30a_stream}': must be one of {', '.join(R30A_STREAMS)}"
            )
        self.pub_r30a = self.create_publisher(R30AChannel, "r30a", sensor_qos)
        self.pub_block = self.create_publisher(R30ABlock, "r30a/block", sensor_qos)
        # what was published last: the newest sample's stamp (ns) and the message spacing (ns)
        self.published_ns = 0
        self.message_period_ns = round(self.rig.sensor.period * 1e9)
        self.flow = CreditGate(
            self,
            float(node_values["flow_window"]),
            float(node_values["flow_timeout"]),
            self.get_logger().error,
        )
        self.pub_tunnel = self.create_publisher(TunnelState, "tunnel/state", sensor_qos)
        self.pub_wing = self.create_publisher(WingState, "wing/state", sensor_qos)
        self.pub_diag = self.create_publisher(DiagnosticArray, "diagnostics", 10)
        self.pub_clock = self.create_publisher(Clock, "clock", 10) if self.own_clock else None
        self._next_clock = 0.0  # (monotonic wall time of the next /clock: CLOCK_PERIOD)
        self._next_block_ns = -1  # (where the next /r30a/block's stamps go on from)
        # What the twin is (rollwing_ros.interfaces.rig_description): latched, again on every
        # accepted change.
        self.description = RigDescription(
            str(node_values["config"]),
            int(node_values["seed"]),
            self.origin,
            float(node_values["state_rate"]),
            # (the fault schedule as it runs: a time given as an integer recorded as a real)
            {**values, **twin.faults.parameters()},
        )
        self.pub_description = self.create_publisher(String, "rig/description", qos.LATCHED)
        self._description_due = True
        # Commands are polled by the loop after every chunk (poll_commands), not served by the
        # executor, so that they take effect within one chunk of sim time at any time scale.
        self.commands = (
            (Inbox(self, TunnelCommand, "tunnel/command", qos.COMMAND_QUEUE), self.on_tunnel),
            (Inbox(self, SurfaceCommand, "surfaces/command", qos.COMMAND_QUEUE), self.on_surfaces),
        )
        self.create_service(Trigger, "sim/reset", self.on_reset)
        self.create_service(SetBool, "sim/lock_spring", self.on_lock)
        self.add_on_set_parameters_callback(self.on_parameters)
        self._next_state = 0.0
        self._r30a_cdr = R30ACdr("r30a")
        self._tunnel_cdr = FixedCdr(TunnelState, "tunnel")
        self._wing_cdr = FixedCdr(WingState, "wing")
        if self._tunnel_cdr.fields != TUNNEL_FIELDS or self._wing_cdr.fields != WING_FIELDS:
            raise ValueError(
                "rollwing_msgs' TunnelState or WingState is not the one this twin knows"
            )
        self.held_by: str | None = None  # the reader the twin waits for (flow control)
        f = self.rig.friction
        self.get_logger().info(
            f"rig '{cfg.name}' ready: {twin.aero_model} model, {self.rig.steady.lattice.n_unknowns} "
            f"unknowns, I = {self.rig.inertia:.3e} kg m^2, friction breakaway {f.breakaway:.3e} N m, "
            f"sliding {f.sliding:.3e} N m, R30A at {twin.r30a.sample_rate:g} Hz, "
            f"{'own clock' if self.own_clock else 'wall clock'}, time scale {self.time_scale:g}"
        )
        if twin.faults.active:
            self.get_logger().warning(
                f"scheduled faults (s of sim time since the rig's reset): {twin.faults.summary()}"
            )

    def _refuse_unknown_parameters(self) -> None:
        """An override (-p, a params file) that names no parameter is an error, not ignored."""
        known = [name for name in self._parameters if not name.startswith("qos_overrides.")]
        for name in self._parameter_overrides:
            if name not in self._parameters:
                near = difflib.get_close_matches(name, known, n=1)
                hint = f"; did you mean '{near[0]}'?" if near else ""
                raise ValueError(f"unknown parameter '{name}'{hint}")

    # ------------------------------------------------------------ commands
    def _reject(self, kind: str, reason: str, controller: str = "", sequence: int = 0) -> None:
        self.rejected[kind] += 1
        self.safety.rejected(kind, reason, controller, sequence)

    def poll_commands(self) -> None:
        """Apply every tunnel and surface command that has arrived, in order (none until the
        twin knows it is the only one on its domain). A command that changes the setpoint or the
        rotations is followed at once by a /tunnel/state or /wing/state stamped at the sim time
        it took effect, so that a bag records when each command was applied (shadow replay)."""
        if not self.checked_duplicates:
            return
        if self._description_due:
            self._description_due = False
            self.publish_description()
        if self.held_by is not None:
            # waiting for a reader, no chunk runs: the status still goes out (controllers take
            # a silent status for a dead twin)
            self.safety.after_step()
        arrived = [(msg, handle) for inbox, handle in self.commands for msg in inbox.take()]
        if not arrived:
            return  # (the common case, after every chunk: no state to build)
        st = self.rig.state()
        before = (st.airspeed_setpoint, st.eta_te, st.eta_le)
        # each controller's commands in the order it numbered them, over both topics
        for msg, handle in in_sender_order(arrived, lambda c: (c[0].controller, c[0].sequence)):
            handle(msg)
        st = self.rig.state()
        tunnel = st.airspeed_setpoint != before[0]
        wing = (st.eta_te, st.eta_le) != before[1:]
        if tunnel or wing:
            self.publish_state(tunnel=tunnel, wing=wing)

    def publish_description(self) -> None:
        """/rig/description: the twin's configuration, seed, time origin and every rig parameter,
        with the friction moments in force where the parameters say "calibrated" (-1)."""
        friction = self.rig.friction
        self.description.in_force = {
            name: float(value)
            for name, value in (
                ("friction.breakaway_moment", friction.breakaway),
                ("friction.sliding_moment", friction.sliding),
            )
            if self.description.parameters.get(name, -1.0) < 0.0
        }
        msg = String(data=self.description.to_yaml())
        self.pub_description.publish(msg)

    def on_tunnel(self, msg: TunnelCommand) -> None:
        try:
            self.interlock.command_tunnel(msg.airspeed_setpoint, msg.controller, msg.sequence)
        except CommandRejected as err:
            self._reject("tunnel", str(err), msg.controller, msg.sequence)

    def on_surfaces(self, msg: SurfaceCommand) -> None:
        try:
            self.interlock.command_surfaces(msg.eta_te, msg.eta_le, msg.controller, msg.sequence)
        except CommandRejected as err:
            self._reject("surfaces", str(err), msg.controller, msg.sequence)

    @property
    def pace_scale(self) -> float:
        """The time scale the loop keeps: time_scale once the twin takes commands, real time
        before. A twin let loose before it takes commands would run sim seconds by the dozen
        while its controller's first commands wait in its queue: the controller's claim would
        lapse (no command for its lease) before the first of them took effect."""
        return self.time_scale if self.checked_duplicates else 1.0

    def check_duplicates(self) -> None:
        """A twin that finds an older twin's safety status on its domain refuses to go on. It
        takes commands only after DUPLICATE_CHECK s alone (longer while another status
        publisher is seen whose status has not arrived, up to DUPLICATE_WAIT s), and keeps
        looking afterwards: discovery on a loaded machine can take longer."""
        now = time.monotonic()
        if now < self._next_duplicate_check:
            return
        self._next_duplicate_check = now + 0.1
        older = self.safety.older_twin()
        if older is not None:
            raise DuplicateTwin(
                f"another twin (pid {older.pid}, started "
                f"{(self.safety.started_ns - older.started_ns) / 1e9:.1f} s earlier) already "
                f"serves the tunnel on ROS_DOMAIN_ID {self.context.get_domain_id()}: refusing to "
                "run a second one (choose another domain)"
            )
        if not self.checked_duplicates:
            alone = self.count_publishers("safety/status") <= 1
            waited = now - self.started
            if waited >= DUPLICATE_CHECK and (alone or waited >= DUPLICATE_WAIT):
                self.checked_duplicates = True
                self.get_logger().info(
                    f"no older twin on ROS_DOMAIN_ID {self.context.get_domain_id()}: taking "
                    f"commands from sim time {self.rig.time:.3f} s (in real time until now)"
                )

    def set_parameters_atomically(self, parameter_list: list[Parameter]) -> SetParametersResult:
        """Count the refusals rclpy makes itself (ranges, read-only) as our callback's are."""
        before = self.rejected["parameters"]
        result = super().set_parameters_atomically(parameter_list)
        if not result.successful and self.rejected["parameters"] == before:
            self._reject("parameters", result.reason)
        return result

    def on_reset(self, _req: Trigger.Request, resp: Trigger.Response) -> Trigger.Response:
        t = self.rig.time
        self.rig.reset()
        # Time keeps running: the rig restarts from rest but stamps stay monotonic.
        self.origin += t
        self.description.origin = self.origin
        self._description_due = True
        self._next_state = 0.0
        self.faults.reset()  # (the rig's reset released the spring and healed the R30A)
        resp.success, resp.message = True, "rig reset: tunnel off, wing at rest"
        return resp

    def on_lock(self, req: SetBool.Request, resp: SetBool.Response) -> SetBool.Response:
        self.rig.set_spring_locked(req.data)
        self.publish_state(tunnel=False)  # the wing state at the sim time of the change
        resp.success = True
        resp.message = "spring locked (rigid)" if req.data else "spring released (flexible)"
        return resp

    def on_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """Validate and apply run-time parameter changes (each rig parameter's ``apply`` in
        rig_params); refuse the whole set on any error."""
        try:
            for p in params:
                v = p.value
                if isinstance(v, float) and not math.isfinite(v):
                    raise CommandRejected(f"{p.name} = {v} is not finite")
                spec = rig_params.BY_NAME.get(p.name)
                if spec is not None and spec.apply is not None:
                    spec.apply(self.interlock, v)
                    self.description.parameters[p.name] = v
                    self._description_due = True
                elif p.name == "time_scale":
                    if v < 0.0:
                        raise CommandRejected("time_scale must be >= 0")
                    self.time_scale = float(v)
        except (CommandRejected, ValueError) as err:
            self._reject("parameters", str(err))
            return SetParametersResult(successful=False, reason=str(err))
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------ publishing
    def publish_chunk(self, duration: float) -> None:
        """Advance the rig (through its interlock) and publish what happened meanwhile; a chunk
        ends at the next scheduled fault's time, and the faults due are applied after it."""
        batch = self.interlock.advance(self.faults.clip(self.rig.time, duration))
        n = len(batch)
        if n:
            stamp = self.origin + batch.stamp
            if self.blocks():
                self.publish_block(stamp, batch)
            else:
                cdr = self._r30a_cdr
                data = cdr.serialize(
                    stamp,
                    batch.output_voltage,
                    batch.excitation_voltage,
                    batch.adc_code,
                    batch.angle,
                    batch.roll_rate,
                    batch.status,
                )
                pub = self.pub_r30a.publish
                size = cdr.size
                for i in range(0, len(data), size):
                    pub(data[i : i + size])
                self.message_period_ns = round(self.rig.sensor.period * 1e9)
            self.published_ns = round(float(stamp[-1]) * 1e9)
        self.published += len(batch)
        self.apply_faults()
        t = self.rig.time
        if self.pub_clock is not None:
            now = time.monotonic()
            if now >= self._next_clock:
                self._next_clock = now + CLOCK_PERIOD
                self.pub_clock.publish(Clock(clock=to_time(self.origin + t)))
        if t >= self._next_state:
            self._next_state = t + self.state_period
            self.publish_state()
        self.safety.after_step()

    def apply_faults(self) -> None:
        """The scheduled faults due now (after the chunk whose samples were just published),
        each logged with its sim time; a spring lock publishes /wing/state at once, as
        /sim/lock_spring does."""
        for name, t in self.faults.apply_due(self.rig):
            self.get_logger().warning(
                f"fault: {self.faults.schedule.describe(name)} at sim time {t:.6f} s "
                f"(stamp {self.origin + t:.6f})"
            )
            if name == SPRING_LOCK:
                self.publish_state(tunnel=False)

    def blocks(self) -> bool:
        """Whether the R30A stream goes out as blocks now (parameter r30a_stream)."""
        if self.r30a_stream == "auto":
            return self.pace_scale != 1.0
        return self.r30a_stream == "blocks"

    def publish_block(self, stamp: Any, batch: Any) -> None:
        """One /r30a/block of the chunk's samples (stamped with the first one's time)."""
        period = self.rig.sensor.period
        first_ns = round(float(stamp[0]) * 1e9)
        # A block that follows on from the last one starts exactly where that one's grid goes on
        # (the sample instants are sums of floats: rounded one by one, a block's first stamp may
        # be a nanosecond off the grid of the block before).
        if abs(first_ns - self._next_block_ns) <= 2:
            first_ns = self._next_block_ns
        self._next_block_ns = first_ns + round(len(batch) * period * 1e9)
        data = r30a_block.encode(
            "r30a",
            first_ns,
            period,
            {
                "output_voltage": batch.output_voltage,
                "excitation_voltage": batch.excitation_voltage,
                "adc_code": batch.adc_code,
                "angle": batch.angle,
                "roll_rate": batch.roll_rate,
                "status": batch.status,
            },
        )
        self.pub_block.publish(data)
        self.message_period_ns = round(len(batch) * period * 1e9)

    def publish_state(self, tunnel: bool = True, wing: bool = True) -> None:
        """/tunnel/state and /wing/state at the rig's time now, as CDR bytes of their fixed
        layouts (rollwing_ros.ros.plumbing.cdr_fixed: a message a chunk each, faster than real time)."""
        s = self.rig.state()
        sec, nanosec = sec_nanosec(self.origin + s.time)
        if tunnel:
            values = tunnel_values(s, self.rig.cfg.air_density)
            self.pub_tunnel.publish(self._tunnel_cdr.encode(sec, nanosec, *values))
        if wing:
            self.pub_wing.publish(self._wing_cdr.encode(sec, nanosec, *wing_values(s)))

    def publish_diagnostics(self, wall_rate: float, wall_now: float) -> None:
        """/diagnostics; ``wall_rate``: R30A messages per wall second since the last one,
        ``wall_now``: the twin's monotonic clock when ``published`` was read."""
        s = self.rig.state()
        d = DiagnosticStatus(name="rollwing_sim: rig", hardware_id="rollwing_twin")
        regime = ("stuck", "rolling", "diverged")[s.regime]
        rejected = sum(self.rejected.values())
        lock = self.interlock
        if lock.state == STATE_ESTOP:
            d.level, d.message = DiagnosticStatus.ERROR, f"EMERGENCY STOP: {lock.reason}"
        elif s.regime == 2:
            d.level, d.message = (
                DiagnosticStatus.ERROR,
                "torsional divergence: state held, lower the airspeed",
            )
        elif lock.state == STATE_WATCHDOG:
            d.level, d.message = DiagnosticStatus.WARN, f"watchdog: {lock.reason}"
        elif rejected:
            d.level, d.message = (
                DiagnosticStatus.WARN,
                f"{rejected} commands rejected; last: {self.safety.last_rejection}",
            )
        else:
            d.level, d.message = DiagnosticStatus.OK, regime
        lam = self.rig.cfg.lam(s.airspeed) if s.airspeed > 0 else 0.0
        kv = {
            "regime": regime,
            "sim_time": f"{s.time:.3f}",
            "airspeed": f"{s.airspeed:.3f}",
            "lambda": f"{lam:.4f}",
            "lambda_divergence": f"{self.rig.lambda_divergence[0]:.3f}",
            "r30a_published": str(self.published),
            "r30a_rate_hz": f"{wall_rate:.1f}",
            "wall_clock_s": f"{wall_now:.6f}",
            "taking_commands": "true" if self.checked_duplicates else "false",
            "rejected_tunnel": str(self.rejected["tunnel"]),
            "rejected_surfaces": str(self.rejected["surfaces"]),
            "rejected_parameters": str(self.rejected["parameters"]),
            "time_scale": f"{self.time_scale:g}",
            "r30a_stream": "blocks" if self.blocks() else "samples",
            "flow_readers": " ".join(sorted(self.flow.readers)),
            "flow_waiting_for": self.held_by or "",
            "flow_wait_s": f"{self.flow.waited:.3f}",
            "safety": STATE_NAMES[lock.state],
            "safety_reason": lock.reason,
            "tunnel_owner": lock.owner("tunnel"),
            "surfaces_owner": lock.owner("surfaces"),
            "commands_applied": str(lock.accounts.applied),
            "commands_rejected": str(lock.accounts.rejected),
            "commands_dropped": str(lock.accounts.dropped),
            "watchdog_events": str(lock.accounts.watchdog_events),
            "emergency_stops": str(lock.accounts.emergency_stops),
            "trips": str(lock.accounts.trips),
        }
        d.values = [KeyValue(key=k, value=v) for k, v in kv.items()]
        arr = DiagnosticArray(status=[d])
        arr.header.stamp = to_time(self.origin + s.time)
        self.pub_diag.publish(arr)


#: Sim seconds per chunk as fast as possible: each message costs the twin about a hundred
#: microseconds of CPU per subscriber whatever its size (its own and the DDS threads'), and each
#: chunk a fixed share of Python, so a chunk is
#: one R30A block and at most one tunnel and wing state (docs/benchmarks/bench_main_job.txt: the
#: main job records in 46 s with 50 ms chunks, 31 s with 100 ms, 29 s with 250 ms).
FAST_CHUNK = 0.25
#: Wall seconds between two /clock messages at most (100 Hz, as simulators publish their clock:
#: a clock per chunk would cost a message per millisecond in real time).
CLOCK_PERIOD = 0.01
#: Wall seconds between two spins of the executor (services, parameters): in real time, and
#: faster than real time (building its wait set costs about a millisecond).
SPIN_PERIOD_REAL_TIME, SPIN_PERIOD_FAST = 0.005, 0.05
#: Wall seconds between two looks at the credits while the twin waits for a reader.
FLOW_POLL = 0.0002
#: Wall seconds between two looks at the commands while the twin waits for a reader (they take
#: effect at the next chunk, which the wait holds back anyway; looking at every FLOW_POLL cost
#: about as much CPU as the credits).
COMMAND_POLL_WAIT = 0.002


def _pace(wall0: float, done: float, rate: float, slack: float) -> bool:
    """Sleep until ``done`` units of progress since ``wall0`` match ``rate`` units per wall second;
    True if more than ``slack`` s behind (then the caller restarts the count: a lag beyond
    ``slack`` is not caught up). Sim time keeps up with the wall after a short stall (slack 1 s);
    a rate cap does not make up for a stall with a burst (slack 0), so that between any two
    points of the loop it lets through at most rate x their wall time + one chunk."""
    delay = wall0 + done / rate - time.monotonic()
    if delay > 0.0:
        time.sleep(delay)
    return delay < -slack


def run(node: SimNode, executor: SingleThreadedExecutor) -> None:
    """The twin's loop: advance in chunks, publish, serve callbacks, pace (_pace)."""
    # One sensor period per wake-up in real time (samples leave as they are taken); longer chunks
    # when faster than real time (fewer wake-ups, same physics).
    chunk = node.rig.sensor.period
    wall0 = time.monotonic()
    sim0 = node.rig.time
    sent0 = node.published
    next_diag = wall0
    next_spin = next_commands = wall0
    count0, wall_c = node.published, wall0
    rate = 0.0
    last_scale = node.pace_scale
    while rclpy.ok():
        node.check_duplicates()
        if node.parent.gone():
            run_down_and_exit(node)
            return
        scale = node.pace_scale
        if scale != last_scale:
            # a new pace (the end of the real-time start, or a time_scale change): the count
            # starts again here, not from a count kept at the old pace (a burst to catch up)
            wall0, sim0, sent0 = time.monotonic(), node.rig.time, node.published
            last_scale = scale
        if node.held_by is None or time.monotonic() >= next_commands:
            # after every chunk; while the twin waits for a reader, every COMMAND_POLL_WAIT
            node.poll_commands()
            next_commands = time.monotonic() + COMMAND_POLL_WAIT
        node.flow.take()
        node.held_by = node.flow.ahead_of(node.published_ns, node.message_period_ns)
        if node.held_by is None:
            node.publish_chunk(
                max(chunk, FAST_CHUNK) if scale == 0.0 else chunk * min(max(scale, 1.0), 20.0)
            )
        else:
            # a lossless reader is a window behind: wait for its credit (commands still count)
            t_wait = time.monotonic()
            time.sleep(FLOW_POLL)
            node.flow.waited += time.monotonic() - t_wait
        now = time.monotonic()
        if now >= next_spin:
            # Serve one pending service or parameter request. Building the wait set
            # costs about a millisecond, so this runs once per spin period of wall time.
            executor.spin_once(timeout_sec=0.0)
            next_spin = now + (SPIN_PERIOD_REAL_TIME if scale == 1.0 else SPIN_PERIOD_FAST)
            now = time.monotonic()
        if now >= next_diag:
            rate = (node.published - count0) / max(now - wall_c, 1e-9)
            count0, wall_c = node.published, now
            node.publish_diagnostics(rate, now)
            next_diag = now + node.diag_period
        # Pace sim time to time_scale; as fast as possible, an optional cap on the reliable
        # streams (max_reliable_rate, R30A messages per wall second; 0: none), never caught up:
        # a twin behind it (after a stall, or at the end of its real-time start) starts its count
        # again rather than bursting.
        if scale > 0.0:
            behind = _pace(wall0, node.rig.time - sim0, scale, 1.0)
        else:
            behind = node.sensor_budget > 0.0 and _pace(
                wall0, node.published - sent0, node.sensor_budget, 0.0
            )
        if behind:
            wall0, sim0, sent0 = time.monotonic(), node.rig.time, node.published


#: Wall seconds the twin gives itself to run the tunnel down once its supervisor is gone.
RUN_DOWN_WALL = 1.2


def run_down_and_exit(node: SimNode) -> None:
    """The supervising process is gone: emergency stop, then run the rig as fast as it goes until
    the air has stopped or RUN_DOWN_WALL s have passed. The run-down is published as /clock and
    tunnel and wing state in 0.1 s steps of sim time (the R30A stream ends with the emergency
    stop: sampling and publishing a thousand samples a second would slow the run-down)."""
    node.interlock.emergency_stop(f"the supervising process (pid {node.parent.pid}) is gone")
    t_end = time.monotonic() + RUN_DOWN_WALL
    while time.monotonic() < t_end and node.rig.state().airspeed > 0.004:
        node.interlock.advance(0.1)
        if node.pub_clock is not None:
            node.pub_clock.publish(Clock(clock=to_time(node.origin + node.rig.time)))
        node.publish_state()
    node.publish_state()
    node.safety.after_step()
    node.get_logger().error(
        f"supervisor gone: tunnel at {node.rig.state().airspeed:.2f} m/s; the twin stops"
    )


def main(argv: list[str] | None = None) -> int:
    """Entry point (``argv`` as sys.argv: ``-h``/``--dump-params FILE`` before ``--ros-args``)."""
    return run_node(
        SimNode, NODE_NAME, argv, (ConfigError, ValueError, DuplicateTwin), loop=run, cli=CLI
    )


if __name__ == "__main__":
    sys.exit(main())
