# The calibration's stick model re-fitted on the steady points measured so far
# (rollwing_ros.shadow_live.estimate), with 95 % intervals.

std_msgs/Header header

# Parameter names as calibrate writes them (torsional_stiffness, friction.breakaway_moment, ...).
string[] names
float64[] values
float64[] ci95_low
float64[] ci95_high

# Steady points and start/stop events the fit saw.
uint32 points
uint32 events

# Wall time the re-fit took, s.
float64 fit_seconds
