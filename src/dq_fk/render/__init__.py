"""The render room: pictures of the robot, with RViz under Xvfb or matplotlib.

Imports: the rooms below (algebra, kinematics, description) and ``system``;
never rospy: every ROS program runs as a child process. A new kind of
picture, or a new output format, goes here.
"""
