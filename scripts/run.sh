#!/usr/bin/env bash
# Set everything up (idempotent) and run the project's main job.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)"
bash "$repo/scripts/setup.sh"
cd "$repo"
exec "$repo/.venv/bin/python" -m rollwing_ros.reproduce --out "$repo/reproduction" "$@"
