<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rollwing_msgs</name>
  <version>0.1.0</version>
  <description>
    Interfaces of the rollwing_ros digital twin of the wind-tunnel rolling-wing model:
    emulated R30A roll-angle transducer channel, tunnel and control-surface commands,
    wing truth state, airspeed-sweep status/results, the safety status and the claim service.
  </description>
  <maintainer email="rollwing@example.com">rollwing_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>builtin_interfaces</depend>
  <depend>std_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
