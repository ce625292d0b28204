<?xml version="1.0"?>
<!-- The lab workstation: the planner with the lab's parameters (config/planner.yaml of
     herding_planner: real time, the mission record that lets a restarted planner resume).
     The herders' bridges run on their Pis (herding_bridge's bridge.launch.xml), the motion
     capture's driver publishes vicon/<subject>/<subject> (pose_topic) in the same namespace. -->
<launch>
  <arg name="map" default="lab_narrow_passage" description="shipped map name or a YAML map file"/>
  <node pkg="herding_planner" exec="planner" name="herding_planner" output="screen">
    <param from="$(find-pkg-share herding_planner)/config/planner.yaml"/>
    <param name="map" value="$(var map)"/>
  </node>
</launch>
