"""Sweep results are labelled with what the rig applied."""

from __future__ import annotations

import math

from rollwing_ros.sweep.applied import AppliedState


def test_a_constant_setting_is_the_label() -> None:
    a = AppliedState()
    for _ in range(10):
        a.update(math.radians(5.0), -math.radians(5.0), False)
    te, r, locked = a.label()
    assert te == math.radians(5.0) and r == -1.0 and locked is False


def test_a_setting_that_varied_or_was_never_seen_is_nan() -> None:
    a = AppliedState()
    assert all(math.isnan(v) for v in a.label()[:2]) and a.label()[2] is None
    a.update(0.1, 0.0, True)
    a.update(0.2, 0.0, True)
    te, r, locked = a.label()
    assert math.isnan(te) and math.isnan(r) and locked is True
    b = AppliedState()
    b.update(0.0, 0.0, False)
    te, r, _ = b.label()
    assert te == 0.0 and math.isnan(r)  # no flap: no ratio
    c = AppliedState()
    c.update(0.1, 0.0, False)
    c.update(0.1, 0.0, True)
    assert c.label()[2] is None
