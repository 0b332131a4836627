# The wind-tunnel model of Tang, Li & Dowell ("Experimental Model and Measurements" and
# "Theoretical and Experimental Correlation"). Units are stated on every dimensional value;
# "kgf" is kilogram-force (1 kgf = 9.80665 N), the paper's "kg".
name: experimental_rig
geometry:
  chord: {value: 10.16, unit: cm}            # c, including both control surfaces
  span: {value: 10.16, unit: cm}             # l, each wing
  fuselage_radius: {value: 1.27, unit: cm}   # r_f: fuselage diameter 2.54 cm
surfaces:
  # 1.73 cm of 10.16 cm = 17.03 % c, full span, hinged at the leading and trailing edges.
  # effectiveness: factor on the aerodynamic effect of a rotation (1.0: the paper's model, thin-
  # airfoil theory; hinge-gap and viscous losses make it < 1: rollwing_ros.aero.lattice).
  trailing_edge: {chord_fraction: 0.17028, span_start: 0.0, span_end: 1.0, effectiveness: 1.0}
  leading_edge: {chord_fraction: 0.17028, span_start: 0.0, span_end: 1.0, effectiveness: 1.0}
structure:
  elastic_axis: 0.25                                   # x_e/c: the flat spring at c/4
  torsional_stiffness: {value: 0.032, unit: kgf*m/rad} # measured K_alpha (printed "kg/rad")
  spring_locked: false                                 # true: the rigid case
friction:
  moment: {value: 0.00021, unit: kgf*m}                # M_d averaged over r (printed "kg m")
air:
  density: {value: 1.225, unit: kg/m^3}                # not printed: standard sea-level air
controls:
  eta_te: {value: 5.0, unit: deg}
  gearing_ratio: 0.0                                   # r = eta_le/eta_te
lattice: {km: 40, kn: 10, n_wake: 80, relaxation: 0.992, hinge_rule: overlap}
# What the tunnel has that the paper's model does not (rollwing_ros.rig); see the modules' docs.
twin:
  aero_model: rom             # rom (Eq. 17, real time with margin) or full (Eq. 16)
  rom_modes: 32               # transient error 0.1 % (tau >= 1), steady state exact: REPRODUCTION.md
  front_body_length: {value: 0.15, unit: m}   # rotating front fuselage, for the roll inertia
  friction:
    start_speed: {value: 10.3, unit: m/s}     # breakaway calibrated here at r = 0 (Eqs. 24-25)
    stop_speed: {value: 5.4, unit: m/s}       # sliding friction calibrated here at r = 0
    # Candidate friction laws, each off (0) by default; the moments above are those at q = 0
    # (rollwing_ros.rig.twin_config.FrictionSpec, equations and sources in rollwing_ros.rig.loop):
    # load_factor: {value: 0.0, unit: 1/Pa}      # kappa 0..0.1: moments x (1 + kappa rho U^2/2)
    # stribeck_speed: {value: 0.0, unit: rad/s}  # p_S 0..100: M_s + (M_b-M_s) exp(-(p/p_S)^2)
    # viscous: {value: 0.0, unit: N*m*s/rad}     # c_v 0..0.1: + c_v |p| while rolling
  torsion_inertia: 0.0        # kg m^2 (0: quasi-static torsion as in the paper)
  torsion_damping: 0.0        # N m s/rad
  tunnel: {time_constant: 1.5, max_rate: 1.0, max_speed: {value: 40.0, unit: m/s}}
  max_deflection: {value: 20.0, unit: deg}     # hard limit: run time may only lower it
  # The interlock chain (rollwing_ros.rig.safety). The top speed above and max_deflection are
  # its hard limits. Trip limits: well above what the paper's sweeps to 32 m/s reach (the reference
  # bags: |p| up to 26.4 rad/s at r = -1, |twist| up to 0.12 rad), below divergence.
  safety:
    command_timeout: {value: 2.0, unit: s}        # lease of a command (sim time); 0: no watchdog
    wall_grace: {value: 1.0, unit: s}             # a lease also needs this much wall time
    estop_deceleration: {value: 3.0, unit: m/s^2} # fan run-down on an emergency stop
    trip_roll_rate: {value: 60.0, unit: rad/s}
    trip_twist: {value: 20.0, unit: deg}
    overspeed_margin: {value: 1.0, unit: m/s}
    reset_speed: {value: 0.5, unit: m/s}          # reset an emergency stop only below this
  r30a:
    sample_rate: 1000.0       # Hz
    excitation_voltage: 3.0   # V rms
    sensitivity: 0.131        # V/V per rad (2.29 mV/V/deg)
    gain: 20.0
    adc_bits: 16
    adc_range: 10.0           # V (bipolar)
    noise_rms: 0.001          # V at the ADC
    excitation_noise_rms: 0.001
    excitation_filter_time: 0.1   # s, low-pass on the excitation reference
    rate_bandwidth: 10.0      # Hz, alpha-beta tracker
  # Scheduled faults (rollwing_ros.rig.faults.FaultSchedule; node parameters faults.*), each at
  # a time in s of sim time since the rig's reset, 0: off (the default):
  # faults:
  #   spring_lock_at: {value: 0.0, unit: s}     # the torsion spring locks, uncommanded
  #   r30a_stuck_at: {value: 0.0, unit: s}      # the R30A's ADC code and output voltage freeze
  #   r30a_jump_at: {value: 0.0, unit: s}       # the reading steps by r30a_jump_angle
  #   r30a_jump_angle: {value: 0.05, unit: rad}
  #   r30a_noise_at: {value: 0.0, unit: s}      # both noise levels times r30a_noise_factor
  #   r30a_noise_factor: 4.0
