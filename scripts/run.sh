#!/usr/bin/env bash
# Set everything up (idempotent) and run the project's main job: the paper's r = 0 flexible tunnel
# test on the twin over ROS 2, recorded to bags/<run>/ with its comparison figure and tables.
# Extra arguments go to the experiment command (e.g. --profile r1_flexible).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)"
bash "$repo/scripts/setup.sh"
cd "$repo"
exec "$repo/.venv/bin/python" -m rollwing_ros.experiment "$@"
