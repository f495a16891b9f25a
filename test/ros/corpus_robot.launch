<launch>
  <!-- One robot of the URDF corpus (test/urdf/corpus) in a namespace of its
       own: stock robot_state_publisher and our node on the same
       robot_description, each on tf topics in that namespace, so that many
       robots run side by side (test/ros/urdf_corpus.test). -->
  <arg name="case" doc="the corpus file without .urdf; the robot's namespace is /corpus/CASE"/>
  <group ns="corpus/$(arg case)">
    <param name="robot_description"
           textfile="$(find lirl15)/test/urdf/corpus/$(arg case).urdf"/>
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="rsp">
      <remap from="/tf" to="rsp/tf"/>
      <remap from="/tf_static" to="rsp/tf_static"/>
      <param name="publish_frequency" value="1000"/>
    </node>
    <node pkg="lirl15" type="dq_transform_publisher" name="dq">
      <remap from="/tf" to="dq/tf"/>
      <remap from="/tf_static" to="dq/tf_static"/>
      <param name="publish_frequency" value="1000"/>
      <param name="print_rate" value="0"/>
    </node>
  </group>
</launch>
