"""Analysis of recorded tunnel tests, without ROS: steady points from a bag, the model's curves to
compare them with, the figure and the tables. The paper's printed numbers are not imported here:
the compare command passes them in (rollwing_ros.validation.paper)."""
