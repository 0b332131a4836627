"""The shadow of a twin run recorded with scheduled faults (rollwing_ros.rig.faults): the bag's
/rig/description carries the schedule, so the shadow reproduces the faults and does not depart;
with the faults turned off in a params file, the healthy shadow departs where the R30A's code
stuck."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from shadow_replay.helpers import DWELL, SEED, SPEEDS, params_file, shadow_cli

from rollwing_ros.rig.faults import FaultSchedule
from rollwing_ros.shadow_replay import description_dict, plateau_commands, run_twin

#: While the wing rolls fast (29 m/s from 15 s): the code sticks, the reported rate decays to 0.
STUCK_AT = 16.0
#: At rest (8 m/s, below the start speed): the run is rigid from then on. (The bag's /wing/state
#: shows the lock, so even a healthy shadow applies it there, as a spring change; a lock while
#: the wing rolls makes a transient that the steady points of two noise draws take apart.)
LOCK_AT = 1.0


def test_a_faulted_run_is_reproduced_and_a_healthy_shadow_departs(
    fast_twin: Any, tmp_path: Path
) -> None:
    cfg, twin = fast_twin
    faulted = replace(twin, faults=FaultSchedule(spring_lock_at=LOCK_AT, r30a_stuck_at=STUCK_AT))
    commands = plateau_commands(SPEEDS, DWELL, cfg.eta_te, cfg.eta_le)
    until = len(SPEEDS) * DWELL + 1.0
    bag = tmp_path / "faulted"
    desc = description_dict(cfg, faulted, SEED, 0.0, 50.0, "experimental_rig")
    assert desc["parameters"]["faults.r30a_stuck_at"] == STUCK_AT
    record = run_twin(cfg, faulted, commands, until, SEED, 50.0, 0.0, bag, desc)
    r30a = record.stream("/r30a")
    t = r30a.stamp_ns / 1e9
    assert np.ptp(r30a["adc_code"][t > STUCK_AT + 0.01]) == 0
    assert np.abs(r30a["roll_rate"][(t > STUCK_AT - 1.0) & (t < STUCK_AT)]).min() > 1.0
    wing = record.stream("/wing/state")
    assert wing["spring_locked"][wing.stamp_ns / 1e9 >= LOCK_AT - 1e-6].all()

    same = shadow_cli([str(bag), "--out", str(tmp_path / "same")])
    assert same.code == 0, same.stderr
    assert not same.result["verdict"]["departs"]
    assert same.result["time_history"]["roll_rate"]["rms_over_noise"] < 2.0

    healthy = params_file(tmp_path / "healthy.yaml", {"faults.r30a_stuck_at": 0.0})
    off = shadow_cli([str(bag), "--params-file", str(healthy), "--out", str(tmp_path / "healthy")])
    assert off.code == 1, off.stderr  # (exit 1: it departs)
    assert off.result["verdict"]["departs"]
    assert off.result["time_history"]["roll_rate"]["rms_over_noise"] > 10.0
