"""rollwing_ros: digital twin of the Tang-Li-Dowell rolling wing-fuselage wind-tunnel model.

Every module at this level is a command (``python -m rollwing_ros.<command>``): argument parsing
and a call into the libraries below. Every folder is a library, listed inside out (each uses only
those above it):

- ``aero/``, ``aeroelastic/``: the physics core (numpy/scipy; the paper's equations);
- ``config/``: rig configurations (YAML) and how they are read;
- ``rig/``: what the tunnel has beyond the equations (inertia, friction, tunnel, R30A chain);
- ``control/``, ``sweep/``: pure controllers: adaptive gearing; ramp profiles and the sweep's
  state machine;
- ``interfaces/``: the ROS interfaces as plain data (definitions, classes, stamps, QoS);
- ``bag/``: rosbag2-compatible MCAP, written and read without ROS;
- ``analysis/``: steady points from bags, the model's curves, figures and tables;
- ``ros/``: the nodes and everything that needs rclpy (launcher, graph, experiment);
- ``validation/``: the paper's cases and the reproduction report.

The commands: sim_node, sweep_node, gearing_node (nodes); recorder, replay (bags over ROS);
experiment (the main job); compare (analysis of bags); reproduce (the paper from the physics core);
command (manual commands to the tunnel).
"""

__version__ = "0.1.0"
