<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>herding_bringup</name>
  <version>0.1.0</version>
  <description>Bringup for herding by caging: the closed-loop simulation demo, the mission recorder and escape check, launch files, parameter files and an RViz configuration.</description>
  <maintainer email="herding@example.org">Herding by caging maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>herding_msgs</exec_depend>
  <exec_depend>herding_common</exec_depend>
  <exec_depend>herding_planner</exec_depend>
  <exec_depend>herding_sheep_sim</exec_depend>
  <exec_depend>herding_bridge</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>rviz2</exec_depend>  <!-- launch/rviz.launch.xml only -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
