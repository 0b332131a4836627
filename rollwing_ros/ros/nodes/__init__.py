"""The ROS 2 nodes: the twin (sim node, its parameter table and interlock services), the sweep
controller, the gearing node, the recorder, the replayer and the Foxglove bridge. Each is a thin
adapter over the libraries below ros/; they import the plumbing, never a job."""
