<?xml version="1.0" encoding="UTF-8"?>
<!-- rollwing_ros: the default participant profile of every process the project starts
     (rollwing_ros/ros/plumbing/discovery.py explains why). Fast DDS 2.14 (the Jazzy wheels) reads it from
     FASTRTPS_DEFAULT_PROFILES_FILE; rmw_fastrtps applies ROS_AUTOMATIC_DISCOVERY_RANGE on top. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="rollwing_fast_discovery" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <!-- announce every 100 ms for the first 5 s (Fast DDS: 5 at 100 ms), then every 0.5 s
               (Fast DDS: 3 s), within a lease of 20 s (the Fast DDS default) -->
          <initialAnnouncements>
            <count>50</count>
            <period><sec>0</sec><nanosec>100000000</nanosec></period>
          </initialAnnouncements>
          <leaseDuration><sec>20</sec></leaseDuration>
          <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
