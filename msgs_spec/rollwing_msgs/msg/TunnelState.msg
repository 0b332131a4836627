# Measured state of the wind tunnel test section.

# Measurement time.
std_msgs/Header header

# Measured free-stream airspeed in the test section, m/s.
float64 airspeed

# Airspeed setpoint currently applied by the fan controller, m/s.
float64 airspeed_setpoint

# Free-stream dynamic pressure q = rho U^2 / 2, Pa.
float64 dynamic_pressure

# Free-stream air density, kg/m^3.
float64 air_density
