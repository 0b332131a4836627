# Adaptive gearing (issue 6): the tunnel ramps up through the r = 0 reversal speed and down again
# while the gearing node (python -m rollwing_ros.gearing_node, mode max_roll) sets the surfaces.
# Run: python -m rollwing_ros.experiment --profile adaptive_max_roll --gearing max_roll
name: adaptive_max_roll
command_surfaces: false
eta_te: {value: 5.0, unit: deg}     # recorded only: the gearing node sets the surfaces
gearing_ratio: 0.0
spring_locked: false
up: {start: {value: 5.0, unit: m/s}, stop: {value: 35.0, unit: m/s}, step: {value: 1.0, unit: m/s}}
down: {start: {value: 34.0, unit: m/s}, stop: {value: 5.0, unit: m/s}, step: {value: 1.0, unit: m/s}}
settle: {tolerance: 0.02, window: 1.0, dwell: 2.0, max_wait: 20.0, speed_tolerance: 0.05}
stuck_threshold: 0.05
repeats: 1
