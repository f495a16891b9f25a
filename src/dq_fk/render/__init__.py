"""The render room: pictures of the robot, with RViz under Xvfb or matplotlib.

``dq-fk render``, by concern: ``command`` (the options as a ``RenderJob``,
the run, the recording), ``scene`` (Xvfb, a ROS master, render.launch, the
joint drivers, screenshots), ``ros_master`` (the scene's master over its
XML-RPC API), ``launch_log`` (why roslaunch stopped), ``camera`` (RViz's
Orbit view), ``rviz_config`` (.rviz files), ``screenshots`` (comparing
pictures), ``video`` (PNG, GIF, MP4 files), ``dependencies`` (what must be
installed), ``progress`` (progress lines) and ``errors`` (RenderError, the
signal guard, exit statuses). ``plot`` draws a trajectory with matplotlib,
``tracking_plot`` what a controller did with one (from a bag, read by
``python -m dq_fk.ros.bag_tracks``).

Imports: the rooms below (algebra, kinematics, description) and ``system``;
never rospy: every ROS program runs as a child process (RViz is told what
to load by ``python -m dq_fk.ros.rviz_load_config``, a bag is read by
``python -m dq_fk.ros.bag_tracks``). A new kind of
picture, or a new output format, goes here: a writer beside ``video``.
"""
