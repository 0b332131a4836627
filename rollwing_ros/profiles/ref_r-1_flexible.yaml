# Reference bags (bags/reference): the paper's tunnel test, 1 m/s steps, at r = -1, flexible: the speed up from rest past reversal, then down again.
name: ref_r-1_flexible
eta_te: {value: 5.0, unit: deg}
gearing_ratio: -1
spring_locked: false
up: {start: {value: 4.0, unit: m/s}, stop: {value: 32.0, unit: m/s}, step: {value: 1.0, unit: m/s}}
down: {start: {value: 31.0, unit: m/s}, stop: {value: 3.0, unit: m/s}, step: {value: 1.0, unit: m/s}}
settle: {tolerance: 0.02, window: 1.0, dwell: 1.5, max_wait: 20.0, speed_tolerance: 0.05}
stuck_threshold: 0.05   # rad/s
repeats: 1
