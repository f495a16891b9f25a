<launch>
  <!-- Our node and stock robot_state_publisher on the same URDF and joint
       states, each on its own tf topics, and a test that compares them. -->
  <arg name="case" doc="name of this comparison (its result file)"/>
  <arg name="model" default="" doc="URDF file (or give model_from_dh)"/>
  <arg name="model_from_dh" default=""
       doc="a DH table: the robot is the URDF that dq-fk urdf writes for it, made here"/>
  <arg name="dh" default="" doc="DH table for DH mode; empty for URDF mode"/>
  <arg name="samples" default="300" doc="random joint states to compare"/>
  <arg name="dh_oracle" default=""
       doc="lirl15 or panda_mdh: robot_state_publisher's link_i must then be DH
            frame i of that table as written out in test/oracle.py"/>
  <arg name="ns" default="/" doc="namespace of the robot"/>
  <arg name="tf_prefix" default="" doc="tf_prefix of both publishers"/>
  <group ns="$(arg ns)">
  <param name="robot_description" textfile="$(arg model)" if="$(eval model_from_dh == '')"/>
  <param name="robot_description" unless="$(eval model_from_dh == '')"
         command="rosrun lirl15 dq-fk urdf --dh $(arg model_from_dh) --output -"/>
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
