<?xml version="1.0"?>
<!-- The closed-loop simulation: the simulated world (robots and motion capture), the sheep,
     one mocap bridge per herder (mocap_bridge_<herder>), and the planner, all on simulated time.
     The parameters are config/simulation.yaml, the demo's own (scripts/run_demo.sh adds a
     mission recorder, progress and a summary). Start a mission with the herding action
     herding/herd (the planner does not start one by itself here). -->
<launch>
  <let name="params" value="$(find-pkg-share herding_bringup)/config/simulation.yaml"/>
  <node pkg="herding_sheep_sim" exec="simulated_world" name="simulated_world" output="screen">
    <param from="$(var params)"/>
  </node>
  <node pkg="herding_sheep_sim" exec="sheep" name="sheep" output="screen">
    <param from="$(var params)"/>
  </node>
  <node pkg="herding_bridge" exec="mocap_bridge" name="mocap_bridge_herder_0">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="true"/>
    <param name="robot_names" value="[herder_0]"/>
  </node>
  <node pkg="herding_bridge" exec="mocap_bridge" name="mocap_bridge_herder_1">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="true"/>
    <param name="robot_names" value="[herder_1]"/>
  </node>
  <node pkg="herding_bridge" exec="mocap_bridge" name="mocap_bridge_herder_2">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="true"/>
    <param name="robot_names" value="[herder_2]"/>
  </node>
  <node pkg="herding_bridge" exec="mocap_bridge" name="mocap_bridge_herder_3">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="true"/>
    <param name="robot_names" value="[herder_3]"/>
  </node>
  <node pkg="herding_bridge" exec="mocap_bridge" name="mocap_bridge_herder_4">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="true"/>
    <param name="robot_names" value="[herder_4]"/>
  </node>
  <node pkg="herding_bridge" exec="mocap_bridge" name="mocap_bridge_herder_5">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="true"/>
    <param name="robot_names" value="[herder_5]"/>
  </node>
  <node pkg="herding_planner" exec="planner" name="herding_planner" output="screen">
    <param from="$(var params)"/>
  </node>
</launch>
