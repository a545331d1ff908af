<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>boomstab_controller</name>
  <version>0.1.0</version>
  <description>Fuzzy gain-scheduled PD controller for boom stabilisation (Jose et al. 2025, Section 5)</description>
  <maintainer email="boomstab@example.com">boomstab developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>boomstab_middleware</exec_depend>
  <exec_depend>boomstab_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
