# Progress of a running airspeed sweep.

# Time of the status report.
std_msgs/Header header

# Name of the sweep profile being run.
string profile

# Current phase of the sweep state machine (e.g. "rising", "dwell", "measuring", "done", or
# "failed": the sweep stopped, see reason).
string phase

# Why the sweep failed (phase "failed"), e.g. the rig's reason for rejecting a command.
string reason

# Index of the current point, 0-based.
uint32 point_index

# Total number of points in the profile.
uint32 point_count

# Current branch, one of SweepPoint.BRANCH_* (0 rising, 1 falling).
uint8 branch

# Current airspeed setpoint, m/s.
float64 airspeed_setpoint

# Current measured airspeed, m/s.
float64 airspeed

# Current measured roll rate, rad/s.
float64 roll_rate

# True once the current point has met the steadiness criterion.
bool steady
