"""Checks of the custom interfaces package rollwing_msgs built by scripts/build_msgs.sh.

- the generated Python message classes import from the venv,
- field names, order and types and the constants match the specification,
- every field and constant in the .msg sources is documented,
- messages round-trip through rclpy serialization,
- an R30AChannel published by a separate process is received over DDS (marked ``ros``).
"""

from __future__ import annotations

import importlib
import math
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

import pytest

# lark-parser (used by the rosidl parsers) imports the deprecated sre_* modules.
pytestmark = pytest.mark.filterwarnings("ignore:module 'sre_.*' is deprecated:DeprecationWarning")

REPO = Path(__file__).resolve().parents[2]
MSG_SRC = REPO / "msgs_spec" / "rollwing_msgs" / "msg"

# Field name -> rosidl Python type string, in declaration order.
HEADER = {"header": "std_msgs/Header"}
EXPECTED_FIELDS: dict[str, dict[str, str]] = {
    "R30AChannel": {
        **HEADER,
        "output_voltage": "double",
        "excitation_voltage": "double",
        "adc_code": "int32",
        "angle": "double",
        "roll_rate": "double",
        "status": "uint8",
    },
    "R30ABlock": {
        **HEADER,
        "sample_period": "double",
        "output_voltage": "sequence<double>",
        "excitation_voltage": "sequence<double>",
        "adc_code": "sequence<int32>",
        "angle": "sequence<double>",
        "roll_rate": "sequence<double>",
        "status": "sequence<uint8>",
    },
    "FlowCredit": {**HEADER, "reader": "string", "final": "boolean"},
    "TunnelCommand": {
        **HEADER,
        "airspeed_setpoint": "double",
        "controller": "string",
        "sequence": "uint64",
    },
    "TunnelState": {
        **HEADER,
        "airspeed": "double",
        "airspeed_setpoint": "double",
        "dynamic_pressure": "double",
        "air_density": "double",
    },
    "SurfaceCommand": {
        **HEADER,
        "eta_te": "double",
        "eta_le": "double",
        "controller": "string",
        "sequence": "uint64",
    },
    "SafetyStatus": {
        **HEADER,
        "state": "uint8",
        "reason": "string",
        "claim_epoch": "uint32",
        "tunnel_owner": "string",
        "surfaces_owner": "string",
        "command_timeout": "double",
        "hard_max_speed": "double",
        "max_speed": "double",
        "hard_max_deflection": "double",
        "max_deflection": "double",
        "trip_roll_rate": "double",
        "trip_twist": "double",
        "watchdog_events": "uint32",
        "emergency_stops": "uint32",
        "trips": "uint32",
        "commands_applied": "uint64",
        "commands_rejected": "uint64",
        "commands_dropped": "uint64",
        "last_rejection": "string",
        "last_rejected_controller": "string",
        "last_rejected_sequence": "uint64",
        "pid": "uint32",
        "started_ns": "int64",
    },
    "WingState": {
        **HEADER,
        "roll_angle": "double",
        "roll_rate": "double",
        "roll_acceleration": "double",
        "twist": "double",
        "airspeed": "double",
        "eta_te": "double",
        "eta_le": "double",
        "aero_roll_moment": "double",
        "friction_moment": "double",
        "twist_moment": "double",
        "spring_locked": "boolean",
        "regime": "uint8",
    },
    "SweepPoint": {
        "airspeed": "double",
        "roll_rate": "double",
        "roll_rate_std": "double",
        "roll_helix": "double",
        "branch": "uint8",
        "stuck": "boolean",
        "stamp": "builtin_interfaces/Time",
    },
    "SweepStatus": {
        **HEADER,
        "profile": "string",
        "phase": "string",
        "reason": "string",
        "point_index": "uint32",
        "point_count": "uint32",
        "branch": "uint8",
        "airspeed_setpoint": "double",
        "airspeed": "double",
        "roll_rate": "double",
        "steady": "boolean",
    },
    "SweepResult": {
        **HEADER,
        "profile": "string",
        "eta_te": "double",
        "gearing_ratio": "double",
        "spring_locked": "boolean",
        "start_speed": "double",
        "stop_speed": "double",
        "friction_band_rising": "double[2]",
        "friction_band_falling": "double[2]",
        "reversal_speed_rising": "double",
        "reversal_speed_falling": "double",
        "points": "sequence<rollwing_msgs/SweepPoint>",
    },
    "GearingSchedule": {
        **HEADER,
        "mode": "string",
        "eta_te_max": "double",
        "eta_le_max": "double",
        "target_roll_rate": "double",
        "hysteresis": "double",
        "switching_speeds": "sequence<double>",
        "airspeed": "sequence<double>",
        "eta_te": "sequence<double>",
        "eta_le": "sequence<double>",
        "roll_rate": "sequence<double>",
    },
    # The live shadow's (/shadow/state, /shadow/verdict, /shadow/estimate, /shadow/margins).
    "ShadowState": {
        **HEADER,
        "samples": "uint32",
        "airspeed": "double",
        "measured_roll_rate": "double",
        "predicted_roll_rate": "double",
        "residual": "double",
        "normalised_residual": "double",
        "scale": "double",
        "cusum_high": "double",
        "cusum_low": "double",
        "threshold": "double",
        "predicted_regime": "uint8",
    },
    "ShadowVerdict": {
        **HEADER,
        "level": "uint8",
        "cause": "string",
        "message": "string",
        "alarm_time": "double",
        "false_alarm_rate_per_hour": "double",
    },
    "ShadowEstimate": {
        **HEADER,
        "names": "sequence<string>",
        "values": "sequence<double>",
        "ci95_low": "sequence<double>",
        "ci95_high": "sequence<double>",
        "points": "uint32",
        "events": "uint32",
        "fit_seconds": "double",
    },
    "ShadowMargins": {
        **HEADER,
        "airspeed": "double",
        "reversal_speed": "double",
        "divergence_speed": "double",
        "reversal_margin": "double",
        "divergence_margin": "double",
        "stop_margin": "double",
    },
}

# Constant name -> (.msg type, value); messages not listed have no constants.
EXPECTED_CONSTANTS: dict[str, dict[str, tuple[str, int]]] = {
    "R30AChannel": {
        "STATUS_OK": ("uint8", 0),
        "STATUS_OUT_OF_LINEAR_RANGE": ("uint8", 1),
        "STATUS_SATURATED": ("uint8", 2),
    },
    "WingState": {
        "REGIME_STUCK": ("uint8", 0),
        "REGIME_ROLLING": ("uint8", 1),
        "REGIME_DIVERGED": ("uint8", 2),
    },
    "SweepPoint": {"BRANCH_RISING": ("uint8", 0), "BRANCH_FALLING": ("uint8", 1)},
    "SafetyStatus": {
        "STATE_OK": ("uint8", 0),
        "STATE_WATCHDOG": ("uint8", 1),
        "STATE_ESTOP": ("uint8", 2),
    },
    # the levels of diagnostic_msgs/DiagnosticStatus (the shadow's /diagnostics status says the same)
    "ShadowVerdict": {"OK": ("uint8", 0), "WARN": ("uint8", 1), "ERROR": ("uint8", 2)},
}


def _msg_class(name: str) -> Any:
    return getattr(importlib.import_module("rollwing_msgs.msg"), name)


def _constants(cls: type) -> dict[str, object]:
    # The generated metaclass lists the constants in __prepare__.
    return dict(type(cls).__prepare__(cls.__name__, ()))


def test_messages_import() -> None:
    module = importlib.import_module("rollwing_msgs.msg")
    for name in EXPECTED_FIELDS:
        cls = getattr(module, name)
        cls()
        # Loads the generated C extension and type support libraries.
        type(cls).__import_type_support__()
        assert type(cls)._TYPE_SUPPORT is not None, name


def test_msg_files_installed_in_venv_share() -> None:
    share = Path(sys.prefix) / "share" / "rollwing_msgs"
    assert (share / "package.xml").is_file()
    for name in EXPECTED_FIELDS:
        assert (share / "msg" / f"{name}.msg").is_file(), name


def test_every_message_of_the_package_is_specified_here() -> None:
    """A message added to msgs_spec/ without its fields here would go unchecked."""
    assert sorted(f.stem for f in MSG_SRC.glob("*.msg")) == sorted(EXPECTED_FIELDS)
    cmake = (MSG_SRC.parent / "CMakeLists.txt").read_text()
    for name in EXPECTED_FIELDS:
        assert f'"msg/{name}.msg"' in cmake, name


@pytest.mark.parametrize("name", sorted(EXPECTED_FIELDS))
def test_fields_and_types(name: str) -> None:
    cls = _msg_class(name)
    fields = cls.get_fields_and_field_types()
    assert list(fields.items()) == list(EXPECTED_FIELDS[name].items())


@pytest.mark.parametrize("name", sorted(EXPECTED_FIELDS))
def test_constants(name: str) -> None:
    cls = _msg_class(name)
    expected = EXPECTED_CONSTANTS.get(name, {})
    assert _constants(cls) == {k: v for k, (_, v) in expected.items()}
    for const, (_, value) in expected.items():
        assert getattr(cls, const) == value
        assert getattr(cls(), const) == value

    # Constant types as declared in the .msg source.
    from rosidl_adapter.parser import parse_message_string

    spec = parse_message_string("rollwing_msgs", name, (MSG_SRC / f"{name}.msg").read_text())
    assert {c.name: (str(c.type), c.value) for c in spec.constants} == expected


#: Declarations in the .msg sources that have no comment of their own, by message: none. Exact:
#: a new undocumented declaration fails.
UNDOCUMENTED: dict[str, list[str]] = {}


@pytest.mark.parametrize("name", sorted(EXPECTED_FIELDS))
def test_every_field_and_constant_is_documented(name: str) -> None:
    """A comment on the line above a declaration, or at the end of its line."""
    lines = (MSG_SRC / f"{name}.msg").read_text().splitlines()
    declarations = 0
    undocumented = []
    for i, line in enumerate(lines):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        declarations += 1
        before = lines[i - 1].strip() if i > 0 else ""
        if not (before.startswith("#") or "#" in stripped):
            undocumented.append(stripped)
    assert undocumented == UNDOCUMENTED.get(name, []), f"{name}.msg: undocumented lines"
    assert declarations == len(EXPECTED_FIELDS[name]) + len(EXPECTED_CONSTANTS.get(name, {}))


def test_header_is_first_field_of_stamped_messages() -> None:
    for name, fields in EXPECTED_FIELDS.items():
        if "header" in fields:
            assert next(iter(_msg_class(name).get_fields_and_field_types())) == "header"


def test_serialization_round_trip() -> None:
    from rclpy.serialization import deserialize_message, serialize_message

    R30AChannel = _msg_class("R30AChannel")
    SweepPoint = _msg_class("SweepPoint")
    SweepResult = _msg_class("SweepResult")

    ch = R30AChannel(
        output_voltage=1.25,
        excitation_voltage=4.5,
        adc_code=-12345,
        angle=0.3,
        roll_rate=-2.5,
        status=R30AChannel.STATUS_OUT_OF_LINEAR_RANGE,
    )
    ch.header.stamp.sec = 12
    ch.header.stamp.nanosec = 345_678_901
    ch.header.frame_id = "r30a"
    back = deserialize_message(serialize_message(ch), R30AChannel)
    assert back == ch
    assert back.adc_code == -12345 and back.header.frame_id == "r30a"

    points = [
        SweepPoint(
            airspeed=10.0 + k,
            roll_rate=0.5 * k,
            roll_rate_std=0.01,
            roll_helix=0.02 * k,
            branch=SweepPoint.BRANCH_FALLING if k % 2 else SweepPoint.BRANCH_RISING,
            stuck=k == 0,
        )
        for k in range(3)
    ]
    points[2].stamp.sec = 99
    res = SweepResult(
        profile="coarse",
        eta_te=math.radians(10.0),
        gearing_ratio=-0.5,
        spring_locked=True,
        start_speed=14.0,
        stop_speed=math.nan,
        friction_band_rising=[12.0, 14.0],
        friction_band_falling=[9.0, 11.5],
        reversal_speed_rising=math.nan,
        reversal_speed_falling=20.0,
        points=points,
    )
    back = deserialize_message(serialize_message(res), SweepResult)
    assert back.profile == "coarse" and back.spring_locked is True
    assert back.eta_te == pytest.approx(math.radians(10.0))
    assert math.isnan(back.stop_speed) and math.isnan(back.reversal_speed_rising)
    assert list(back.friction_band_rising) == [12.0, 14.0]
    assert list(back.friction_band_falling) == [9.0, 11.5]
    assert back.points == points
    assert back.points[2].stamp.sec == 99


def test_shadow_messages_round_trip() -> None:
    """The live shadow's messages: strings and string sequences, NaN where a model has no speed."""
    from rclpy.serialization import deserialize_message, serialize_message

    ShadowState = _msg_class("ShadowState")
    ShadowVerdict = _msg_class("ShadowVerdict")
    ShadowEstimate = _msg_class("ShadowEstimate")
    ShadowMargins = _msg_class("ShadowMargins")

    state = ShadowState(
        samples=250,
        airspeed=14.5,
        measured_roll_rate=-2.0,
        predicted_roll_rate=-1.5,
        residual=-0.5,
        normalised_residual=-3.25,
        scale=0.15,
        cusum_high=0.0,
        cusum_low=7.5,
        threshold=8.0,
        predicted_regime=_msg_class("WingState").REGIME_ROLLING,
    )
    state.header.stamp.sec = 41
    verdict = ShadowVerdict(
        level=ShadowVerdict.ERROR,
        cause="friction",
        message="the rig stuck at 13.1 m/s, 1.4 m/s above the twin",
        alarm_time=41.25,
        false_alarm_rate_per_hour=0.01,
    )
    estimate = ShadowEstimate(
        names=["torsional_stiffness", "friction.breakaway_moment"],
        values=[3.5, 0.012],
        ci95_low=[3.1, 0.010],
        ci95_high=[3.9, 0.015],
        points=12,
        events=4,
        fit_seconds=0.35,
    )
    margins = ShadowMargins(
        airspeed=15.0,
        reversal_speed=21.5,
        divergence_speed=math.nan,
        reversal_margin=6.5,
        divergence_margin=math.nan,
        stop_margin=0.0,
    )
    for msg in (state, verdict, estimate):
        assert deserialize_message(serialize_message(msg), type(msg)) == msg
    back = deserialize_message(serialize_message(margins), ShadowMargins)
    assert (back.airspeed, back.reversal_speed, back.reversal_margin) == (15.0, 21.5, 6.5)
    assert math.isnan(back.divergence_speed) and math.isnan(back.divergence_margin)
    assert list(deserialize_message(serialize_message(estimate), ShadowEstimate).names) == [
        "torsional_stiffness",
        "friction.breakaway_moment",
    ]


_PUBLISHER = textwrap.dedent(
    """
    import sys, time
    import rclpy
    from rollwing_msgs.msg import R30AChannel

    topic, deadline = sys.argv[1], time.monotonic() + float(sys.argv[2])
    rclpy.init()
    node = rclpy.create_node("r30a_test_publisher")
    pub = node.create_publisher(R30AChannel, topic, 10)
    print("publisher ready", flush=True)
    k = 0
    try:
        while time.monotonic() < deadline and rclpy.ok():
            msg = R30AChannel(output_voltage=1.25, excitation_voltage=4.5, adc_code=-4321,
                              angle=0.1, roll_rate=-0.2, status=R30AChannel.STATUS_OK)
            msg.header.frame_id = "r30a"
            msg.header.stamp.sec = k
            pub.publish(msg)
            k += 1
            time.sleep(0.02)
    except Exception:
        # SIGTERM from the test shuts the context down under our feet.
        if rclpy.ok():
            raise
    """
)


def _test_domain_id() -> int:
    # Valid ROS domain ids on Linux are 0..101; keep away from the default 0.
    return 1 + (os.getpid() + 37) % 101


@pytest.mark.ros
def test_r30a_channel_over_dds_between_processes(monkeypatch: pytest.MonkeyPatch) -> None:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    R30AChannel = _msg_class("R30AChannel")
    domain = _test_domain_id()
    topic = f"/rollwing_test/r30a_{os.getpid()}"
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

    env = dict(os.environ)
    # Let the child's ros_wheels_bootstrapper compute its own library path.
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    t_start = time.monotonic()
    proc = subprocess.Popen(
        [sys.executable, "-c", _PUBLISHER, topic, "20"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    context = rclpy.Context()
    received: list[object] = []
    try:
        t0 = time.monotonic()
        rclpy.init(context=context, domain_id=domain)
        node = rclpy.create_node("r30a_test_subscriber", context=context)
        t_node = time.monotonic() - t0
        node.create_subscription(
            R30AChannel,
            topic,
            received.append,
            QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE),
        )
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        deadline = time.monotonic() + 12.0
        while not received and time.monotonic() < deadline and proc.poll() is None:
            executor.spin_once(timeout_sec=0.05)
        t_first = time.monotonic() - t_start
        executor.shutdown()
        node.destroy_node()
    finally:
        if context.ok():
            rclpy.shutdown(context=context)
        proc.terminate()
        try:
            _, err = proc.communicate(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            _, err = proc.communicate()

    assert received, f"no R30AChannel received (publisher rc={proc.returncode}):\n{err}"
    msg = received[0]
    assert isinstance(msg, R30AChannel)
    assert msg.header.frame_id == "r30a"
    assert (msg.adc_code, msg.output_voltage, msg.status) == (-4321, 1.25, R30AChannel.STATUS_OK)
    print(
        f"\nrclpy init+node {t_node:.3f} s; first message {t_first:.3f} s after "
        f"spawning the publisher (domain {domain})"
    )


def test_claim_service_round_trip() -> None:
    """The claim service's request and response are the documented fields, serialisable."""
    from rclpy.serialization import deserialize_message, serialize_message
    from rollwing_msgs.srv import ClaimControl

    req = ClaimControl.Request(
        controller="sweep", tunnel=True, surfaces=False, lease=5.0, first_sequence=7
    )
    back = deserialize_message(serialize_message(req), ClaimControl.Request)
    assert (
        back.controller,
        back.tunnel,
        back.surfaces,
        back.lease,
        back.release,
        back.first_sequence,
    ) == ("sweep", True, False, 5.0, False, 7)
    fields = ClaimControl.Response.get_fields_and_field_types()
    assert fields == {
        "success": "boolean",
        "message": "string",
        "tunnel_owner": "string",
        "surfaces_owner": "string",
        "epoch": "uint32",
    }
    assert (REPO / "msgs_spec" / "rollwing_msgs" / "srv" / "ClaimControl.srv").exists()
