#!/usr/bin/env bash
# Re-record the fault bags of bags/faults (the live shadow's tests and benchmark replay them):
# the reference profile ref_r0_flexible (R30A 100 Hz as /r30a/block, state 20 Hz), each with one
# departure from the nominal twin. Breakaway +30 %: 1.3 times the nominal 0.0061995 N m that the
# start speed 10.3 m/s gives (the sliding moment kept at its nominal 0.0019184 N m).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
OUT=bags/faults
common=(--profile ref_r0_flexible --bags "$OUT" --r30a-rate 100 --sim-param state_rate:=20.0)
rm -rf "$OUT"/breakaway130 "$OUT"/te080 "$OUT"/lock150 "$OUT"/stuck250
$PY -m rollwing_ros.experiment "${common[@]}" --name breakaway130 \
    --sim-param friction.breakaway_moment:=0.00805929 --sim-param friction.sliding_moment:=0.00191845
$PY -m rollwing_ros.experiment "${common[@]}" --name te080 --sim-param effectiveness.trailing_edge:=0.8
$PY -m rollwing_ros.experiment "${common[@]}" --name lock150 --sim-param faults.spring_lock_at:=150.0
$PY -m rollwing_ros.experiment "${common[@]}" --name stuck250 --sim-param faults.r30a_stuck_at:=250.0
rm -f "$OUT"/*/comparison.*
rm -rf "$OUT"/.*_logs
