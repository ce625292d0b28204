<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>herding_common</name>
  <version>0.1.0</version>
  <description>Runtime shared by every herding node: the node runner, QoS profiles, mission phases, the motion-capture pose watchdog and the phase expiry. Light enough for a Raspberry Pi.</description>
  <maintainer email="herding@example.org">Herding by caging maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
