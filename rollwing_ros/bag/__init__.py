"""Bags (layer 4): rosbag2-compatible MCAP, written and read without ROS where possible."""
