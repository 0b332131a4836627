"""The sweep controller (rollwing_ros.ros.nodes.sweep_node): ``python -m rollwing_ros.sweep_node --ros-args ...``."""

from __future__ import annotations

import sys

from rollwing_ros.ros.nodes.sweep_node import main

if __name__ == "__main__":
    sys.exit(main())
