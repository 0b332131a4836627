"""The rig, layer 2: what the tunnel has that the paper's equations do not (no ROS here).

Roll inertia and rolling dynamics, breakaway and sliding friction, tunnel speed dynamics and the
R30A signal chain, stepped together by :class:`rollwing_ros.rig.rig.Rig`.
"""
