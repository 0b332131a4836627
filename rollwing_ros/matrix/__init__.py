"""A test matrix: several tunnel tests (rollwing_ros.experiment runs), run as one campaign.

spec (what to run: the paper's six configurations, or a YAML file), runner (one run: an
experiment in its own process on its own ROS domain), pool (many at once: local workers or a
Dask cluster), progress (one line for the whole campaign), summary (the table of speeds and the
figures in the manner of the paper's Figs. 16 and 17). No rclpy here: each run's ROS graph lives
in its own processes.
"""
