"""Bags: rosbag2-compatible MCAP, written (BagWriter) and read for analysis (read_bag) without ROS."""
