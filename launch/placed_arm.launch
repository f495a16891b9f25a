<launch>
  <!-- One LIRL15 arm of a graph of several (two_arms.launch), all in the
       namespace `arm`: its robot_description, its tf_prefix (so its frames
       are <arm>/base_link ... <arm>/tool0), its dual quaternion transform
       publisher, its trajectory player on <arm>/joint_states, and a static
       transform that places <arm>/base_link in `world`. -->
  <arg name="arm" default="arm" doc="namespace and tf_prefix of the arm"/>
  <arg name="base" default="0 0 0 0 0 0"
       doc="pose of [arm]/base_link in world: x y z (m) yaw pitch roll (rad)"/>
  <arg name="trajectory" default="$(find lirl15)/config/trajectories/wave.yaml"
       doc="joint-space trajectory (YAML or CSV) of the arm"/>
  <arg name="model" default="$(find lirl15)/urdf/lirl15.urdf"
       doc="URDF of the arm (loaded as [arm]/robot_description)"/>
  <arg name="mode" default="dh" doc="dh (DH mode, the table `dh`) or urdf (URDF mode)"/>
  <arg name="dh" default="$(find lirl15)/config/lirl15_dh.yaml" doc="DH table of DH mode"/>
  <arg name="rate" default="100" doc="joint states per second of the player (Hz)"/>
  <arg name="loop" default="true" doc="play the trajectory over and over"/>

  <group ns="$(arg arm)">
    <param name="tf_prefix" value="$(arg arm)"/>
    <include file="$(find lirl15)/launch/transform_publisher.launch">
      <arg name="model" value="$(arg model)"/>
      <arg name="mode" value="$(arg mode)"/>
      <arg name="dh" value="$(arg dh)"/>
      <arg name="publish_frequency" value="1000"/>
      <arg name="print_rate" value="0"/>
      <arg name="marker_rate" value="0"/>
      <arg name="output" value="log"/>
    </include>
    <node name="base_placement" pkg="tf2_ros" type="static_transform_publisher"
          args="$(arg base) world $(arg arm)/base_link"/>
    <node name="trajectory_player" pkg="lirl15" type="trajectory_player">
      <param name="trajectory" value="$(arg trajectory)"/>
      <param name="rate" value="$(arg rate)"/>
      <param name="loop" value="$(arg loop)"/>
    </node>
  </group>
</launch>
