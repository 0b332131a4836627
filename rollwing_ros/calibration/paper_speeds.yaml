# Every experimental speed that Tang, Li & Dowell print ("Experimental and Theoretical Study on
# Rolling Effectiveness of Multiple Control Surfaces", the text with Figs. 10-15): the experimental
# rig, eta_te = 5 deg, flexible spring. For the rigid cases (Figs. 11, 13, 15) the text prints no
# speed ("a similar result"), so there is no rigid entry; the figures' points are not digitised.
# Read with rollwing_ros.calibration.speeds; used by python -m rollwing_ros.calibrate --speeds.
source: Tang, Li & Dowell, text with Figs. 10, 12 and 14
unit: m/s
# Assumed (not printed): the paper calls its speeds "about"; 0.3 m/s is taken as the standard
# deviation of each (the speed resolution of a hand-set tunnel and of reading a roll-rate trace).
uncertainty: 0.3
# Assumed (not printed): the sweeps' turning and end speeds, those of the shipped profiles
# (rollwing_ros/profiles/r*_flexible.yaml). Every printed speed lies between them.
top_speed: 32.0
low_speed: 3.0
eta_te: {value: 5.0, unit: deg}
runs:
  - name: r0_flexible
    gearing_ratio: 0
    spring_locked: false
    # "The starting flow velocity is about U_d = 10.3 m/s and the stopping flow velocity is about
    # 5.4 m/s"; reversal "from U = 21.6 -> 24 m/s for increasing flow velocity, and
    # U = 21.5 -> 23.7 m/s for decreasing flow velocity".
    rising: {start: 10.3, band: [21.6, 24.0]}
    falling: {band: [21.5, 23.7], stop: 5.4}
    # the paper's theory with friction: "the theoretical reversal flow velocity is in a range from
    # U = 21.5 -> 25 m/s for dry friction damping included" (for comparison only, never fitted)
    theory: {band: [21.5, 25.0]}
    where: text with Fig. 10
  - name: r1_flexible
    gearing_ratio: 1
    spring_locked: false
    # "starting flow velocity is about U_d = 7.5 m/s and the stopping flow velocity is about
    # 5.2 m/s"; reversal "in a range from U = 26.5 -> 27.6 m/s for both increasing and decreasing".
    rising: {start: 7.5, band: [26.5, 27.6]}
    falling: {band: [26.5, 27.6], stop: 5.2}
    # "the theoretical reversal flow velocity is in a range from U = 25 -> 27 m/s"
    theory: {band: [25.0, 27.0]}
    where: text with Fig. 12
  - name: r-1_flexible
    gearing_ratio: -1
    spring_locked: false
    # "starting flow velocity is about U_d = 12 m/s"; reversal "from U = 17.2 -> 21 m/s for
    # increasing flow velocity"; "For decreasing flow velocity, the stopping flow velocity is at
    # 19.1 m/s" (no falling band printed).
    rising: {start: 12.0, band: [17.2, 21.0]}
    falling: {stop: 19.1}
    # "The theoretical reversal flow velocity is from U = 19 -> 23 m/s"
    theory: {band: [19.0, 23.0]}
    where: text with Fig. 14
