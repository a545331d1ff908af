# rosdep keys and ROS 2 Jazzy packages our package.xml files may depend on, vendored so the
# check runs without network. Checked against the public ros/rosdistro repository at commit
# 8468e88ccd523427f9131e39d2af0938f1c298b2 (2026-08-22):
#   system_keys:   top-level keys of rosdep/python.yaml (none of ours is only in base.yaml),
#                  with what `rosdep install` resolves them to on Ubuntu noble (the
#                  ros:jazzy-ros-base image) - an apt package, or pip for *-pip keys;
#   jazzy_packages: packages released in jazzy/distribution.yaml (rosdep resolves them to
#                  ros-jazzy-<name with - for _>), with the repository that releases them.
# To add a key: look it up in those two files first, then add it here with its source.
source:
  repository: ros/rosdistro
  commit: 8468e88ccd523427f9131e39d2af0938f1c298b2
system_keys:
  python3-hypothesis: {file: rosdep/python.yaml, ubuntu: apt python3-hypothesis}
  python3-matplotlib: {file: rosdep/python.yaml, ubuntu: apt python3-matplotlib}
  python3-numba: {file: rosdep/python.yaml, ubuntu: apt python3-numba}
  python3-numpy: {file: rosdep/python.yaml, ubuntu: apt python3-numpy}
  python3-pip: {file: rosdep/python.yaml, ubuntu: apt python3-pip}
  python3-pytest: {file: rosdep/python.yaml, ubuntu: apt python3-pytest}
  python3-rosbags-pip: {file: rosdep/python.yaml, ubuntu: pip rosbags}
  python3-scipy: {file: rosdep/python.yaml, ubuntu: apt python3-scipy}
  python3-yaml: {file: rosdep/python.yaml, ubuntu: apt python3-yaml}
jazzy_packages:
  ament_cmake: ament_cmake
  ament_cmake_python: ament_cmake
  ament_copyright: ament_lint
  ament_flake8: ament_lint
  ament_index_python: ament_index
  ament_lint_auto: ament_lint
  ament_lint_common: ament_lint
  ament_pep257: ament_lint
  builtin_interfaces: rcl_interfaces
  diagnostic_msgs: common_interfaces
  launch: launch
  launch_ros: launch_ros
  rcl_interfaces: rcl_interfaces
  rclpy: rclpy
  rmw_dds_common: rmw_dds_common
  ros2run: ros2cli
  rosgraph_msgs: rcl_interfaces
  rosidl_default_generators: rosidl_defaults
  rosidl_default_runtime: rosidl_defaults
  sensor_msgs: common_interfaces
  std_msgs: common_interfaces
