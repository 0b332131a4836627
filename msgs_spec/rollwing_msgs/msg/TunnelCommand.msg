# Command to the wind-tunnel fan controller.

# Time the command was issued.
std_msgs/Header header

# Requested free-stream airspeed in the test section, m/s.
float64 airspeed_setpoint
