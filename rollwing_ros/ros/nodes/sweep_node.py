"""The sweep controller: ``python -m rollwing_ros.sweep_node --ros-args -p profile:=r0_flexible``.

Ramps the tunnel up and then down through the profile's speeds (rollwing_ros.sweep.profile), sets
the surfaces and the spring, judges from the R30A channel when each point is steady (the state
machine is rollwing_ros.sweep.sequencer; this node carries out its actions), and publishes

    /sweep/status  rollwing_msgs/SweepStatus  (reliable, transient local: the latest ten; at each
                                              point and every R30A window check)
    /sweep/result  rollwing_msgs/SweepResult  (reliable, transient local: latched)

Before anything moves it checks the profile against the rig's limits (rollwing_ros.sweep.plan:
the rig configuration, then the limits in force that the twin reports on /safety/status), and
exits 2 naming the field, the value and the limit. A command the rig rejects during the run
(/safety/status names the controller and sequence number of the last rejected command) fails the
sweep: it publishes a status with phase "failed" and the rig's reason, runs the tunnel down, and
exits 1. So does an emergency stop (or a trip) on /safety/status, or a status whose claim epoch is
not the one the sweep's claim was granted in (the stop voided the claim; the sweep sends nothing
more: a reset restarts nothing), and a twin whose /safety/status falls silent for
``twin_timeout`` s of wall time (it comes at least once a second): the twin is gone or hung. A
sweep interrupted mid-run (SIGINT, SIGTERM) exits 130. Its result is labelled with what the rig applied (its /wing/state while the points were
measured: rollwing_ros.sweep.applied), never with what the profile asked.

With ``wait_for_recorder:=NAME`` it sends nothing until the node NAME (the recorder) subscribes
to each of its topics and every subscription is matched, so that its first commands are in the
bag, and subscribes to the rig's topics it judges from (the R30A channel, the tunnel and wing
states), so that the bag holds what it judged.

Its clock is the R30A stamps, so it runs unchanged in real time and in the twin's sim time. It
judges from R30A samples spaced at least 1/judge_rate apart in stamp time (default 200 Hz), taken
raw from the channel, per-sample /r30a or /r30a/block, by a rollwing_ros.ros.plumbing.inbox.R30ASampler: at
the twin's sim-time rates (over 10^4 samples per second of wall time) a callback per sample would
take a core from the twin. With ``flow_control`` (default) it sends its progress on /flow/credit
(rollwing_ros.ros.plumbing.flow), so the twin never runs more than its flow window ahead of what the sweep
has judged: a sweep the operating system stalls stalls the twin's time too, rather than leaving
the tunnel at the old setpoint for sim seconds.
"""

from __future__ import annotations

import sys
import time
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rollwing_msgs.msg import (
    SafetyStatus,
    SurfaceCommand,
    SweepPoint,
    SweepResult,
    SweepStatus,
    TunnelCommand,
    TunnelState,
    WingState,
)
from rollwing_msgs.srv import ClaimControl
from std_srvs.srv import SetBool

from rollwing_ros.interfaces.stamps import to_time
from rollwing_ros.ros.plumbing import qos
from rollwing_ros.ros.plumbing.claim_watch import claim_voided, twin_silent
from rollwing_ros.ros.plumbing.flow import CREDIT_PERIOD, CreditSender
from rollwing_ros.ros.plumbing.inbox import Inbox, R30ASampler
from rollwing_ros.ros.plumbing.node_cli import NodeCli
from rollwing_ros.ros.plumbing.node_params import NodeParam, declare
from rollwing_ros.ros.plumbing.recorded import recorded_count, recorder_matched, recorder_reads
from rollwing_ros.ros.plumbing.runner import run_node
from rollwing_ros.ros.plumbing.serve import serve_ready
from rollwing_ros.ros.plumbing.supervision import ParentWatch
from rollwing_ros.sweep.applied import AppliedState
from rollwing_ros.sweep.plan import PlanError, RigLimits, check_plan, require_runnable, rig_limits
from rollwing_ros.sweep.profile import ProfileError, RampProfile, load_profile
from rollwing_ros.sweep.sequencer import (
    Action,
    Claim,
    Finished,
    LockSpring,
    SetAirspeed,
    SetSurfaces,
    Status,
    SweepSequencer,
)

#: How long (wall s) to wait for the rig's claim and spring services once its topics matched.
SERVICE_WAIT = 10.0
#: Lease of the sweep's claim, s of the twin's time: renewed by every command (KEEPALIVE 0.5 s).
CLAIM_LEASE = 5.0
#: Wall seconds the failed status is repeated before the exit, and the longest wait for the
#: subscribers on the graph to match before it is first sent.
FAIL_LINGER = 0.3
FAIL_MATCH_WAIT = 2.0
#: Wall seconds of silence on /safety/status (the twin sends it on every change and at least
#: once a second, also while it waits for a reader) after which the twin is taken for gone.
TWIN_TIMEOUT = 5.0
#: Wall seconds a sweep with exit_when_done waits for the recorder to report its result.
RESULT_RECORDED_WAIT = 10.0
#: Exit code of a sweep interrupted before its result (SIGINT/SIGTERM), as a shell's 128 + 2.
INTERRUPTED = 130


class SweepFailed(RuntimeError):
    """The sweep cannot go on (a command the rig rejected, a plan beyond the rig's limits)."""


NODE_NAME = "rollwing_sweep"

#: The sweep's parameters (all read at start-up).
PARAMS: tuple[NodeParam, ...] = (
    NodeParam(
        "profile",
        "r0_flexible",
        "the ramp profile: a shipped profile name or a path to a YAML file",
    ),
    NodeParam(
        "span", 0.1016, "wing span l, for the roll helix angle p l / U of the points", unit="m"
    ),
    NodeParam(
        "judge_rate",
        200.0,
        "R30A samples judged per second of stamp time (an integer is taken too; the node "
        "checks the range)",
        1.0,
        1e5,
        unit="Hz",
        dynamic_typing=True,
    ),
    NodeParam(
        "rig_config",
        "experimental_rig",
        "rig configuration the profile is checked against before the start: a YAML path or a "
        "name in rollwing_ros/config",
    ),
    NodeParam(
        "flow_control",
        True,
        "send /flow/credit: the twin runs at most its flow window ahead of what the sweep has "
        "judged",
    ),
    NodeParam(
        "wait_for_recorder",
        "",
        "send nothing until this node (the recorder) subscribes to each of our topics, matched, "
        "and to the rig's topics we read (empty: no wait)",
    ),
    NodeParam(
        "exit_when_done",
        False,
        "exit (code 0) once the result is out and, with wait_for_recorder, in the recorder's bag "
        "(its /diagnostics say so, or RESULT_RECORDED_WAIT s have passed): a launch file ends "
        "with the sweep (on_exit: shutdown)",
    ),
    NodeParam(
        "twin_timeout",
        TWIN_TIMEOUT,
        "fail when the twin's /safety/status (at least once a second) is silent this long",
        0.5,
        600.0,
        unit="s",
    ),
)

CLI = NodeCli(
    NODE_NAME,
    "rollwing_ros.sweep_node",
    "The sweep controller (node rollwing_sweep): it checks the ramp profile against the rig's "
    "limits, claims the tunnel, ramps the airspeed up and down through the profile's speeds "
    "with its surfaces and spring, judges from /r30a when each point is steady, and publishes "
    "/sweep/status and the latched /sweep/result. A profile beyond the rig's limits exits 2; a "
    "command the rig rejects fails the sweep (exit 1).",
    lambda: [("parameters", PARAMS)],
)


class SweepNode(Node):
    """Runs one ramp profile against the twin (or the tunnel)."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        v = declare(self, PARAMS)
        source = v["profile"]
        self.profile: RampProfile = load_profile(source)
        require_runnable(self.profile, rig_limits(v["rig_config"]), source=source)
        self.recorder = str(v["wait_for_recorder"])
        self.exit_when_done = bool(v["exit_when_done"])
        self.done_wall: float | None = None  # (monotonic time the result went out)
        self.result_recorded = False
        if self.exit_when_done and self.recorder:
            self.create_subscription(DiagnosticArray, "diagnostics", self._on_diagnostics, 10)
        self.twin_timeout = float(v["twin_timeout"])
        self.span = float(v["span"])
        judge_rate = v["judge_rate"]
        if not (
            isinstance(judge_rate, int | float)
            and not isinstance(judge_rate, bool)
            and 1.0 <= judge_rate <= 1e5
        ):
            raise ValueError(
                f"judge_rate {judge_rate!r}: must be a number of Hz within [1, 100000]"
            )
        self.sweep = SweepSequencer(self.profile)
        self.pub_tunnel = self.create_publisher(TunnelCommand, "tunnel/command", qos.RELIABLE)
        self.pub_surfaces = self.create_publisher(SurfaceCommand, "surfaces/command", qos.RELIABLE)
        self.pub_status = self.create_publisher(SweepStatus, "sweep/status", qos.STATUS)
        self.pub_result = self.create_publisher(SweepResult, "sweep/result", qos.LATCHED)
        self.r30a = R30ASampler(self, judge_rate)
        self.credit = CreditSender(self) if v["flow_control"] else None
        # (the channel is taken by the node's loop, run(), not by a timer of the executor)
        # The states come at the twin's state rate in sim time (thousands a second of wall time
        # faster than real time): taken raw with the R30A samples, only the newest decoded.
        self.tunnel_in = Inbox(self, TunnelState, "tunnel/state", qos.SENSOR, raw=True)
        self.wing_in = Inbox(self, WingState, "wing/state", qos.SENSOR, raw=True)
        self.create_subscription(SafetyStatus, "safety/status", self.on_safety, qos.LATCHED)
        self.applied = AppliedState()
        self.rejected_before: int | None = None  # the rig's rejection count when we first heard
        self.failed = ""
        self._failed_at = 0.0
        self._said_since: float | None = None
        self.lock_client = self.create_client(SetBool, "sim/lock_spring")
        self.claim_client = self.create_client(ClaimControl, "tunnel/claim")
        self.sequence = 0
        self.epoch: int | None = None  # the claim epoch our claim was granted in
        self.status_wall: float | None = None  # wall time of the last /safety/status
        self._last_sent: dict[type, tuple[Action, float]] = {}
        self.t_matched: float | None = None
        self.get_logger().info(f"profile '{self.profile.name}': {len(self.sweep.points)} points")

    # -------------------------------------------------------------- inputs
    def on_tunnel(self, msg: TunnelState) -> None:
        self.sweep.tunnel_state(msg.airspeed)

    def on_wing(self, msg: WingState) -> None:
        if self.sweep.phase == "measuring":
            self.applied.update(msg.eta_te, msg.eta_le, msg.spring_locked)

    def on_safety(self, msg: SafetyStatus) -> None:
        """The rig's limits in force (checked before the start), its rejections, an emergency
        stop and the claim epoch."""
        self.status_wall = time.monotonic()
        if self.failed or self.sweep.done:
            return
        voided = claim_voided(msg, self.epoch)
        if voided:
            self.fail(voided, run_down=False)
            return
        if self.rejected_before is None:
            self.rejected_before = msg.commands_rejected
        if not self.sweep.started:
            live = RigLimits(
                max_speed=msg.max_speed,
                max_deflection=msg.max_deflection,
                r30a_rate=1e9,  # the sample rate was checked against the configuration
                state_rate=1e9,
            )
            problems = check_plan(self.profile, live)
            if problems:
                self.fail(f"the rig's limits in force refuse the profile: {'; '.join(problems)}")
            return
        if (
            msg.commands_rejected > self.rejected_before
            and msg.last_rejected_controller == self.get_name()
            and 0 < msg.last_rejected_sequence <= self.sequence
        ):
            self.fail(
                f"the rig rejected command #{msg.last_rejected_sequence}: {msg.last_rejection}"
            )

    def fail(self, reason: str, run_down: bool = True) -> None:
        """Stop the sweep: say why (log, status), run the tunnel down and release (not after an
        emergency stop: it runs the tunnel down and ended the claim, and a command then would
        only be rejected), then exit 1."""
        self.failed = reason
        # (the last command it sent before it knew: any the rig rejects after are numbered so)
        self.get_logger().error(f"sweep failed: {reason} (its last command: #{self.sequence})")
        if self.sweep.started and run_down:
            self.carry_out(SetAirspeed(0.0))
            self.carry_out(Claim(surfaces=self.profile.command_surfaces, release=True))
        self._failed_at = time.monotonic()
        self._fail_timer = self.create_timer(
            0.05, self._say_failed, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )

    def _say_failed(self) -> None:
        """The failed status, repeated for FAIL_LINGER s once every subscriber on the graph is
        matched (up to FAIL_MATCH_WAIT s), then the exit."""
        now = time.monotonic()
        subs = self.get_subscriptions_info_by_topic(self.pub_status.topic_name)
        matched = self.pub_status.get_subscription_count() >= len(subs)
        if not matched and now - self._failed_at < FAIL_MATCH_WAIT:
            return
        st = SweepStatus(profile=self.profile.name, phase="failed", reason=self.failed)
        st.header.stamp = self.get_clock().now().to_msg()
        self.pub_status.publish(st)
        if self._said_since is None:
            self._said_since = now
        elif now - self._said_since >= FAIL_LINGER:
            raise SweepFailed(self.failed)

    def check_twin(self) -> None:
        """Fail when the twin's status, once heard, has been silent for twin_timeout s."""
        if self.status_wall is None or self.failed or self.sweep.done:
            return
        silent = twin_silent(time.monotonic() - self.status_wall, self.twin_timeout)
        if silent:
            self.fail(silent, run_down=False)

    @property
    def interrupted(self) -> bool:
        """Started and not finished or failed: stopping now leaves the sweep incomplete."""
        return self.sweep.started and not self.sweep.done and not self.failed

    def take_r30a(self) -> None:
        """The states and R30A samples that have arrived: the newest tunnel state, the first and
        the last wing state (the applied settings change only at commands), every sample."""
        tunnel = self.tunnel_in.take()
        if tunnel:
            self.on_tunnel(deserialize_message(tunnel[-1], TunnelState))
        wing = self.wing_in.take()
        for data in wing[:1] + wing[1:][-1:]:
            self.on_wing(deserialize_message(data, WingState))
        samples = self.r30a.take()
        i = 0
        # one by one until the sweep starts (each asks whether the rig listens yet), then all the
        # rest at once (rollwing_ros.sweep.sequencer.SweepSequencer.sample_many)
        while i < len(samples) and not self.sweep.started and not self.failed:
            self.on_r30a(*samples[i])
            i += 1
        if i < len(samples) and self.sweep.started and not self.failed:
            for action in self.sweep.sample_many(samples[i:], True):
                self.carry_out(action)
                if self.failed:
                    break
        if self.credit is not None:
            self.credit.took(self.r30a.newest_ns)
            self.credit.send()

    def on_r30a(self, t: float, roll_rate: float) -> None:
        # (the graph queries of rig_ready cost tens of microseconds: only until the sweep starts)
        listening = self.sweep.started or self.rig_ready()
        for action in self.sweep.sample(t, roll_rate, listening):
            self.carry_out(action)

    def rig_ready(self) -> bool:
        """The rig takes commands (they are volatile), and its claim and spring services are
        there; a rig without those services (a real tunnel, say) is taken SERVICE_WAIT s after
        its command topics matched."""
        matched = self.pub_tunnel.get_subscription_count() > 0 and (
            self.pub_surfaces.get_subscription_count() > 0 or not self.profile.command_surfaces
        )
        if not matched or not self.recorder_ready():
            return False
        if self.rejected_before is None and self.count_publishers("/safety/status") > 0:
            return False  # its limits in force are checked before the start (on_safety)
        if self.failed:
            return False
        now = time.monotonic()
        if self.t_matched is None:
            self.t_matched = now
        services = self.claim_client.service_is_ready() and self.lock_client.service_is_ready()
        return services or now - self.t_matched > SERVICE_WAIT

    def recorder_ready(self) -> bool:
        """With wait_for_recorder: the recorder matched on every topic this node publishes, and
        subscribed to the rig's topics it reads (those that have a publisher)."""
        pubs = [self.pub_tunnel, self.pub_status, self.pub_result]
        if self.profile.command_surfaces:
            pubs.append(self.pub_surfaces)
        reads = (*self.r30a.topic_names, self.tunnel_in.topic_name, self.wing_in.topic_name)
        return recorder_matched(self, pubs, self.recorder) and recorder_reads(
            self, reads, self.recorder
        )

    # -------------------------------------------------------------- outputs
    def repeat_too_soon(self, action: SetAirspeed | SetSurfaces) -> bool:
        """Whether ``action`` repeats the last command of its kind within REPEAT_WALL s of wall
        time: then it is not sent (see REPEAT_WALL)."""
        now = time.monotonic()
        key = type(action)
        last = self._last_sent.get(key)
        if last is not None and last[0] == action and now - last[1] < REPEAT_WALL:
            return True
        self._last_sent[key] = (action, now)
        return False

    def carry_out(self, action: Action) -> None:
        """One action of the sequencer, as a ROS message or service call."""
        if isinstance(action, SetAirspeed | SetSurfaces) and self.repeat_too_soon(action):
            return
        if isinstance(action, SetAirspeed):
            self.sequence += 1
            self.pub_tunnel.publish(
                TunnelCommand(
                    airspeed_setpoint=action.airspeed,
                    controller=self.get_name(),
                    sequence=self.sequence,
                )
            )
        elif isinstance(action, SetSurfaces):
            self.sequence += 1
            self.pub_surfaces.publish(
                SurfaceCommand(
                    eta_te=action.eta_te,
                    eta_le=action.eta_le,
                    controller=self.get_name(),
                    sequence=self.sequence,
                )
            )
        elif isinstance(action, Claim):
            self.claim(action)
        elif isinstance(action, LockSpring):
            if self.lock_client.service_is_ready():
                self.lock_client.call_async(SetBool.Request(data=action.locked))
            else:
                self.get_logger().warning(
                    "no /sim/lock_spring service: set the spring by hand "
                    f"({'locked' if action.locked else 'free'})"
                )
        elif isinstance(action, Status):
            self.publish_status(action)
        elif isinstance(action, Finished):
            self.publish_result(action)

    def claim(self, action: Claim) -> None:
        """Claim (or release) the tunnel, and the surfaces if the profile sets them."""
        if not self.claim_client.service_is_ready():
            self.get_logger().warning(
                "no /tunnel/claim service: the tunnel is not claimed (another controller may "
                "command it too)"
            )
            return
        req = ClaimControl.Request(
            controller=self.get_name(),
            tunnel=True,
            surfaces=action.surfaces,
            lease=CLAIM_LEASE,
            release=action.release,
            first_sequence=0 if action.release else self.sequence + 1,
        )
        if not action.release:
            self.claim_client.call_async(req).add_done_callback(self._claimed)
        else:
            self.claim_client.call_async(req)

    def _claimed(self, future: Any) -> None:
        resp = future.result()
        if resp is None:
            return
        if not resp.success and not self.sweep.done and not self.failed:
            self.fail(f"the rig refused the claim: {resp.message}")
        elif resp.success:
            self.epoch = int(resp.epoch)  # a status of another epoch: a stop voided the claim

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        """The recorder's status: whether /sweep/result is in its bag (exit_when_done)."""
        n = recorded_count(msg, self.resolve_topic_name("sweep/result"))
        self.result_recorded = self.result_recorded or (n is not None and n >= 1)

    def finished(self) -> bool:
        """exit_when_done, and the result is out (and recorded, or waited for long enough)."""
        if not self.exit_when_done or self.done_wall is None:
            return False
        if not self.recorder or self.result_recorded:
            return True
        if time.monotonic() - self.done_wall > RESULT_RECORDED_WAIT:
            self.get_logger().warning(
                f"the recorder '{self.recorder}' did not report /sweep/result within "
                f"{RESULT_RECORDED_WAIT:.0f} s: exiting anyway"
            )
            return True
        return False

    def publish_result(self, done: Finished) -> None:
        s = done.summary
        r = SweepResult()
        r.header.stamp = to_time(done.time)
        eta_te, ratio, locked = self.applied.label()
        r.profile, r.eta_te, r.gearing_ratio = self.profile.name, eta_te, ratio
        r.spring_locked = self.profile.spring_locked if locked is None else locked
        if locked is None or eta_te != eta_te:
            self.get_logger().warning(
                "the rig's state did not show one surface setting and spring for the whole "
                f"sweep ({self.applied.samples} wing states while measuring): the result's "
                "eta_te and gearing_ratio are NaN where it varied or was not seen (and "
                "spring_locked is the profile's where no state was seen)"
            )
        r.start_speed, r.stop_speed = s.start_speed, s.stop_speed
        r.friction_band_rising, r.friction_band_falling = list(s.band_rising), list(s.band_falling)
        r.reversal_speed_rising, r.reversal_speed_falling = s.reversal_rising, s.reversal_falling
        for p in done.points:
            sp = SweepPoint(
                airspeed=p.airspeed,
                roll_rate=p.roll_rate,
                roll_rate_std=p.roll_rate_std,
                roll_helix=p.roll_rate * self.span / p.airspeed if p.airspeed > 0 else 0.0,
                branch=p.branch,
                stuck=p.stuck,
            )
            sp.stamp = to_time(p.stamp)
            r.points.append(sp)
        self.pub_result.publish(r)
        self.done_wall = time.monotonic()
        self.get_logger().info(
            f"sweep done: start {s.start_speed:.2f} m/s, stop {s.stop_speed:.2f} m/s, reversal "
            f"{s.reversal_rising:.2f} (rising) / {s.reversal_falling:.2f} (falling) m/s, friction band "
            f"rising {s.band_rising}, falling {s.band_falling}"
        )

    def publish_status(self, status: Status) -> None:
        st = SweepStatus()
        st.header.stamp = to_time(status.time)
        st.profile, st.phase = self.profile.name, status.phase
        st.point_index, st.point_count = status.point_index, status.point_count
        st.branch, st.airspeed_setpoint = status.branch, status.airspeed_setpoint
        st.airspeed, st.roll_rate, st.steady = status.airspeed, status.roll_rate, status.steady
        self.pub_status.publish(st)


#: Wall seconds between two looks at the channel (a take costs microseconds when nothing came): the
#: credit period, since the sweep sends its credit as it takes samples.
POLL_PERIOD = CREDIT_PERIOD
#: Wall seconds between two spins of the executor (the rig's safety status, service responses,
#: the failed status's timer): building its wait set costs about a millisecond.
SPIN_PERIOD = 0.02
#: A command that repeats the last one of its kind (a keep-alive) is sent at most this often, in
#: wall seconds: faster than real time the keep-alives come every KEEPALIVE s of sim time,
#: hundreds a second of wall time, and the tunnel's lease they renew needs wall_grace (1 s by
#: default) of wall time to lapse as well as its sim time.
REPEAT_WALL = 0.1


def run(node: SweepNode, executor: SingleThreadedExecutor) -> None:
    """The sweep's loop: take the channel every POLL_PERIOD; every SPIN_PERIOD serve up to
    SPINS_PER_PERIOD ready callbacks of the executor (serve_ready); stop when the supervising
    process is gone."""
    parent = ParentWatch()
    next_spin = 0.0
    while rclpy.ok():
        node.take_r30a()
        now = time.monotonic()
        if now >= next_spin:
            serve_ready(executor, SPINS_PER_PERIOD)
            next_spin = time.monotonic() + SPIN_PERIOD
            if parent.gone():
                node.get_logger().warning(
                    f"the supervising process (pid {parent.pid}) is gone: stopping"
                )
                return
            node.check_twin()
            if node.finished():
                node.get_logger().info("the sweep is done (exit_when_done): exiting")
                return
        time.sleep(POLL_PERIOD)


#: Callbacks served per spin period at most (the safety status, a service response, a timer):
#: rollwing_ros.ros.plumbing.serve.serve_ready stops at the first look that finds none.
SPINS_PER_PERIOD = 3


def main(argv: list[str] | None = None) -> int:
    """Entry point (``argv`` as sys.argv: ``-h``/``--dump-params FILE`` before ``--ros-args``).
    A sweep stopped (SIGINT, SIGTERM) after it started and before its result exits
    INTERRUPTED (130), not 0: its run is incomplete."""
    interrupted: list[str] = []

    def loop(node: SweepNode, executor: SingleThreadedExecutor) -> None:
        try:
            run(node, executor)
        finally:
            # (a signal ends the loop through rclpy's shutdown, or as KeyboardInterrupt)
            if node.interrupted:
                interrupted.append(node.sweep.phase)

    code = run_node(
        SweepNode,
        NODE_NAME,
        argv,
        (ProfileError, PlanError, ValueError),
        (SweepFailed,),
        loop=loop,
        cli=CLI,
    )
    if interrupted and code == 0:
        print(
            f"{NODE_NAME}: interrupted mid-run ({interrupted[0]}): the sweep is incomplete",
            file=sys.stderr,
        )
        return INTERRUPTED
    return code


if __name__ == "__main__":
    sys.exit(main())
