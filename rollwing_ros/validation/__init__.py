"""Reproduction of the paper's printed numbers and figures from the physics core (no ROS)."""
