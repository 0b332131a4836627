# One steady point of an airspeed sweep (element of SweepResult.points).

# Branch value: point taken while the airspeed was increasing.
uint8 BRANCH_RISING=0
# Branch value: point taken while the airspeed was decreasing.
uint8 BRANCH_FALLING=1

# Mean measured airspeed over the averaging window, m/s.
float64 airspeed

# Mean roll rate over the averaging window, rad/s.
float64 roll_rate

# Standard deviation of the roll rate over the averaging window, rad/s.
float64 roll_rate_std

# Roll helix angle p l / U (l: wing semi-span reference length), dimensionless.
float64 roll_helix

# Sweep branch, one of the BRANCH_* constants above.
uint8 branch

# True if the wing stayed stuck (static friction) at this point.
bool stuck

# Time at the end of the averaging window.
builtin_interfaces/Time stamp
