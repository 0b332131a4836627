"""Residuals, the noise level and the departure criterion (rollwing_ros.shadow_replay.residuals)."""

from __future__ import annotations

import numpy as np
from shadow_replay.helpers import Synthetic

from rollwing_ros.analysis.steady_points import steady_points
from rollwing_ros.bag.columns import read_recording
from rollwing_ros.bag.reader import read_bag
from rollwing_ros.shadow_replay import residuals as rs
from rollwing_ros.sweep.summary import SteadyPoint


def test_steady_points_of_the_thinned_stream_are_those_of_the_bag(synthetic: Synthetic) -> None:
    """Only the samples near the plateau ends are handed to steady_points: the same points."""
    rec = read_recording(synthetic.bag)
    thinned = rs.near_plateau_ends(rec.stream("/tunnel/state"), rec.stream("/r30a"), 1.0)
    assert len(thinned) < 0.6 * len(rec.stream("/r30a"))
    assert rs.steady(rec.streams, 1.0, 0.05) == steady_points(read_bag(synthetic.bag), 1.0, 0.05)


def test_pairing_by_stamp() -> None:
    a = np.array([0, 10, 20, 30])
    b = np.array([1, 19, 45])
    ia, ib = rs.pair_by_stamp(a, b, 2)
    assert ia.tolist() == [0, 2] and ib.tolist() == [0, 1]
    e = np.zeros(0, dtype=np.int64)
    assert rs.pair_by_stamp(e, b, 2)[0].shape == (0,)


def test_the_verdict() -> None:
    p = SteadyPoint(20.0, 5.0, 0.01, 0, False, 10.0)
    q = SteadyPoint(20.0, 5.001, 0.01, 0, False, 10.0)
    rows = rs.point_rows(rs.pair_points([p], [q]), 0.01, 0.0)
    assert not rs.verdict(rows, 0.01)["departs"]
    far = SteadyPoint(20.0, 5.5, 0.01, 0, False, 10.0)
    v = rs.verdict(rs.point_rows(rs.pair_points([p], [far]), 0.01, 0.0), 0.01)
    assert v["departs"] and "beyond 3 noise levels" in v["reasons"][0]
    stuck = SteadyPoint(20.0, 5.0, 0.01, 0, True, 10.0)
    v = rs.verdict(rs.point_rows(rs.pair_points([p], [stuck]), 0.01, 0.0), 0.01)
    assert v["departs"] and "stuck in one" in v["reasons"][0]
    v = rs.verdict(rs.point_rows(rs.pair_points([p], []), 0.01, 0.0), 0.01)
    assert v["departs"] and "no partner" in v["reasons"][0]
    assert not rs.verdict([], None)["departs"]
    assert rs.stats(np.zeros(0))["rms"] is None
    assert rs.finite(float("nan")) is None
