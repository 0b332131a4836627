"""The ROS interfaces as plain Python data, without rclpy: message definitions and classes by type
name, stamps <-> seconds, and QoS profiles as rosbag2 records them. The bags, the analysis and the
nodes share these."""
