<launch>
  <!-- Two LIRL15 arms in one ROS graph, drawn by one RViz.

       Each arm lives in its own namespace (left, right) with its own
       robot_description, tf_prefix, dual quaternion transform publisher
       (DH mode) and trajectory player, so its joint states are
       /<arm>/joint_states and its frames <arm>/base_link ... <arm>/tool0
       (placed_arm.launch). A static transform world -> <arm>/base_link
       places each arm; the arms stand side by side, both facing +x, 1.6 m
       apart (y = +0.8 and y = -0.8 by default). Frames: world (fixed, z up),
       then each arm's frames as in urdf/lirl15.urdf. -->
  <arg name="model" default="$(find lirl15)/urdf/lirl15.urdf"
       doc="URDF of each arm (loaded as left/robot_description and right/robot_description)"/>
  <arg name="mode" default="dh"
       doc="dh: frames from the paper's algorithm on the DH table `dh` (DH mode); urdf: every URDF joint as a dual quaternion, no DH table (URDF mode)"/>
  <arg name="dh" default="$(find lirl15)/config/lirl15_dh.yaml"
       doc="DH table of DH mode: an absolute path, package://, or a path relative to the lirl15 package"/>
  <arg name="left_trajectory" default="$(find lirl15)/config/trajectories/wave.yaml"
       doc="joint-space trajectory (YAML or CSV) of the left arm"/>
  <arg name="right_trajectory" default="$(find lirl15)/config/trajectories/circle.yaml"
       doc="joint-space trajectory (YAML or CSV) of the right arm"/>
  <arg name="left_base" default="0 0.8 0 0 0 0"
       doc="pose of left/base_link in world: x y z (m) yaw pitch roll (rad)"/>
  <arg name="right_base" default="0 -0.8 0 0 0 0"
       doc="pose of right/base_link in world: x y z (m) yaw pitch roll (rad)"/>
  <arg name="rate" default="100" doc="joint states per second of each player (Hz)"/>
  <arg name="loop" default="true" doc="play the trajectories over and over"/>
  <arg name="rviz" default="true" doc="start RViz (false on a machine with no display)"/>
  <arg name="rvizconfig" default="$(find lirl15)/rviz/two_arms.rviz" doc="RViz configuration"/>

  <include file="$(find lirl15)/launch/placed_arm.launch" pass_all_args="true">
    <arg name="arm" value="left"/>
    <arg name="base" value="$(arg left_base)"/>
    <arg name="trajectory" value="$(arg left_trajectory)"/>
  </include>
  <include file="$(find lirl15)/launch/placed_arm.launch" pass_all_args="true">
    <arg name="arm" value="right"/>
    <arg name="base" value="$(arg right_base)"/>
    <arg name="trajectory" value="$(arg right_trajectory)"/>
  </include>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz"
        args="-d $(arg rvizconfig)" required="true"/>
</launch>
