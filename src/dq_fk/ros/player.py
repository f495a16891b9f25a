"""The trajectory player node: joint states along a trajectory file.

Reads its parameters through ``parameters`` and the robot through
``nodes.robot_model``, and stops on a configuration error with one line
(``nodes.fail_configuration``). Its rate goes on when the ROS clock jumps
backwards, and the trajectory starts again.
"""

import sys
import time

import rospy
from sensor_msgs.msg import JointState

from ..algebra.errors import InputError
from ..description.joint_limits_file import limits_for
from ..kinematics.trajectory import JointTrajectory
from .messages import joint_state
from .nodes import fail_configuration, robot_model
from .parameters import file_parameter, read_parameter
from .program_check import check_program, planned_path_publisher
from .stopping import Publishing
from .trajectory_execution import EXECUTE_MODES, TrajectoryExecution


class TrajectoryPlayerNode:
    """Publishes ``joint_states`` along a trajectory file, once or looping.

    Private parameters: ``~trajectory`` (file), ``~rate`` (Hz, 100),
    ``~loop`` (false), ``~interpolation`` (the file's, else quintic),
    ``~subscribers`` (1): playback starts when that many subscribe to
    ``joint_states``, so the first waypoint is not lost; ``~exit_when_done``
    (true): false keeps the node, silent, after a trajectory played once,
    until it is shut down, so that a launch in which it is ``required``
    ends on a configuration error (a wrong ``trajectory:=``) but not when
    the trajectory ends. The robot's joints come from ``robot_description``;
    joints the file does not name are held at zero (or the nearest limit),
    so every frame is published. When the clock jumps back, the trajectory
    starts again. ``~execute`` action or topic sends the trajectory to the
    arm's controller instead (``trajectory_execution``); with
    ``~exit_when_done`` false the node stays after the result too. Given
    ``~scene``, the trajectory is verified at load (``program_check``:
    ``~limits``, ``~allow_violations``, ``~warning_distance``) and its
    planned tool path published on ``~planned_path``.
    """

    def __init__(self):
        try:
            path = read_parameter("~trajectory", "", str)
            rate = read_parameter("~rate", 100.0, float, above=0)
            self.loop = read_parameter("~loop", False, bool)
            interpolation = read_parameter("~interpolation", "", str) or None
            limits_path = read_parameter("~limits", "", str)
            self.subscribers = read_parameter("~subscribers", 1, int, minimum=0)
            self.exit_when_done = read_parameter("~exit_when_done", True, bool)
            execute = read_parameter("~execute", "joint_states", str, choices=EXECUTE_MODES)
            if not path:
                raise InputError("parameter ~trajectory (a trajectory file) is not set")
            description_key, tree = robot_model("trajectory_player")
            joints = tree.commanded_joints
            trajectory_file = file_parameter("~trajectory", path)
            limits = limits_for(file_parameter("~limits", limits_path) if limits_path
                                else None, tree.name, joints, [trajectory_file])
            self.trajectory = JointTrajectory.from_file(trajectory_file, joints,
                                                        interpolation, model=tree,
                                                        limits=limits)
            planned = check_program(self.trajectory, self.loop,
                                    limits if limits_path else None)
            self.execution = (None if execute == "joint_states" else
                              TrajectoryExecution(self.trajectory, joints, execute, self.loop))
        except InputError as error:
            fail_configuration(f"trajectory_player: {error}")
        self.joints = joints
        self.names = [j.name for j in joints]
        if planned is not None:
            self.path_publisher = planned_path_publisher()
            self.path_publisher.publish(planned)
        self.period = 1.0 / rate
        self.shared_params = [description_key]   # for the master watchdog
        # 100 ms of messages: a subscriber stalled for less loses none.
        self.publisher = rospy.Publisher("joint_states", JointState,
                                         queue_size=max(10, int(rate // 10)),
                                         tcp_nodelay=True)
        rospy.loginfo(f"trajectory_player: {path}: {len(self.trajectory.times)} "
                      f"waypoints, {self.trajectory.duration:.3f} s, "
                      f"{self.trajectory.interpolation}, "
                      f"{'looping' if self.loop else 'once'}, {rate:g} Hz")

    def _wait(self, condition):
        """Until ``condition()`` or shutdown, on the wall clock (a simulated
        clock may not run yet); False on shutdown."""
        while not condition():
            if rospy.is_shutdown():
                return False
            time.sleep(0.02)
        return True

    def spin(self):
        if self.execution is not None:
            code = self.execution.spin()
            if not self.exit_when_done:
                rospy.spin()
            sys.exit(code)
        rospy.loginfo(f"trajectory_player: waiting for {self.subscribers} "
                      f"subscriber(s) on {self.publisher.resolved_name}")
        if not self._wait(lambda: self.publisher.get_num_connections() >= self.subscribers) \
                or not self._wait(lambda: not rospy.Time.now().is_zero()):   # /clock
            return
        rate = rospy.Rate(1.0 / self.period, reset=True)   # (goes on after a jump back)
        publishing = Publishing()
        start = last = None
        while not rospy.is_shutdown():
            now = rospy.Time.now()
            # The first message is time 0 of the trajectory, so a listener
            # knows where the trajectory starts from its stamp alone.
            if start is None or now < last:
                if start is not None:
                    rospy.loginfo("trajectory_player: the clock jumped back "
                                  f"({last.to_sec():.3f} s -> {now.to_sec():.3f} s): "
                                  "starting the trajectory again")
                start = now
            last = now
            elapsed = (now - start).to_sec()
            positions, velocities = self.trajectory.sample_joints(
                self.joints, elapsed, loop=self.loop)
            with publishing as open_:
                if not open_:
                    return
                self.publisher.publish(joint_state(self.names, positions, velocities, now))
            if not self.loop and elapsed >= self.trajectory.duration:
                rospy.loginfo("trajectory_player: trajectory done")
                if not self.exit_when_done:
                    rospy.spin()
                return
            rate.sleep()
