"""The ROS 2 side: the nodes (thin adapters over rclpy: parameters, messages, QoS, time; no
physics), the recorder and replayer, a node launcher and a graph helper, and the experiment that
runs them together as separate processes."""
