# Two twins side by side, each in its own namespace (/twin_a/r30a, /twin_b/tunnel/state,
# /twin_a/tunnel/estop, ...), and one Foxglove bridge serving both:
#   rollwing-launch two_twins [config_b:=my_rig.yaml] [port:=8765]
# Each twin runs in real time on wall-clock time (own_clock false) until stopped; watch and
# command both from Foxglove on the bridge (its Service Call and, with --allow-control, Publish
# panels), or from any ROS 2 node on the domain the launcher prints.
launch:
- arg: {name: config_a, default: experimental_rig, description: "twin_a's rig configuration"}
- arg: {name: config_b, default: experimental_rig, description: "twin_b's rig configuration"}
- arg: {name: port, default: "8765", description: "the bridge's WebSocket port"}

- group:
  - push-ros-namespace: {namespace: twin_a}
  - node:
      pkg: rollwing_ros
      exec: sim_node
      name: rollwing_sim
      param:
      - {name: config, value: "$(var config_a)"}

- group:
  - push-ros-namespace: {namespace: twin_b}
  - node:
      pkg: rollwing_ros
      exec: sim_node
      name: rollwing_sim
      param:
      - {name: config, value: "$(var config_b)"}
      - {name: seed, value: 1}

- node:
    pkg: rollwing_ros
    exec: bridge
    name: rollwing_bridge
    args: "--port $(var port)"
