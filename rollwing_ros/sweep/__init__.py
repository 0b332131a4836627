"""Tunnel ramps (layer 3/4, no ROS): ramp profiles, steady-point judgement and the sweep's results."""
