# The calibration's stick model re-fitted on the steady points measured so far
# (rollwing_ros.shadow_live.estimate), with 95 % intervals.

# The stamp of the end of the newest steady point fitted.
std_msgs/Header header

# Parameter names as calibrate writes them (torsional_stiffness, friction.breakaway_moment, ...).
string[] names
# Least-squares values, in each parameter's unit (N m/rad, N m, 1).
float64[] values
# Lower ends of the 95 % intervals.
float64[] ci95_low
# Upper ends of the 95 % intervals.
float64[] ci95_high

# Steady points the fit saw.
uint32 points
# Start and stop events the fit saw.
uint32 events

# Wall time the re-fit took, s.
float64 fit_seconds
