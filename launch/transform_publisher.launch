<launch>
  <!-- One robot: its URDF as robot_description and the dual quaternion
       transform publisher on it, in the namespace this file is included in.
       display.launch, render.launch and two_arms.launch (through
       placed_arm.launch) include it; its defaults are display.launch's.

       The node is required: a configuration error (a file not found, a DH
       table that disagrees with the URDF, a parameter of the wrong type)
       gives one line and ends the launch, instead of a restart every
       second for ever. After a crash at run time the node is started again
       (the script's respawn option, dq_fk.ros.respawn). -->
  <arg name="model" default="$(find lirl15)/urdf/lirl15.urdf"
       doc="URDF of the robot (loaded as robot_description)"/>
  <arg name="mode" default="dh"
       doc="dh: frames from the paper's algorithm on the DH table `dh` (DH mode); urdf: every URDF joint as a dual quaternion, no DH table (URDF mode)"/>
  <arg name="dh" default="$(find lirl15)/config/lirl15_dh.yaml"
       doc="DH table of DH mode: an absolute path, package://, or a path relative to the lirl15 package"/>
  <arg name="publish_frequency" default="50"
       doc="at most this many /tf messages a second per joint (robot_state_publisher's parameter)"/>
  <arg name="print_rate" default="2"
       doc="Hz at which the end-effector pose is printed; 0 turns printing off"/>
  <arg name="marker_rate" default="10"
       doc="Hz of the end-effector marker (a magenta arrow from the FK pose along its z axis, in the root link); 0: none"/>
  <arg name="label_frames" default="[]"
       doc="links labelled in RViz (~frame_markers, with the marker), frames on one point under one label: [base_link, link_1, ...]"/>
  <arg name="trail_length" default="0"
       doc="metres of the tool's trail drawn in RViz (~frame_markers, with the marker); 0: none"/>
  <arg name="output" default="screen"
       doc="screen: the node's output (the printed pose) on this terminal; log: in its log file"/>

  <param name="robot_description" textfile="$(arg model)"/>

  <node name="dq_transform_publisher" pkg="lirl15" type="dq_transform_publisher"
        args="--respawn" output="$(arg output)" required="true">
    <param name="mode" value="$(arg mode)"/>
    <!-- (the table only in DH mode: the node would say it ignores it) -->
    <param name="dh_file" value="$(eval arg('dh') if arg('mode') == 'dh' else '')"/>
    <param name="publish_frequency" value="$(arg publish_frequency)"/>
    <param name="print_rate" value="$(arg print_rate)"/>
    <param name="marker_rate" value="$(arg marker_rate)"/>
    <rosparam param="label_frames" subst_value="true">$(arg label_frames)</rosparam>
    <param name="trail_length" value="$(arg trail_length)"/>
  </node>
</launch>
