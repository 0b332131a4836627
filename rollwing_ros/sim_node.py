"""The twin on ROS 2 (rollwing_ros.ros.nodes.sim_node): ``python -m rollwing_ros.sim_node --ros-args ...``."""

from __future__ import annotations

import sys

from rollwing_ros.ros.nodes.sim_node import main

if __name__ == "__main__":
    sys.exit(main())
