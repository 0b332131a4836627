# The numerical study of Tang, Li & Dowell ("Numerical Results for Effectiveness of Control
# Surfaces", Figs. 7-9): the wing of Figs. 5-6 with a flexible root.
name: numerical_study
geometry:
  chord: {value: 10.16, unit: cm}
  span: {value: 10.16, unit: cm}
  fuselage_radius: {value: 1.27, unit: cm}
surfaces:
  # 20 % chord surfaces on the outer half of the span.
  trailing_edge: {chord_fraction: 0.2, span_start: 0.5, span_end: 1.0}
  leading_edge: {chord_fraction: 0.2, span_start: 0.5, span_end: 1.0}
structure:
  elastic_axis: 0.3
  torsional_stiffness: {value: 0.131, unit: kgf*m/rad}
  spring_locked: false
friction:
  moment: {value: 0.0, unit: kgf*m}
air:
  density: {value: 1.225, unit: kg/m^3}
controls:
  eta_te: {value: 1.0, unit: deg}
  gearing_ratio: 0.0
lattice: {km: 40, kn: 10, n_wake: 80, relaxation: 0.992, hinge_rule: overlap}
# No twin section: the twin takes its defaults (rollwing_ros.rig.twin_config), the friction's
# candidate laws off (0); to try one, as in experimental_rig.yaml:
# twin:
#   friction:
#     load_factor: {value: 0.0, unit: 1/Pa}      # kappa 0..0.1: moments x (1 + kappa rho U^2/2)
#     stribeck_speed: {value: 0.0, unit: rad/s}  # p_S 0..100: M_s + (M_b-M_s) exp(-(p/p_S)^2)
#     viscous: {value: 0.0, unit: N*m*s/rad}     # c_v 0..0.1: + c_v |p| while rolling
#   faults:                                     # each time in s since the reset, 0: off
#     spring_lock_at: {value: 0.0, unit: s}      # (rollwing_ros.rig.faults.FaultSchedule)
