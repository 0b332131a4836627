# Command to the wind-tunnel fan controller.

# Time the command was issued.
std_msgs/Header header

# Requested free-stream airspeed in the test section, m/s.
float64 airspeed_setpoint

# Name of the controller that sends the command. While a controller holds the claim on the
# tunnel (service tunnel/claim), the twin rejects commands from any other name. Empty: anonymous
# (accepted only while nobody holds a claim).
string controller

# The sender's count of its commands, 1, 2, 3, ... (0: not numbered). The twin counts a gap in a
# controller's numbers as commands dropped on the way (QoS), so that every command is accounted
# for: applied, rejected or dropped.
uint64 sequence
