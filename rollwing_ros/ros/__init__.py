"""The ROS 2 side, in three folders, inside out: ``plumbing`` (QoS, inboxes, CDR, flow control,
the launcher and graph helper, a node's command line, discovery, supervision), ``nodes`` (thin
adapters over rclpy: parameters, messages, QoS, time; no physics: the twin, the sweep, the gearing
node, the recorder, the replayer, the Foxglove bridge) and ``jobs`` (the experiment that runs them
together as separate processes, the manual command tool, the calibrate command's inputs)."""
