# Distances to reversal and divergence under the current estimate (rollwing_ros.shadow_live.margins).

# The sim time of the twin when they were evaluated.
std_msgs/Header header

# Measured airspeed now, m/s.
float64 airspeed

# Reversal speed under the current estimate, m/s (NaN: none below the tunnel's top speed).
float64 reversal_speed
# Divergence speed of the held wing, m/s (NaN: none below the tunnel's top speed).
float64 divergence_speed

# Reversal speed minus airspeed, m/s (negative: past it).
float64 reversal_margin
# Divergence speed minus airspeed, m/s.
float64 divergence_margin

# The divergence margin at which the shadow stops the tunnel, m/s (0: the option is off).
float64 stop_margin
