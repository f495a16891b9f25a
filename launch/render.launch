<launch>
  <!-- The LIRL15 arm drawn by RViz for pictures and videos (dq-fk render and
       test/test_render.py): the nodes of display.launch but the joint
       driver, with the end-effector marker on and RViz full screen, so its
       render panel is the whole (virtual) screen. The caller drives the
       joints: joint_state_publisher for a fixed configuration, then
       trajectory_player for the motion. Both nodes are required: if RViz
       or the transform publisher stops, the launch stops. -->
  <arg name="model" default="$(find lirl15)/urdf/lirl15.urdf"
       doc="URDF of the robot (loaded as robot_description)"/>
  <arg name="mode" default="dh"
       doc="dh: frames from the paper's algorithm on the DH table `dh` (DH mode); urdf: every URDF joint as a dual quaternion, no DH table (URDF mode)"/>
  <arg name="dh" default="$(find lirl15)/config/lirl15_dh.yaml"
       doc="DH table of DH mode: an absolute path, package://, or a path relative to the lirl15 package"/>
  <arg name="rvizconfig" default="$(find lirl15)/rviz/render.rviz"
       doc="RViz configuration; its Window Geometry sets the picture size"/>
  <arg name="marker_rate" default="30"
       doc="Hz at which the end-effector marker (magenta arrow along the tool's z axis) is published; 0: none"/>
  <arg name="rviz_args" default=""
       doc="more RViz options, e.g. --disable-anti-aliasing"/>

  <include file="$(find lirl15)/launch/transform_publisher.launch">
    <arg name="model" value="$(arg model)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="dh" value="$(arg dh)"/>
    <arg name="print_rate" value="0"/>
    <arg name="marker_rate" value="$(arg marker_rate)"/>
  </include>

  <node name="rviz" pkg="rviz" type="rviz" required="true"
        args="--fullscreen -d $(arg rvizconfig) $(arg rviz_args)"/>
</launch>
