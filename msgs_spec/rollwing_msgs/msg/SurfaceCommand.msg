# Command to the wing control surfaces (flaps on the leading and trailing edge).

# Time the command was issued.
std_msgs/Header header

# Trailing-edge flap deflection eta_te, rad; trailing edge down is positive.
float64 eta_te

# Leading-edge flap deflection eta_le, rad; leading edge up is positive.
float64 eta_le

# Name of the controller that sends the command. While a controller holds the claim on the
# surfaces (service tunnel/claim), the twin rejects commands from any other name. Empty: anonymous
# (accepted only while nobody holds a claim).
string controller

# The sender's count of its commands, 1, 2, 3, ... (0: not numbered). The twin counts a gap in a
# controller's numbers as commands dropped on the way (QoS), so that every command is accounted
# for: applied, rejected or dropped.
uint64 sequence
