# Command to the wing control surfaces (flaps on the leading and trailing edge).

# Time the command was issued.
std_msgs/Header header

# Trailing-edge flap deflection eta_te, rad; trailing edge down is positive.
float64 eta_te

# Leading-edge flap deflection eta_le, rad; leading edge up is positive.
float64 eta_le
