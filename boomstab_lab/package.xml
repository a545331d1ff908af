<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>boomstab_lab</name>
  <version>0.1.0</version>
  <description>The in-process lab: closed-loop runs, tuning, comparison, poles, sweeps, studies (no ROS)</description>
  <maintainer email="boomstab@example.com">boomstab developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>boomstab_sim</exec_depend>
  <exec_depend>boomstab_estimator</exec_depend>
  <exec_depend>boomstab_controller</exec_depend>
  <exec_depend>boomstab_middleware</exec_depend>
  <exec_depend>boomstab_bringup</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
