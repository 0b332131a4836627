# Distances to reversal and divergence under the current estimate (rollwing_ros.shadow_live.margins).

std_msgs/Header header

# Measured airspeed now, m/s.
float64 airspeed

# Speeds under the current estimate, m/s (NaN where the model has none below the tunnel's top).
float64 reversal_speed
float64 divergence_speed

# Speed minus airspeed, m/s (negative: past it).
float64 reversal_margin
float64 divergence_margin

# The divergence margin at which the shadow stops the tunnel, m/s (0: the option is off).
float64 stop_margin
