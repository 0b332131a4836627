# The live shadow's prediction beside the measurement, one message per residual block
# (rollwing_ros.shadow_live; roll rates REP 103 as /r30a publishes them, rad/s).

# The stamp of the block's last measured R30A sample.
std_msgs/Header header

# R30A samples paired in the block.
uint32 samples

# Measured airspeed at the block's end, m/s (from the rig's /tunnel/state).
float64 airspeed

# Block means: the rig's R30A roll rate, the twin's, and measured minus predicted.
float64 measured_roll_rate
float64 predicted_roll_rate
float64 residual

# The residual over its scale (noise of a block mean and the calibration's discrepancy).
float64 normalised_residual
float64 scale

# The two one-sided CUSUM statistics on the normalised residual, and the alarm threshold.
float64 cusum_high
float64 cusum_low
float64 threshold

# The twin's regime at the block's end (rollwing_msgs/WingState REGIME_*).
uint8 predicted_regime
