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
  trailing_edge: {chord_fraction: 0.17028, span_start: 0.0, span_end: 1.0}
  leading_edge: {chord_fraction: 0.17028, span_start: 0.0, span_end: 1.0}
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
