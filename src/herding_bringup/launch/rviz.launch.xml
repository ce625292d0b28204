<?xml version="1.0"?>
<!-- RViz with the herding view: the planner's cage markers (/herding/markers) in the world
     frame. Start it beside simulation.launch.xml or workstation.launch.xml. -->
<launch>
  <node pkg="rviz2" exec="rviz2" name="rviz2" args="-d $(find-pkg-share herding_bringup)/rviz/herding.rviz"/>
</launch>
