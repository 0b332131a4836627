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
"$py" -m pytest -q --durations=25 "$@"
