# The live shadow's verdict on the rig (latched on /shadow/verdict; also a /diagnostics status).

# The rig follows the twin.
uint8 OK=0
# The rig departs; the pattern does not tell the cause yet (cause "pending").
uint8 WARN=1
# The rig departs, with the cause named (or "unknown" when nothing explains it).
uint8 ERROR=2

# When the verdict was reached: the stamp of the measured sample that decided it.
std_msgs/Header header

# OK, WARN or ERROR.
uint8 level

# The likely cause: "" while OK; pending (WARN), friction, effectiveness, spring_lock,
# sensor_stuck, sensor_jump, sensor_noise, or unknown when nothing explains the pattern.
string cause

# One sentence for the engineer: what departed, where, by how much.
string message

# Sim time since the shadow's origin at which the alarm was raised (s; 0 while OK).
float64 alarm_time

# The alarm's designed false-alarm rate on the nominal rig, per hour of test.
float64 false_alarm_rate_per_hour
