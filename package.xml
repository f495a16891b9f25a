<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>lirl15</name>
  <version>0.5.0</version>
  <description>
    Computes the Denavit-Hartenberg (DH) forward kinematics of the lirl15 arm
    with unit dual quaternions (command line tool dq-fk and Python library
    dq_fk) and shows the result in RViz.
  </description>

  <maintainer email="maintainers@users.noreply.lirl15.example">lirl15 maintainers</maintainer>

  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <!-- setup.py imports setuptools (called by catkin_python_setup) -->
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>

  <exec_depend>rospy</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>interactive_markers</exec_depend>
  <!-- the player's FollowJointTrajectory client and the simulated controller -->
  <exec_depend>actionlib</exec_depend>
  <exec_depend>actionlib_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <!-- dq-fk plot of a recorded bag -->
  <exec_depend>rosbag</exec_depend>
  <exec_depend>urdfdom_py</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <!-- the convex hulls of mesh pieces for the exact clearance (optional: slower without) -->
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- from PyPI, no rosdep key (tools/requirements.txt): toppra==0.6.10, the
       time-optimal timing of programs (timing: optimal, speed: max) -->
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>joint_state_publisher</exec_depend>
  <exec_depend>joint_state_publisher_gui</exec_depend>

  <test_depend>roslaunch</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>robot_state_publisher</test_depend>
  <test_depend>python3-pykdl</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
  </export>
</package>
