# The adaptive gearing schedule the gearing node applies (published latched for recording).
#
# Surface rotations as functions of the measured airspeed, from the steady aeroelastic model.
# Rotations in radians: eta_te positive trailing edge down, eta_le positive leading edge up.

# Time the schedule was made.
std_msgs/Header header

# Schedule: "max_roll" (each surface at its limit, signed by its sensitivity) or
# "least_deflection" (the target roll rate with the least total rotation).
string mode

# Deflection limit of the trailing-edge surface, rad.
float64 eta_te_max

# Deflection limit of the leading-edge surface, rad.
float64 eta_le_max

# Target roll rate for least_deflection, rad/s (paper sign: positive raises the right wing).
float64 target_roll_rate

# Hysteresis around each switching speed, m/s.
float64 hysteresis

# Airspeeds where the trailing-edge sensitivity changes sign (r flips there), m/s.
float64[] switching_speeds

# Airspeed grid of the schedule, m/s.
float64[] airspeed

# Trailing-edge rotation at each grid airspeed, rad.
float64[] eta_te

# Leading-edge rotation at each grid airspeed, rad.
float64[] eta_le

# Roll rate the model predicts at each grid airspeed without friction, rad/s (paper sign).
float64[] roll_rate
