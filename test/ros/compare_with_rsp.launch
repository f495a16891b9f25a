<launch>
  <!-- Our node and stock robot_state_publisher on the same URDF and joint
       states, each on its own tf topics, and a test that compares them. -->
  <arg name="case" doc="name of this comparison (its result file)"/>
  <arg name="model" doc="URDF file"/>
  <arg name="dh" default="" doc="DH table for DH mode; empty for URDF mode"/>
  <arg name="samples" default="300" doc="random joint states to compare"/>
  <arg name="dh_oracle" default=""
       doc="lirl15: robot_state_publisher's link_i must then be DH frame i of
            the table written out in test/oracle.py (LIRL15_ROWS)"/>
  <arg name="ns" default="/" doc="namespace of the robot"/>
  <arg name="tf_prefix" default="" doc="tf_prefix of both publishers"/>
  <group ns="$(arg ns)">
  <param name="robot_description" textfile="$(arg model)"/>
  <param name="tf_prefix" value="$(arg tf_prefix)"/>

  <node pkg="robot_state_publisher" type="robot_state_publisher" name="rsp">
    <remap from="/tf" to="/rsp/tf"/>
    <remap from="/tf_static" to="/rsp/tf_static"/>
    <param name="publish_frequency" value="1000"/>
  </node>
  <node pkg="lirl15" type="dq_transform_publisher" name="dq">
    <remap from="/tf" to="/dq/tf"/>
    <remap from="/tf_static" to="/dq/tf_static"/>
    <param name="publish_frequency" value="1000"/>
    <param name="dh_file" value="$(arg dh)"/>
    <param name="print_rate" value="0"/>
  </node>

  <test test-name="same_frames_as_rsp_$(arg case)" pkg="lirl15"
        type="compare_with_rsp.py" time-limit="120">
    <param name="samples" value="$(arg samples)"/>
    <param name="dh_oracle" value="$(arg dh_oracle)"/>
    <param name="expected_prefix" value="$(arg tf_prefix)"/>
  </test>
  </group>
</launch>
