rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 8195906518
  starting_time:
    nanoseconds_since_epoch: 1797808816183301100
  message_count: 8528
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
    message_count: 38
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
      type_description_hash: RIHS01_94b489bcc00df102c8c06d880f6653100f2b820aa0a7578d63bfd49b3b453382
    message_count: 49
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
      type_description_hash: RIHS01_77e0d40afea512aa86d5f822562e4d09401d6a6e1871f5f5b6ab317d2ee2ebbc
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
      type_description_hash: RIHS01_6b318ab8a395a096303fdc5b0afafe3ac96a63d6985ed8cf69eb0dcb7258e6ab
    message_count: 74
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
    message_count: 494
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
    message_count: 61
  - topic_metadata:
      name: /r30a/block
      type: rollwing_msgs/msg/R30ABlock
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
      type_description_hash: RIHS01_43877e18b962d202b4b9b785f7f9da8c4b18a8810cc4d2381301d9e60bb0d58b
    message_count: 2534
  - topic_metadata:
      name: /rig/description
      type: std_msgs/msg/String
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
      type_description_hash: RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
    message_count: 1
  - topic_metadata:
      name: /safety/status
      type: rollwing_msgs/msg/SafetyStatus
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
      type_description_hash: RIHS01_ffa19c3f4c4c792c1c5e88ba7f730065d4ba1ff10b0bcff68fcc33d04a041f89
    message_count: 8
  - topic_metadata:
      name: /tunnel/state
      type: rollwing_msgs/msg/TunnelState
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
      type_description_hash: RIHS01_d86ddb9073a5bd4d777454a635b9ac7120a76cf3a1028c0ffb1b20becce5a81d
    message_count: 2604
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
    message_count: 2547
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - breakaway130_0.mcap
  files:
  - path: breakaway130_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1797808816183301100
    duration:
      nanoseconds: 8195906518
    message_count: 8528
  custom_data:
    rollwing.ros_domain_id: '140'
    rollwing.received/diagnostics: '38'
    rollwing.lost/diagnostics: n/a (2 publishers)
    rollwing.received/surfaces/command: '49'
    rollwing.lost/surfaces/command: '0'
    rollwing.received/sweep/result: '1'
    rollwing.lost/sweep/result: '0'
    rollwing.received/sweep/status: '117'
    rollwing.lost/sweep/status: '0'
    rollwing.received/tunnel/command: '74'
    rollwing.lost/tunnel/command: '0'
    rollwing.received/clock: '494'
    rollwing.lost/clock: '0'
    rollwing.received/r30a: '61'
    rollwing.lost/r30a: '0'
    rollwing.received/r30a/block: '2534'
    rollwing.lost/r30a/block: '0'
    rollwing.received/rig/description: '1'
    rollwing.lost/rig/description: '0'
    rollwing.received/safety/status: '8'
    rollwing.lost/safety/status: '0'
    rollwing.received/tunnel/state: '2604'
    rollwing.lost/tunnel/state: '0'
    rollwing.received/wing/state: '2547'
    rollwing.lost/wing/state: '0'
    rollwing.channels/breakaway130_0.mcap: '{"1":"/diagnostics","2":"/surfaces/command","3":"/sweep/result","4":"/sweep/status","5":"/tunnel/command","6":"/clock","7":"/r30a","8":"/r30a/block","9":"/rig/description","10":"/safety/status","11":"/tunnel/state","12":"/wing/state"}'
  ros_distro: jazzy
