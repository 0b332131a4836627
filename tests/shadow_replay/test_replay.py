"""Shadow replay end to end (rollwing_ros.shadow_replay.replay through the command's main): a
run recorded by the twin, shadowed with its own parameters and seed, differs by the noise only;
with a softer spring it departs near reversal; without /rig/description its parameters are
assumed and said to be."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from rclpy.serialization import deserialize_message, serialize_message
from rollwing_msgs.msg import SurfaceCommand, TunnelCommand
from shadow_replay.helpers import (
    SEED,
    VALUES,
    Shadowed,
    Synthetic,
    copy_bag,
    params_file,
    shadow_cli,
)

from rollwing_ros.bag.columns import read_recording
from rollwing_ros.bag.reader import read_bag
from rollwing_ros.interfaces.stamps import header_seconds
from rollwing_ros.shadow_replay import description_dict, plateau_commands, run_twin
from rollwing_ros.shadow_replay.commands import change_points


def test_same_parameters_and_seed_give_residuals_at_the_noise_level(same: Shadowed) -> None:
    assert same.code == 0, same.stderr
    r = same.result
    noise = r["noise"]["roll_rate_std"]
    assert noise is not None and noise > 0.0
    th = r["time_history"]
    # two independent noise realisations: about sqrt(2) noise levels at most, sample by sample
    assert th["roll_rate"]["rms"] < 2.0 * noise
    assert th["roll_rate"]["rms_over_noise"] < 2.0
    assert th["roll_rate"]["n"] > 5000
    # the airspeed has no noise and the commands land on the recorded steps: exact
    assert th["airspeed"]["max_abs"] == 0.0
    sp = r["steady_points"]
    assert sp["bag"] == sp["shadow"] == sp["paired"] == 11
    assert sp["max_abs_residual"] < 0.5 * noise
    assert sp["max_abs_residual_sigmas"] < 1.0
    assert all(p["stuck_bag"] == p["stuck_shadow"] for p in sp["points"])
    for key, diff in r["speeds"]["difference"].items():
        for d in diff if isinstance(diff, list) else [diff]:
            assert d is None or abs(d) < 1e-3, key
    assert r["true_roll_rate"]["agrees"]
    assert not r["verdict"]["departs"]
    assert not r["parameters"]["assumed"]
    assert r["parameters"]["seed"] == SEED
    assert r["commands"]["interlock"]["dropped"] == 0
    assert r["commands"]["tunnel"]["rejected"] == r["commands"]["surfaces"]["rejected"] == 0


def test_lock_step_the_setpoint_changes_at_the_recorded_stamps(
    same: Shadowed, synthetic: Synthetic
) -> None:
    """The shadow's own bag: its /tunnel/state setpoint changes at the bag's stamps (within one
    aerodynamic step, dx c / U: 0.1 ms at 25 m/s; in fact exactly)."""
    bag = read_recording(synthetic.bag).stream("/tunnel/state")
    twin = read_recording(same.out / "twin").stream("/tunnel/state")
    b_ns, b_v = change_points(bag.stamp_ns, bag["airspeed_setpoint"])
    s_ns, s_v = change_points(twin.stamp_ns, twin["airspeed_setpoint"])
    assert len(b_ns) == 12  # 0 -> 8 m/s, ten steps between the speeds, and the stop
    np.testing.assert_array_equal(b_v, s_v)
    assert np.max(np.abs(s_ns - b_ns)) * 1e-9 <= 1e-4
    assert np.array_equal(s_ns, b_ns)
    ls = same.result["lock_step"]
    assert ls["matched"] == ls["setpoint_changes_bag"] == 12
    assert ls["max_offset_s"] == 0.0
    # and every command was placed at its change point or at its stamp, none unplaced
    c = same.result["commands"]["tunnel"]
    assert c["at_change_point"] == 12
    assert c["at_change_point"] + c["fell_back"] == c["total"] == c["applied"]


def test_the_outputs_are_written_without_nan(same: Shadowed) -> None:
    for name in ("shadow.json", "shadow.md", "shadow.png", "shadow.svg", "twin/metadata.yaml"):
        assert (same.out / name).is_file(), name

    def no_nan(text: str) -> None:
        raise AssertionError(f"{text} in shadow.json")

    json.loads((same.out / "shadow.json").read_text(), parse_constant=no_nan)
    md = (same.out / "shadow.md").read_text()
    assert "| start speed |" in md and "## Steady points" in md
    assert same.stdout.startswith("shadow: roll-rate residual RMS")
    assert "follows the bag" in same.stdout.splitlines()[0]


def test_the_shadows_bag_is_read_by_the_analysis(same: Shadowed) -> None:
    from rollwing_ros.analysis.steady_points import steady_points

    data = read_bag(same.out / "twin")
    assert data.intact
    assert len(steady_points(data)) == 11
    desc = data.topic("/rig/description")
    assert desc and "torsional_stiffness" in desc[0][1].data


def test_a_softer_spring_departs_near_reversal(soft: Shadowed, same: Shadowed) -> None:
    """K_alpha 15 % lower: lambda = q c^3 / K_alpha is reached at sqrt(0.85) of the speed, so
    the reversal moves down by about 8 % and the points near it change most."""
    assert soft.code == 1
    r = soft.result
    assert r["verdict"]["departs"]
    assert "noise levels" in soft.stderr
    assert r["parameters"]["from"]["torsional_stiffness"] == "params file"
    rows = r["steady_points"]["points"]
    base = {
        round(p["airspeed_bag"]): abs(p["residual"]) for p in same.result["steady_points"]["points"]
    }
    near = [abs(p["residual"]) for p in rows if 22.0 <= p["airspeed_bag"] <= 28.0]
    assert min(near) > 20 * max(base.values())
    noise = r["noise"]["roll_rate_std"]
    assert max(near) > 10 * noise
    sp = r["speeds"]
    assert sp["shadow"]["reversal_speed_rising"] < sp["bag"]["reversal_speed_rising"] - 1.0
    # the physics differs, not only the sensor
    assert not r["true_roll_rate"]["agrees"]
    assert not any("true roll rate" in why for why in r["verdict"]["reasons"])


def test_an_old_bag_is_shadowed_with_assumed_parameters(undescribed: Path, tmp_path: Path) -> None:
    """No /rig/description: the default configuration, the R30A rate from the sample spacing,
    the origin from the first sample; the tunnel this run had comes from the params file."""
    tunnel = {k: v for k, v in VALUES.items() if k.startswith("tunnel.")}
    f = params_file(tmp_path / "tunnel.yaml", tunnel, key="/**")
    sh = shadow_cli(
        [
            str(undescribed),
            "--params-file",
            str(f),
            "--seed",
            str(SEED),
            "--out",
            str(tmp_path / "o"),
        ]
    )
    assert sh.code == 0, sh.stderr
    r = sh.result
    p = r["parameters"]
    assert p["assumed"] and p["origin_estimated"]
    assert p["origin"] == 0.0
    assert p["from"]["r30a.sample_rate"] == "bag" and p["values"]["r30a.sample_rate"] == 200.0
    assert "ASSUMED" in sh.stdout
    assert "**assumed**" in (tmp_path / "o" / "shadow.md").read_text()
    assert any("no /rig/description" in n for n in r["notes"])
    # placed at their own stamps, which a bag from run_twin carries: still the noise only
    assert r["commands"]["tunnel"]["at_change_point"] == 0
    assert r["time_history"]["airspeed"]["max_abs"] == 0.0
    assert r["steady_points"]["max_abs_residual_sigmas"] < 1.0


def test_unstamped_commands_are_placed_through_the_log_time(
    synthetic: Synthetic, tmp_path: Path
) -> None:
    """The sweep node sends its commands with a zero stamp: they are placed at their log time on
    the bag's clock, then at the change point they caused."""

    def unstamp(topic: str, data: bytes) -> bytes:
        if topic not in ("/tunnel/command", "/surfaces/command"):
            return data
        cls = TunnelCommand if topic == "/tunnel/command" else SurfaceCommand
        m = deserialize_message(data, cls)
        m.header.stamp.sec, m.header.stamp.nanosec = 0, 0
        return bytes(serialize_message(m))

    bag = copy_bag(synthetic.bag, tmp_path / "unstamped", edit=unstamp)
    stamps = [
        header_seconds(m) for _, m in read_bag(bag, ["/tunnel/command"]).topic("/tunnel/command")
    ]
    assert max(stamps) == 0.0
    sh = shadow_cli([str(bag), "--out", str(tmp_path / "o"), "--quiet"])
    assert sh.code == 0, sh.stderr
    assert sh.stdout == ""
    c = sh.result["commands"]["tunnel"]
    assert c["unstamped"] >= c["total"] - 1
    assert c["at_change_point"] == 12
    assert sh.result["lock_step"]["max_offset_s"] == 0.0
    assert sh.result["time_history"]["airspeed"]["max_abs"] == 0.0
    assert sh.result["steady_points"]["max_abs_residual_sigmas"] < 1.0
    assert not sh.result["verdict"]["departs"]


def test_a_wall_clock_origin_keeps_the_lock_step(fast_twin: Any, tmp_path: Path) -> None:
    """A twin on the wall clock stamps origin + t with origin about 1.8e9 s, where a float
    resolves only 0.24 us: the replay still lands on the recorded steps."""
    cfg, twin = fast_twin
    origin = 1.8e9 + 0.123456789
    cmds = plateau_commands([12.0, 18.0, 24.0], 2.0, cfg.eta_te, cfg.eta_le)
    desc = description_dict(cfg, twin, 5, origin, 50.0, "experimental_rig")
    run_twin(cfg, twin, cmds, 7.0, 5, 50.0, origin, tmp_path / "wall", desc)
    sh = shadow_cli([str(tmp_path / "wall"), "--out", str(tmp_path / "o"), "--quiet"])
    assert sh.code == 0, sh.stderr
    r = sh.result
    assert r["parameters"]["origin"] == origin
    assert r["lock_step"]["matched"] == 4 and r["lock_step"]["max_offset_s"] == 0.0
    assert r["commands"]["tunnel"]["at_change_point"] == 4
    assert r["time_history"]["airspeed"]["max_abs"] == 0.0
    assert r["time_history"]["roll_rate"]["n"] == 7 * 200


def test_without_its_own_bag_the_shadow_says_the_same(
    synthetic: Synthetic, same: Shadowed, tmp_path: Path
) -> None:
    lean = shadow_cli([str(synthetic.bag), "--out", str(tmp_path / "lean"), "--no-bag"])
    assert lean.code == 0 and not (tmp_path / "lean" / "twin").exists()
    assert lean.result["time_history"] == same.result["time_history"]
    assert lean.result["steady_points"] == same.result["steady_points"]
