"""The twin without ROS (rollwing_ros.shadow_replay.run): plateau schedules, run_twin's record
and bag (read by the analysis, by rosbags and by mcap), lock-step application of commands, and
the interlock deciding as in the node."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from shadow_replay.helpers import DWELL, SPEEDS, Synthetic, shadow_cli

from rollwing_ros.analysis.steady_points import steady_points
from rollwing_ros.bag.reader import read_bag
from rollwing_ros.shadow_replay import (
    Command,
    LockStep,
    description_dict,
    plateau_commands,
    run_twin,
)
from rollwing_ros.shadow_replay.commands import change_points


def test_a_plateau_schedule_renews_within_the_lease() -> None:
    cmds = plateau_commands([10.0, 12.0], 1.2, 0.05, -0.05, renew=0.5)
    tunnel = [c for c in cmds if c.kind == "tunnel"]
    surfaces = [c for c in cmds if c.kind == "surfaces"]
    assert [c.time for c in tunnel] == [0.0, 0.5, 1.0, 1.2, 1.7, 2.2, 2.4]
    assert [c.values[0] for c in tunnel] == [10.0] * 3 + [12.0] * 3 + [0.0]
    assert [c.time for c in surfaces] == [0.0, 0.5, 1.0, 1.2, 1.7, 2.2]
    assert all(c.values == (0.05, -0.05) for c in surfaces)
    # one controller, one sequence over both interfaces, in the order sent
    assert [c.sequence for c in cmds] == list(range(1, len(cmds) + 1))
    assert {c.controller for c in cmds} == {"plateau"}
    with pytest.raises(ValueError):
        plateau_commands([10.0], 0.0, 0.0, 0.0)
    with pytest.raises(ValueError):
        Command(0.0, "fan", (1.0,))


def test_run_twin_records_as_the_node_publishes(synthetic: Synthetic) -> None:
    rec = synthetic.record
    r30a, tunnel = rec.stream("/r30a"), rec.stream("/tunnel/state")
    period_ns = 5_000_000  # 200 Hz
    # samples at k / rate from t = 0, stamps origin + t (origin 0)
    # (t accumulates k periods in floating point: a stamp may round a nanosecond off)
    assert np.max(np.abs(np.diff(r30a.stamp_ns) - period_ns)) <= 1
    assert r30a.stamp_ns[0] == period_ns
    assert abs(len(r30a) - synthetic.until * 200) <= 1
    # every command applied, none dropped: one sequence across both interfaces
    assert rec.accounts["applied"] == len(synthetic.commands)
    assert rec.accounts["rejected"] == rec.accounts["dropped"] == 0
    # a state at once where a command changed the setpoint, stamped with the step it was
    # applied at (the first aerodynamic step at or after the command's time)
    cp_ns, cp_v = change_points(tunnel.stamp_ns, tunnel["airspeed_setpoint"])
    changed = [a for a in rec.applied if a.changed and a.command.kind == "tunnel"]
    assert len(changed) == len(cp_ns) == len(SPEEDS) + 1
    for a, t_ns, v in zip(changed, cp_ns, cp_v[:, 0], strict=True):
        assert a.command.values[0] == v
        assert round(a.time * 1e9) == t_ns
        assert 0.0 <= a.time - a.command.time < 1e-3  # passed by less than one step
    assert rec.ratio > 1.0


def test_run_twins_bag_has_the_plateaus(synthetic: Synthetic) -> None:
    data = read_bag(synthetic.bag)
    assert data.intact
    pts = steady_points(data, window=1.0)
    assert len(pts) == len(SPEEDS)
    ends = [p.stamp for p in pts]
    np.testing.assert_allclose(ends, DWELL * np.arange(1, len(SPEEDS) + 1), atol=0.03)
    assert [round(p.airspeed) for p in pts] == [round(u) for u in SPEEDS]
    assert data.topic("/rig/description")[0][1].data.startswith("config: experimental_rig")
    assert len(data.topic("/tunnel/command")) + len(data.topic("/surfaces/command")) == len(
        synthetic.commands
    )


def test_independent_readers_open_run_twins_bag(synthetic: Synthetic) -> None:
    """rosbags' AnyReader and the mcap library (with mcap_ros2's decoder) read it whole."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader

    counts = {name: len(s) for name, s in synthetic.record.streams.items()}
    with AnyReader([synthetic.bag]) as reader:
        seen = {c.topic: c.msgcount for c in reader.connections}
        assert {t: seen[t] for t in counts} == counts
        conn = next(c for c in reader.connections if c.topic == "/r30a")
        _, t, raw = next(reader.messages(connections=[conn]))
        msg: Any = reader.deserialize(raw, conn.msgtype)
        assert msg.header.frame_id == "r30a" and t == 5_000_000
        assert msg.roll_rate == synthetic.record.stream("/r30a")["roll_rate"][0]
    mcap = sorted(Path(synthetic.bag).glob("*.mcap"))
    with open(mcap[0], "rb") as f:
        reader2 = make_reader(f, decoder_factories=[DecoderFactory()])
        n: dict[str, int] = {}
        for _schema, channel, _message, decoded in reader2.iter_decoded_messages(
            topics=["/wing/state", "/tunnel/command"]
        ):
            n[channel.topic] = n.get(channel.topic, 0) + 1
            if channel.topic == "/tunnel/command":
                assert decoded.controller == "plateau"
        assert n["/wing/state"] == counts["/wing/state"]


def test_claims_are_replayed_from_the_safety_status(fast_twin: Any, tmp_path: Path) -> None:
    """A controller holding the tunnel's claim: another's command is rejected by the recorded
    twin, and by the shadow too (the claim replayed from /safety/status), not applied."""
    cfg, twin = fast_twin
    cmds = [
        Command(0.0, "claim", ("tunnel", 0.0), "plateau"),
        *plateau_commands([12.0, 16.0], 2.0, cfg.eta_te, cfg.eta_le),
        Command(1.0, "tunnel", (30.0,), "intruder", 1),
    ]
    rec = run_twin(
        cfg,
        twin,
        cmds,
        5.0,
        seed=2,
        bag_dir=tmp_path / "claimed",
        description=description_dict(cfg, twin, 2, 0.0, 50.0, "experimental_rig"),
    )
    intruder = [a for a in rec.applied if a.command.controller == "intruder"]
    assert intruder[0].outcome.startswith("rejected: the tunnel is claimed by 'plateau'")
    sh = shadow_cli([str(tmp_path / "claimed"), "--out", str(tmp_path / "o"), "--quiet"])
    assert sh.code == 0, sh.stderr
    r = sh.result
    assert r["commands"]["events"] == {"claim": 1}
    assert r["commands"]["tunnel"]["rejected"] == 1
    assert "intruder" in r["commands"]["rejected_in_shadow"][0]
    assert r["time_history"]["airspeed"]["max_abs"] == 0.0


def test_lock_step_lands_on_the_steps_of_another_chunking(fast_twin: Any) -> None:
    """The step instants do not depend on where a run's chunks end: the same schedule run with
    different state samples reaches the same states at the same instants."""
    cfg, twin = fast_twin
    cmds = plateau_commands([10.0, 20.0], 1.0, cfg.eta_te, cfg.eta_le)
    a = LockStep(cfg, twin, seed=1).run(cmds, np.arange(0.0, 2.5, 0.02), 2.5)
    b = LockStep(cfg, twin, seed=1).run(cmds, np.arange(0.0, 2.5, 0.1), 2.5)
    sa, sb = a.stream("/wing/state"), b.stream("/wing/state")
    common, ia, ib = np.intersect1d(sa.stamp_ns, sb.stamp_ns, return_indices=True)
    assert len(common) >= 25
    for name in ("roll_rate", "roll_angle", "twist", "airspeed"):
        np.testing.assert_array_equal(sa[name][ia], sb[name][ib])
    np.testing.assert_array_equal(a.stream("/r30a").stamp_ns, b.stream("/r30a").stamp_ns)
