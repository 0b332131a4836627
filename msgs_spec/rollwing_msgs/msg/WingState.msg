# Ground-truth state of the simulated rolling wing (not available to the DAQ).
# Units are SI, angles in radians; roll is positive right wing down (REP 103,
# rotation about the body x axis pointing forward).

# Regime value: static friction holds the wing, roll rate is zero.
uint8 REGIME_STUCK=0
# Regime value: the wing is rolling (kinetic friction).
uint8 REGIME_ROLLING=1
# Regime value: the elastic twist diverged (beyond the structural model's validity).
uint8 REGIME_DIVERGED=2

# Simulation time of the state.
std_msgs/Header header

# Roll angle phi, rad.
float64 roll_angle

# Roll rate p = d(phi)/dt, rad/s.
float64 roll_rate

# Roll acceleration d(p)/dt, rad/s^2.
float64 roll_acceleration

# Elastic twist alpha of the wing (nose up positive), rad.
float64 twist

# Free-stream airspeed seen by the wing, m/s.
float64 airspeed

# Trailing-edge flap deflection, rad; trailing edge down is positive.
float64 eta_te

# Leading-edge flap deflection, rad; leading edge up is positive.
float64 eta_le

# Aerodynamic roll moment about the roll axis, N m.
float64 aero_roll_moment

# Bearing friction moment about the roll axis (opposes motion), N m.
float64 friction_moment

# Aerodynamic moment about the elastic (twist) axis, N m.
float64 twist_moment

# True if the torsion spring is locked (rigid wing, twist held at zero).
bool spring_locked

# Motion regime, one of the REGIME_* constants above.
uint8 regime
