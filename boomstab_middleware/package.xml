<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>boomstab_middleware</name>
  <version>0.1.0</version>
  <description>Middleware seam for boomstab nodes: rclpy where it imports, a ROS-free Cyclone DDS backend that speaks the ROS 2 Jazzy wire format, and ROS-style parameter files</description>
  <maintainer email="boomstab@example.com">boomstab developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
