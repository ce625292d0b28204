<?xml version="1.0"?>
<!-- One herder's mocap bridge, on its Raspberry Pi: node mocap_bridge_<herder>, the herder
     named by its motion-capture subject. Its topics resolve in the namespace it is launched in
     (the root namespace gives the lab layout; push a namespace to run a second herding system
     on the same domain). It lives in herding_bridge (not herding_bringup) because a Pi builds
     only herding_msgs, herding_common and herding_bridge. -->
<launch>
  <arg name="herder" default="herder_0" description="the herder's motion-capture subject name"/>
  <node pkg="herding_bridge" exec="mocap_bridge" name="mocap_bridge_$(var herder)" output="screen">
    <param from="$(find-pkg-share herding_bridge)/config/mocap_bridge.yaml"/>
    <param name="robot_names" value="[$(var herder)]"/>
  </node>
</launch>
