<launch>
  <!-- robot_state_publisher and our node in this namespace, on the same
       joint_states and robot_description, each on tf topics of its own
       (/<case>/rsp/tf*, /<case>/dq/tf*), with the same private parameters,
       and a test node that compares what they publish. Include it in a
       group of its own per case. -->
  <arg name="case" doc="name of the case: its namespace, tf topics and result file"/>
  <arg name="test" doc="the test node (a script in test/ros)"/>
  <arg name="model" default="$(find lirl15)/urdf/lirl15.urdf" doc="URDF file"/>
  <arg name="dh" default="" doc="DH table: our node in DH mode; empty for URDF mode"/>
  <arg name="publish_frequency" default="50" doc="both publishers' publish_frequency (Hz)"/>
  <arg name="ignore_timestamp" default="false" doc="both publishers' ignore_timestamp"/>
  <arg name="use_tf_static" default="true" doc="both publishers' use_tf_static"/>
  <param name="robot_description" textfile="$(arg model)"/>
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="rsp">
    <remap from="/tf" to="/$(arg case)/rsp/tf"/>
    <remap from="/tf_static" to="/$(arg case)/rsp/tf_static"/>
    <param name="publish_frequency" value="$(arg publish_frequency)"/>
    <param name="ignore_timestamp" value="$(arg ignore_timestamp)"/>
    <param name="use_tf_static" value="$(arg use_tf_static)"/>
  </node>
  <node pkg="lirl15" type="dq_transform_publisher" name="dq">
    <remap from="/tf" to="/$(arg case)/dq/tf"/>
    <remap from="/tf_static" to="/$(arg case)/dq/tf_static"/>
    <param name="publish_frequency" value="$(arg publish_frequency)"/>
    <param name="ignore_timestamp" value="$(arg ignore_timestamp)"/>
    <param name="use_tf_static" value="$(arg use_tf_static)"/>
    <param name="dh_file" value="$(arg dh)"/>
    <param name="print_rate" value="0"/>
  </node>
  <test test-name="$(arg case)" pkg="lirl15" type="$(arg test)" time-limit="120">
    <param name="case" value="$(arg case)"/>
    <param name="publish_frequency" value="$(arg publish_frequency)"/>
  </test>
</launch>
