"""The rig: what the tunnel has that the paper's equations do not (no ROS here; the physics core,
rollwing_ros.aero and rollwing_ros.aeroelastic, below it, the ROS nodes above).

Roll inertia (inertia) and rolling dynamics with breakaway and sliding friction (loop), tunnel
speed dynamics (tunnel, its compiled law in tunnel_law) and the R30A signal chain (r30a: the
sensor and front end in rvdt, the rate tracker in rate_tracker, their exponential means in ema,
the channel's parameters in r30a_model), stepped together by :class:`rollwing_ros.rig.rig.Rig`;
the twin's configuration section in twin_config. The parameter modules (tunnel, r30a_model,
twin_config) load no compiled kernel, so that what only reads a configuration starts quickly.
"""
