rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 10501297516
  starting_time:
    nanoseconds_since_epoch: 1797134264470122462
  message_count: 101050
  topics_with_message_count:
  - topic_metadata:
      name: /diagnostics
      type: diagnostic_msgs/msg/DiagnosticArray
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_5a8a36efb05fb25070fa0fb3810290c0e6cd4862b54a8fb975a1ee8dc55a333e
    message_count: 32
  - topic_metadata:
      name: /clock
      type: rosgraph_msgs/msg/Clock
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564
    message_count: 27427
  - topic_metadata:
      name: /r30a
      type: rollwing_msgs/msg/R30AChannel
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_d8f9e4d1db652b7adc2a45dbb664953f31e042d2782cf179e1b60ea68ddfdb8e
    message_count: 55087
  - topic_metadata:
      name: /tunnel/state
      type: rollwing_msgs/msg/TunnelState
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: best_effort
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_d86ddb9073a5bd4d777454a635b9ac7120a76cf3a1028c0ffb1b20becce5a81d
    message_count: 9135
  - topic_metadata:
      name: /wing/state
      type: rollwing_msgs/msg/WingState
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_2a0c996561630e2e18f596a8dfb4e0fbc592b88841a08bbe2beece0b6f49fc2a
    message_count: 9135
  - topic_metadata:
      name: /surfaces/command
      type: rollwing_msgs/msg/SurfaceCommand
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_2413baf63096ade4c537e8698164160cffd519199e59b919d7af9bc0ddfc3b7b
    message_count: 29
  - topic_metadata:
      name: /sweep/result
      type: rollwing_msgs/msg/SweepResult
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: transient_local
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_a24508d5ffceebaf852e6ff6a896f9d26f546ad9d7b7c409abdc83af234a56df
    message_count: 1
  - topic_metadata:
      name: /sweep/status
      type: rollwing_msgs/msg/SweepStatus
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_9d6be873ecd0c77e40f5017711857562b377651f2a4f4707876ab99b972a777b
    message_count: 117
  - topic_metadata:
      name: /tunnel/command
      type: rollwing_msgs/msg/TunnelCommand
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_a1fb8eeef63f019373da4764e2ba951c98d7cc0cc8ae974080b5db0961898b05
    message_count: 87
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - ref_r1_flexible_0.mcap
  files:
  - path: ref_r1_flexible_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1797134264470122462
    duration:
      nanoseconds: 10501297516
    message_count: 101050
  custom_data:
    rollwing.received/diagnostics: '32'
    rollwing.lost/diagnostics: '55'
    rollwing.received/clock: '27427'
    rollwing.lost/clock: '0'
    rollwing.received/r30a: '55087'
    rollwing.lost/r30a: '0'
    rollwing.received/tunnel/state: '9135'
    rollwing.lost/tunnel/state: '0'
    rollwing.received/wing/state: '9135'
    rollwing.lost/wing/state: '0'
    rollwing.received/surfaces/command: '29'
    rollwing.lost/surfaces/command: '0'
    rollwing.received/sweep/result: '1'
    rollwing.lost/sweep/result: '0'
    rollwing.received/sweep/status: '117'
    rollwing.lost/sweep/status: '0'
    rollwing.received/tunnel/command: '87'
    rollwing.lost/tunnel/command: '0'
  ros_distro: jazzy
