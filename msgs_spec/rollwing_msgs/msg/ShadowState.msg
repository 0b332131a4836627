# The live shadow's prediction beside the measurement, one message per residual block
# (rollwing_ros.shadow_live; roll rates REP 103 as /r30a publishes them, rad/s).

# The stamp of the block's last measured R30A sample.
std_msgs/Header header

# R30A samples paired in the block.
uint32 samples

# Measured airspeed at the block's end, m/s (from the rig's /tunnel/state).
float64 airspeed

# Block mean of the rig's R30A roll rate, rad/s.
float64 measured_roll_rate
# Block mean of the twin's (noise-free R30A) roll rate, rad/s.
float64 predicted_roll_rate
# Median over the block of measured minus predicted, rad/s.
float64 residual

# The residual over its scale.
float64 normalised_residual
# The scale: the calibration's scatter of a rate and the noise of a block median, rad/s.
float64 scale

# The upper one-sided CUSUM statistic on the normalised residual.
float64 cusum_high
# The lower one-sided CUSUM statistic.
float64 cusum_low
# The decision interval: an alarm when either statistic passes it.
float64 threshold

# The twin's regime at the block's end (rollwing_msgs/WingState REGIME_*).
uint8 predicted_regime
