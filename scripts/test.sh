#!/usr/bin/env bash
# Set everything up (idempotent) and run the checks: ruff, mypy, then the whole pytest suite.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)"
bash "$repo/scripts/setup.sh"
cd "$repo"
py="$repo/.venv/bin/python"
"$py" -m ruff check rollwing_ros tests scripts
"$py" -m ruff format --check rollwing_ros tests scripts
"$py" -m mypy rollwing_ros
# two workers (pytest-xdist), a test file each at a time: the ROS tests mostly wait on processes
# and discovery, so the suite takes about 11 minutes instead of 16 here (tests/conftest.py gives
# each worker its own ROS domains; -n 0 after this script's name runs it in one process)
"$py" -m pytest -q -n 2 --dist loadfile --durations=25 "$@"
