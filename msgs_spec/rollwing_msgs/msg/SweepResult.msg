# Result of a complete airspeed sweep (rising then falling branch).
# Speeds not found in the sweep are NaN.

# Time the sweep finished.
std_msgs/Header header

# Name of the sweep profile that was run.
string profile

# Trailing-edge flap deflection during the sweep, rad; trailing edge down positive. As the rig
# applied it (its /wing/state while the points were measured), not as the profile asked; NaN if
# it varied from point to point (adaptive gearing) or the rig did not report it.
float64 eta_te

# Gearing ratio r = eta_le / eta_te as applied, dimensionless (NaN if eta_te was 0 or varied).
float64 gearing_ratio

# True if the torsion spring was locked (rigid wing) during the sweep, as the rig reported it.
bool spring_locked

# Airspeed at which the wing started rolling on the rising branch, m/s (NaN if none).
float64 start_speed

# Airspeed at which the wing stopped rolling on the falling branch, m/s (NaN if none).
float64 stop_speed

# Airspeed band [low, high] where friction held the wing stuck on the rising branch, m/s.
float64[2] friction_band_rising

# Airspeed band [low, high] where friction held the wing stuck on the falling branch, m/s.
float64[2] friction_band_falling

# Airspeed at which the roll rate changed sign on the rising branch, m/s (NaN if none).
float64 reversal_speed_rising

# Airspeed at which the roll rate changed sign on the falling branch, m/s (NaN if none).
float64 reversal_speed_falling

# All steady points of the sweep, in the order they were taken.
SweepPoint[] points
