"""Controllers (no ROS): the adaptive gearing of the leading- and trailing-edge surfaces."""
