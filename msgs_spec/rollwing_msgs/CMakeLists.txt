cmake_minimum_required(VERSION 3.16)
project(rollwing_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

# Workaround for the ROS 2 PyPI wheels (harmless on a normal Jazzy install):
# their exported CMake targets list include directories of the container the
# wheels were built in (e.g. /opt/python/cp311-cp311/include/python3.11), which
# do not exist here. CMake refuses to use an imported target whose
# INTERFACE_INCLUDE_DIRECTORIES names a missing path, so drop only the entries
# that do not exist; existing directories and generator expressions are kept.
function(_rollwing_prune_missing_include_dirs)
  get_property(_imported DIRECTORY PROPERTY IMPORTED_TARGETS)
  foreach(_tgt IN LISTS _imported)
    get_target_property(_dirs ${_tgt} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _dirs)
      continue()
    endif()
    set(_kept "")
    set(_changed FALSE)
    foreach(_dir IN LISTS _dirs)
      if(_dir MATCHES "^\\$<" OR EXISTS "${_dir}")
        list(APPEND _kept "${_dir}")
      else()
        set(_changed TRUE)
      endif()
    endforeach()
    if(_changed)
      set_target_properties(${_tgt} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
    endif()
  endforeach()
endfunction()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/R30AChannel.msg"
  "msg/R30ABlock.msg"
  "msg/FlowCredit.msg"
  "msg/TunnelCommand.msg"
  "msg/TunnelState.msg"
  "msg/SurfaceCommand.msg"
  "msg/WingState.msg"
  "msg/SweepPoint.msg"
  "msg/SweepStatus.msg"
  "msg/SweepResult.msg"
  "msg/GearingSchedule.msg"
  "msg/SafetyStatus.msg"
  "msg/ShadowState.msg"
  "msg/ShadowVerdict.msg"
  "msg/ShadowEstimate.msg"
  "msg/ShadowMargins.msg"
  "srv/ClaimControl.srv"
  DEPENDENCIES std_msgs builtin_interfaces
)

# After rosidl_generate_interfaces: it finds more packages itself.
_rollwing_prune_missing_include_dirs()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
