"""Steady points from a bag's R30A channel and tunnel state, on a hand-made recording."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest

from rollwing_ros.analysis.steady_points import steady_points, summary_dict
from rollwing_ros.bag.reader import BagData
from rollwing_ros.interfaces.stamps import to_time
from rollwing_ros.sweep.summary import FALLING, RISING, summarise


def msg(t: float, **fields: float) -> SimpleNamespace:
    return SimpleNamespace(header=SimpleNamespace(stamp=to_time(t)), **fields)


def recording(plateaus: list[tuple[float, float]], seconds: float = 3.0) -> BagData:
    """Setpoint plateaus of ``seconds`` each, (setpoint, REP 103 roll rate), at 100 Hz."""
    data = BagData(Path("synthetic.mcap"))
    tunnel, r30a = [], []
    for k, (u, p) in enumerate(plateaus):
        for i in range(int(seconds * 100)):
            t = k * seconds + 0.01 * i
            tunnel.append((0, msg(t, airspeed=u, airspeed_setpoint=u)))
            r30a.append((0, msg(t, roll_rate=p)))
    data.messages = {"/tunnel/state": tunnel, "/r30a": r30a}
    return data


def test_one_point_per_plateau_in_the_papers_sign() -> None:
    pts = steady_points(recording([(8.0, 0.0), (12.0, -2.0), (10.0, -1.5), (6.0, 0.0)]))
    assert [p.airspeed for p in pts] == [8.0, 12.0, 10.0, 6.0]
    assert [p.roll_rate for p in pts] == pytest.approx([0.0, 2.0, 1.5, 0.0])  # sign changed
    assert [p.branch for p in pts] == [RISING, RISING, FALLING, FALLING]
    assert [p.stuck for p in pts] == [True, False, False, True]
    ex = summary_dict(summarise(pts))
    assert ex["start_speed"] == 12.0 and ex["stop_speed"] == 6.0


def test_short_plateaus_and_the_tunnel_off_give_no_point() -> None:
    assert steady_points(recording([(0.0, 0.0), (8.0, 0.0)], seconds=0.5)) == []
    assert steady_points(BagData(Path("empty.mcap"))) == []
