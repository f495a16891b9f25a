"""The simulated joint trajectory controller (``scripts/trajectory_controller_sim``):
a robot arm's controller for when no robot is connected.

It serves ``~follow_joint_trajectory`` (``control_msgs/FollowJointTrajectory``,
as ros_control's ``joint_trajectory_controller`` serves it under its
controller's name: the node named ``arm_controller`` serves
``/arm_controller/follow_joint_trajectory``), takes trajectories on
``~command`` (that controller's topic) and ``joint_path_command``
(industrial_robot_client's) too, moves the joints as
``trajectory_controller`` says, and publishes ``joint_states``
(positions and velocities) at ``~rate``, and the goal's feedback
(desired, actual, error) at ``~action_monitor_rate``.

The joints are the robot's, from ``robot_description``, with its limits.
Private parameters: ``~rate`` (Hz, 100), ``~tracking_lag`` (s, 0: the
joints follow the desired state exactly), ``~initial_positions`` (joint
values in the robot's order; default zero or the nearest limit),
``~action_monitor_rate`` (Hz, 20), and the default tolerances under
``~constraints`` as that controller reads them: ``goal_time`` (s, 0),
``stopped_velocity_tolerance`` (0.01), ``<joint>/trajectory`` and
``<joint>/goal`` (position tolerances, 0: none).
"""

import threading

import actionlib
import numpy as np
import rospy
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

from ..algebra.errors import InputError
from ..kinematics.trajectory import held_value
from .follow_joint_trajectory import (feedback_message, goal_arrays, result_message,
                                      trajectory_arrays, types)
from .messages import joint_state
from .nodes import RateLimitedWarnings, fail_configuration, robot_model
from .parameters import read_parameter
from .stopping import Publishing
from .trajectory_controller import Rejected, Tolerances, TrajectoryController

NODE = "trajectory_controller_sim"


class TrajectoryControllerSimNode:

    def __init__(self):
        try:
            self.rate = read_parameter("~rate", 100.0, float, above=0)
            lag = read_parameter("~tracking_lag", 0.0, float, minimum=0)
            monitor_rate = read_parameter("~action_monitor_rate", 20.0, float, above=0)
            description_key, tree = robot_model(NODE)
            joints = tree.commanded_joints
            initial = rospy.get_param("~initial_positions", None)
            if initial is None:
                initial = [held_value(j) for j in joints]
            try:
                positions = tree.check_configuration(initial)
            except InputError as error:
                raise InputError(f"parameter {rospy.resolve_name('~initial_positions')}: "
                                 f"{error}") from None
            tolerances = self._tolerances([j.name for j in joints])
        except InputError as error:
            fail_configuration(f"{NODE}: {error}")
        self.shared_params = [description_key]   # for the master watchdog
        self.core = TrajectoryController(joints, positions, tolerances, lag)
        self.names = self.core.names
        self.warn = RateLimitedWarnings()
        self.lock = threading.Lock()     # the core, between the loop and the callbacks
        self.monitor_period = 1.0 / monitor_rate
        self.base = rospy.Time.now()     # the core's clock counts from here
        self.publisher = rospy.Publisher("joint_states", JointState,
                                         queue_size=max(10, int(self.rate // 10)),
                                         tcp_nodelay=True)
        self.server = actionlib.ActionServer("~follow_joint_trajectory", types().action,
                                             self.on_goal, self.on_cancel, auto_start=False)
        self.server.start()
        self.topics = [rospy.Subscriber(name, JointTrajectory, self.on_command, queue_size=10)
                       for name in ("~command", "joint_path_command")]
        rospy.loginfo(f"{NODE}: {len(self.names)} joints, {self.rate:g} Hz, tracking lag "
                      f"{lag:g} s; action {rospy.resolve_name('~follow_joint_trajectory')} "
                      f"({types().source})")

    @staticmethod
    def _tolerances(names):
        constraints = "~constraints/"

        def position(name, kind):
            return read_parameter(f"{constraints}{name}/{kind}", 0.0, float, minimum=0)

        return Tolerances.defaults(
            len(names), path=np.array([position(n, "trajectory") for n in names]),
            goal=np.array([position(n, "goal") for n in names]),
            goal_time=read_parameter(constraints + "goal_time", 0.0, float, minimum=0),
            stopped_velocity=read_parameter(constraints + "stopped_velocity_tolerance",
                                            0.01, float, minimum=0))

    def _now(self):
        return (rospy.Time.now() - self.base).to_sec()

    def _start_of(self, stamp, now):
        return now if stamp.is_zero() else (stamp - self.base).to_sec()

    def on_goal(self, handle):
        """actionlib's goal callback (it holds actionlib's lock)."""
        try:
            arrays, path, goal, goal_time, stamp = goal_arrays(handle.get_goal())
            with self.lock:
                # "Start on arrival" is now: a step after this one samples the
                # new trajectory, and one before it (the loop waits for the
                # lock with an earlier stamp) the old one.
                now = self._now()
                plan = self.core.check(*arrays, path, goal, goal_time)
                replaced = self.core.start(now, self._start_of(stamp, now), plan, handle)
        except Rejected as rejected:
            rospy.logwarn(f"{NODE}: goal refused: {rejected.text}")
            handle.set_rejected(result_message(rejected.code, rejected.text), rejected.text)
            return
        except Exception as error:   # a bug: refuse the goal, keep the controller
            self.warn.exception(("goal", type(error).__name__), f"{NODE}: goal: {error!r}")
            handle.set_rejected(result_message(-1, repr(error)), repr(error))
            return
        if replaced is not None:
            replaced.set_canceled(result_message(0), "a new goal replaced it")
        handle.set_accepted()

    def on_cancel(self, handle):
        with self.lock:
            held = self.core.hold(self._now()) if self.core.goal == handle else None
        if held is not None:
            handle.set_canceled(result_message(0), "cancelled: the joints hold where they were")

    def on_command(self, message):
        """A trajectory on the topic: no result to send, so a refusal is a warning."""
        try:
            with self.lock:
                now = self._now()
                if not message.points:
                    replaced = self.core.hold(now)
                else:
                    plan = self.core.check(*trajectory_arrays(message))
                    replaced = self.core.start(now, self._start_of(message.header.stamp, now),
                                               plan)
        except Rejected as rejected:
            self.warn(("command", rejected.code), f"{NODE}: trajectory refused: {rejected.text}")
            return
        except Exception as error:   # a bug: drop the trajectory, keep the controller
            self.warn.exception(("command", type(error).__name__),
                                f"{NODE}: trajectory dropped: {error!r}")
            return
        if replaced is not None:
            replaced.set_canceled(result_message(0), "a trajectory on a topic replaced it")

    def spin(self):
        rate = rospy.Rate(self.rate, reset=True)
        publishing = Publishing()
        fed_back = -np.inf
        while not rospy.is_shutdown():
            stamp = rospy.Time.now()
            with self.lock:
                now = (stamp - self.base).to_sec()
                step = self.core.step(now)
                goal, since_start = self.core.goal, self.core.since_start(now)
            with publishing as open_:
                if not open_:
                    return
                self.publisher.publish(joint_state(self.names, step.actual.positions,
                                                   step.actual.velocities, stamp))
                if step.outcome is not None:
                    self._finish(*step.outcome)
                if goal is not None and now - fed_back >= self.monitor_period:
                    fed_back = now
                    goal.publish_feedback(feedback_message(
                        self.names, stamp, since_start, step.desired, step.actual))
            rate.sleep()

    @staticmethod
    def _finish(handle, code, text):
        result = result_message(code, text)
        if code == 0:
            handle.set_succeeded(result)
        else:
            rospy.logwarn(f"{NODE}: goal aborted: {text}")
            handle.set_aborted(result, text)
