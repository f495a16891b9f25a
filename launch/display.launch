<launch>
  <!-- The LIRL15 arm in RViz, its frames computed with dual quaternions:
       the dual quaternion transform publisher, a trajectory player (or
       sliders) driving the joints, the collision monitor in its cell, and
       RViz. The end-effector pose is printed on this terminal. -->
  <arg name="model" default="$(find lirl15)/urdf/lirl15.urdf"
       doc="URDF of the robot (loaded as robot_description)"/>
  <arg name="mode" default="dh"
       doc="dh: frames from the paper's algorithm on the DH table `dh` (DH mode); urdf: every URDF joint as a dual quaternion, no DH table (URDF mode)"/>
  <arg name="dh" default="$(find lirl15)/config/lirl15_dh.yaml"
       doc="DH table of DH mode: an absolute path, package://, or a path relative to the lirl15 package"/>
  <arg name="trajectory" default="$(find lirl15)/config/trajectories/circle.yaml"
       doc="joint-space trajectory (YAML or CSV) that the player drives: absolute, package://, or relative to the lirl15 package"/>
  <arg name="loop" default="true" doc="play the trajectory over and over"/>
  <arg name="gui" default="false"
       doc="sliders (joint_state_publisher_gui, its Debian 12 bug worked around) instead of the trajectory player"/>
  <arg name="rviz" default="true" doc="start RViz (false on a machine with no display)"/>
  <arg name="rvizconfig" default="$(find lirl15)/rviz/lirl15.rviz" doc="RViz configuration"/>
  <arg name="print_rate" default="2"
       doc="Hz at which the end-effector pose is printed; 0 turns printing off"/>
  <arg name="marker_rate" default="10"
       doc="Hz of the end-effector marker (a magenta arrow from the FK tool pose along its z axis, in base_link); 0: none"/>
  <arg name="teleop" default="false"
       doc="drag the tool in RViz (scripts/tool_teleop: an interactive marker at tool0, inverse kinematics publishes joint_states) instead of the player or the sliders"/>
  <arg name="teleop_start" default="[0, 0, 0, 0, 1.5707963, 0]"
       doc="joint values (rad, m) the teleop starts from: LIRL15's home, tool down"/>
  <arg name="teleop_keep_configuration" default="true"
       doc="the teleop keeps the arm's configuration (shoulder, elbow, wrist) and holds at a target only another one reaches; false: it may change"/>
  <arg name="controller" default="none"
       doc="sim: the player sends the trajectory to a simulated controller (scripts/trajectory_controller_sim, serving the FollowJointTrajectory action /arm_controller/follow_joint_trajectory), which moves the joints and publishes joint_states; none: the player publishes joint_states itself"/>
  <arg name="player" default="true"
       doc="start the trajectory player (unless gui or teleop); false: the joint states come from elsewhere, such as rosbag play"/>
  <arg name="use_sim_time" default="false"
       doc="every node on the ROS clock of /clock (rosbag play --clock, a simulator): sets /use_sim_time"/>

  <arg name="scene" default="$(find lirl15)/config/scenes/lirl15_cell.yaml"
       doc="scene file (YAML) of the obstacles the collision monitor and the teleop check against: absolute, package://, or relative to the lirl15 package; '' for none (self-collision only)"/>
  <arg name="srdf" default="$(find lirl15)/urdf/lirl15.srdf"
       doc="SRDF whose disable_collisions self-collision skips (loaded as robot_description_semantic, as MoveIt does)"/>
  <arg name="collision" default="true"
       doc="start the collision monitor (scripts/collision_monitor): clearance, in_collision, the scene, the closest pair and the colliding links in RViz"/>
  <arg name="collision_rate" default="30"
       doc="Hz at which the collision monitor checks the newest joint state"/>
  <arg name="verify" default="true"
       doc="the player verifies the trajectory in the scene before it plays (collisions all along, limits) and refuses one that collides or breaks a limit; false: it plays whatever it is given"/>
  <arg name="limits" default=""
       doc="MoveIt-style joint_limits.yaml the player checks the trajectory against, such as config/lirl15_joint_limits.yaml (accelerations); '': the URDF's positions and velocities"/>
  <arg name="allow_violations" default="false"
       doc="the player plays a trajectory that collides or breaks a limit, with a warning for each problem, instead of refusing it"/>

  <param if="$(arg use_sim_time)" name="/use_sim_time" value="true"/>

  <include file="$(find lirl15)/launch/transform_publisher.launch">
    <arg name="model" value="$(arg model)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="dh" value="$(arg dh)"/>
    <arg name="print_rate" value="$(arg print_rate)"/>
    <arg name="marker_rate" value="$(arg marker_rate)"/>
    <!-- the DH frames' names, readable where they share a point (the
         wrist), and the tool's trail (RViz's began at the base's origin) -->
    <arg name="label_frames" value="[base_link, link_1, link_2, link_3, link_4, link_5, link_6]"/>
    <arg name="trail_length" value="2.0"/>
  </include>

  <param name="robot_description_semantic" textfile="$(arg srdf)"/>
  <node if="$(arg collision)" name="collision_monitor" pkg="lirl15" type="collision_monitor"
        output="screen">
    <param name="scene" value="$(arg scene)"/>
    <param name="rate" value="$(arg collision_rate)"/>
  </node>

  <!-- required: without a display the sliders say so and end the launch -->
  <node if="$(eval gui and not teleop)" name="joint_state_publisher_gui" pkg="lirl15"
        type="joint_state_sliders" output="screen" required="true"/>
  <!-- required, as the transform publisher: a configuration error (a wrong
       trajectory:= path) ends the launch; after a crash the script starts
       it again; played once, it stays until the launch ends -->
  <node if="$(eval player and not gui and not teleop)" name="trajectory_player" pkg="lirl15"
        type="trajectory_player" args="--respawn" output="screen" required="true">
    <param name="trajectory" value="$(arg trajectory)"/>
    <param name="loop" value="$(arg loop)"/>
    <param if="$(eval controller == 'sim')" name="execute" value="action"/>
    <param if="$(eval controller == 'sim')" name="action_ns"
           value="/arm_controller/follow_joint_trajectory"/>
    <param name="exit_when_done" value="false"/>
    <param if="$(arg verify)" name="scene" value="$(arg scene)"/>
    <param name="limits" value="$(arg limits)"/>
    <param name="allow_violations" value="$(arg allow_violations)"/>
  </node>
  <node if="$(eval controller == 'sim' and not gui and not teleop)" name="arm_controller"
        pkg="lirl15" type="trajectory_controller_sim" output="screen"/>
  <node if="$(arg teleop)" name="tool_teleop" pkg="lirl15" type="tool_teleop" output="screen">
    <rosparam param="initial_positions" subst_value="true">$(arg teleop_start)</rosparam>
    <param name="keep_configuration" value="$(arg teleop_keep_configuration)"/>
    <param name="scene" value="$(arg scene)"/>
  </node>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz"
        args="-d $(arg rvizconfig)" required="true"/>
</launch>
