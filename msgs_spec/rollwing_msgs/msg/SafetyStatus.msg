# The tunnel's interlock chain: watchdog, emergency stop, trips and the controller claims.
# Published latched (transient local) by the twin on every change and once a second.

# Time of the report (the twin's clock).
std_msgs/Header header

# Overall state, one of the STATE_* constants.
uint8 state
# In service.
uint8 STATE_OK = 0
# The command lease ran out: the tunnel runs down and the surfaces return to neutral.
uint8 STATE_WATCHDOG = 1
# Emergency stop (by the service or by a trip): latched until tunnel/reset.
uint8 STATE_ESTOP = 2

# Why the tunnel is in this state (empty when OK).
string reason

# Claim epoch: 0 until the first emergency stop; every emergency stop (or trip) and every reset
# adds one. Every claim and lease ends with the stop, and after its reset the twin takes commands
# only from a controller that claimed in the current epoch (anonymous commands only in epoch 0):
# resetting a stop restarts nothing (ISO 13850). A controller compares it with the epoch its
# claim was granted in: a different one means its claim is void.
uint32 claim_epoch

# Controller holding the claim on the tunnel (empty: none).
string tunnel_owner
# Controller holding the claim on the surfaces (empty: none).
string surfaces_owner

# Command lease: sim seconds a command holds without a fresh one (0: watchdog disabled).
float64 command_timeout

# Top speed of the rig configuration, m/s: the hard limit (read-only).
float64 hard_max_speed
# Top speed in force, m/s (at run time it may only be lowered).
float64 max_speed
# Deflection limit of the rig configuration, rad: the hard limit (read-only).
float64 hard_max_deflection
# Deflection limit in force, rad (at run time it may only be lowered).
float64 max_deflection

# |roll rate| that trips the emergency stop, rad/s.
float64 trip_roll_rate
# |twist| that trips the emergency stop, rad.
float64 trip_twist

# Times the watchdog ran the tunnel down or returned the surfaces, since the twin started.
uint32 watchdog_events
# Emergency stops (by the service, by a trip or by a lost supervisor).
uint32 emergency_stops
# Emergency stops started by a trip.
uint32 trips
# Commands applied.
uint64 commands_applied
# Commands rejected, each with a logged reason.
uint64 commands_rejected
# Commands dropped on the way: numbers missing from a controller's sequence (one count over both
# command topics), from the first number its claim announced (else from its first command that
# arrived). A command that arrives late (after a later one on the other topic) is taken off again.
uint64 commands_dropped

# The reason the last command or parameter change was rejected (empty: none yet).
string last_rejection
# Who sent that command (empty for a parameter change or an anonymous command): a controller
# sees from this and the sequence number that its own command was refused.
string last_rejected_controller
# The sequence number of that command (0: none given).
uint64 last_rejected_sequence

# Process id of the twin that publishes this (for spotting a second twin on the domain).
uint32 pid
# Wall time that twin started, ns since the epoch.
int64 started_ns
