cmake_minimum_required(VERSION 3.8)
project(boomstab_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/BoomState.msg"
  "msg/ControllerState.msg"
  "msg/Estimate.msg"
  "msg/ValveCommand.msg"
  DEPENDENCIES std_msgs
)

# The ROS-free DDS backend (boomstab_middleware) reads the .msg files at run time from
# share/boomstab_msgs/msg, where rosidl_generate_interfaces installs them.

ament_export_dependencies(rosidl_default_runtime)
ament_package()
