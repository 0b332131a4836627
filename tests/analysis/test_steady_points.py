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


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The synthetic sweep of tests/bag/r30a_bags.py with its R30A per sample, as blocks, half
    each way, and as blocks with two of them damaged."""
    from bag.r30a_bags import FORMS, write_sweep

    d = tmp_path_factory.mktemp("sweeps")
    out = {form: write_sweep(d / form, form) for form in FORMS}
    out["damaged"] = write_sweep(d / "damaged", "blocks", damaged=(3, 40))
    return out


def test_blocks_give_the_same_steady_points_as_the_samples(sweeps: dict[str, Path]) -> None:
    """From a BagData (compare's path), from columns (calibration's: plateau_points on
    rollwing_ros.bag.columns) and from the columns seen as a BagData (the shadow's)."""
    from rollwing_ros.analysis.steady_points import plateau_points
    from rollwing_ros.bag.columns import read_recording
    from rollwing_ros.bag.reader import read_bag
    from rollwing_ros.shadow_replay.residuals import steady

    ref = steady_points(read_bag(sweeps["samples"]))
    assert [p.airspeed for p in ref] == [8.0, 12.0, 16.0, 10.0, 6.0]
    assert [p.roll_rate for p in ref] == pytest.approx([0.0, 2.0, 3.0, 1.5, 0.0], abs=0.01)
    for form in ("blocks", "both"):
        assert steady_points(read_bag(sweeps[form])) == ref, form
        rec = read_recording(sweeps[form])
        assert steady(rec.streams, 1.0, 0.05) == ref, form
        tunnel, r30a = rec.stream("/tunnel/state"), rec.stream("/r30a")
        cols = plateau_points(
            tunnel.stamp_ns * 1e-9,
            tunnel["airspeed_setpoint"],
            tunnel["airspeed"],
            r30a.stamp_ns * 1e-9,
            -r30a["roll_rate"],
        )
        assert [(p.airspeed, p.branch, p.stuck) for p in cols] == [
            (p.airspeed, p.branch, p.stuck) for p in ref
        ]
        assert [p.roll_rate for p in cols] == pytest.approx([p.roll_rate for p in ref])


def test_a_damaged_block_is_a_problem_not_an_exception(sweeps: dict[str, Path]) -> None:
    from rollwing_ros.analysis.report import analyse
    from rollwing_ros.bag.reader import read_bag

    data = read_bag(sweeps["damaged"])
    assert (
        len(data.topic("/r30a/block")) == len(read_bag(sweeps["blocks"]).topic("/r30a/block")) - 2
    )
    assert len(steady_points(data)) == 5
    res = analyse(str(sweeps["damaged"]), 1.0)
    assert len(res["points"]) == 5
    assert sum("/r30a/block: a message undecodable" in p for p in res["problems"]) == 2
