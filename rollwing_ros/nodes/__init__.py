"""ROS 2 nodes: thin adapters over rclpy (layer 3). No physics here."""
