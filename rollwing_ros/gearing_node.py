"""Adaptive gearing of the control surfaces (rollwing_ros.ros.nodes.gearing_node): ``python -m rollwing_ros.gearing_node --ros-args ...``."""

from __future__ import annotations

import sys

from rollwing_ros.ros.nodes.gearing_node import main

if __name__ == "__main__":
    sys.exit(main())
