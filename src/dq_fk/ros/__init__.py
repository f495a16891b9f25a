"""The ROS room: the transform publisher, the trajectory player, the tool teleop.

``transform_publisher`` is what the node publishes, without ROS (tested
without a master); ``messages`` is the one place that builds and reads ROS
messages; ``nodes`` holds the transform publisher's node and what every
node shares, ``player`` the trajectory player; the nodes read their parameters through
``parameters`` (typed; file paths found relative to the package too);
``respawn`` starts the transform publisher again after a crash, never after
a configuration error; ``stopping`` how the nodes stop on a signal
(rospy's shutdown beside the main thread); ``sliders`` is joint_state_publisher_gui with its
Debian 12 bug fixed; ``teleop`` drags the tool with an interactive marker; ``master_watchdog`` is the only module that touches
rospy's internals (checked against rospy 1.15.15). ``follow_joint_trajectory``
is control_msgs/FollowJointTrajectory for rospy (declared where
control_msgs is not installed) and its messages; ``trajectory_controller``
a joint trajectory controller without ROS, which ``trajectory_controller_sim``
serves as a simulated controller; ``trajectory_execution`` sends the
player's trajectory to a controller instead of publishing it;
``bag_tracks`` reads a recorded bag for ``dq-fk plot --bag``;
``program_check`` verifies the player's program at load and draws its
planned path.

Imports: every room below (algebra, kinematics, collision, description,
verification), rospy and
the ROS message packages; importing this package itself imports nothing,
so the core can be used where rospy is missing. A new node goes here, in
``nodes`` or beside it when it is large (``teleop``), with its script in
``scripts/`` (a few lines, like the others).
"""
