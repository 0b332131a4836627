# One scripted tunnel test (python -m rollwing_ros.experiment runs this file; so does
#   rollwing-launch experiment profile:=r0_flexible bag:=bags/my_run
# by hand). The twin owns the clock and starts in real time (the experiment then lets it run as
# fast as its lossless readers take its data), the recorder records every topic into $(var bag),
# the sweep ramps the tunnel up and down once the recorder listens. With use_gearing:=true the
# adaptive gearing node sets the surfaces (use a profile with command_surfaces: false); with
# live:=true the Foxglove bridge serves the run on ws://127.0.0.1:$(var live_port).
launch:
- arg: {name: profile, default: r0_flexible, description: "ramp profile: a shipped name or a YAML path"}
- arg: {name: bag, default: "bags/$(var profile)", description: "the bag folder the recorder writes"}
- arg: {name: config, default: experimental_rig, description: "rig configuration: a name in rollwing_ros/config or a YAML path"}
- arg: {name: r30a_rate, default: "1000.0", description: "R30A sample rate, Hz"}
- arg: {name: time_scale, default: "1.0", description: "sim seconds per wall second once the twin takes commands (0: as fast as its lossless readers take its data; the experiment sets 0 once the sweep has begun)"}
- arg: {name: exit_when_done, default: "true", description: "the sweep exits once its result is in the bag, and the launch with it (the experiment, which stops the graph itself, sets false)"}
- arg: {name: use_gearing, default: "false", description: "start the adaptive gearing node"}
- arg: {name: gearing_mode, default: max_roll, description: "max_roll or least_deflection"}
- arg: {name: live, default: "false", description: "start the Foxglove bridge"}
- arg: {name: live_port, default: "8765", description: "the bridge's WebSocket port"}

- node:
    pkg: rollwing_ros
    exec: sim_node
    name: rollwing_sim
    param:
    - {name: config, value: "$(var config)"}
    - {name: own_clock, value: true}
    - {name: time_scale, value: "$(var time_scale)"}
    - {name: reliable_sensors, value: true}
    - {name: r30a.sample_rate, value: "$(var r30a_rate)"}

- node:
    pkg: rollwing_ros
    exec: recorder
    name: rollwing_recorder
    args: "--output '$(var bag)'"

- node:
    pkg: rollwing_ros
    exec: gearing_node
    name: rollwing_gearing
    if: "$(var use_gearing)"
    param:
    - {name: mode, value: "$(var gearing_mode)"}
    - {name: wait_for_recorder, value: rollwing_recorder}

- node:
    pkg: rollwing_ros
    exec: sweep_node
    name: rollwing_sweep
    on_exit: shutdown
    param:
    - {name: profile, value: "$(var profile)"}
    - {name: rig_config, value: "$(var config)"}
    - {name: wait_for_recorder, value: rollwing_recorder}
    - {name: exit_when_done, value: "$(var exit_when_done)"}

- node:
    pkg: rollwing_ros
    exec: bridge
    name: rollwing_bridge
    if: "$(var live)"
    args: "--port $(var live_port)"
