"""The trajectory player on a robot: the whole trajectory sent to the arm's
controller, as one ``control_msgs/FollowJointTrajectory`` goal
(``~execute action``: ros_control's ``joint_trajectory_controller``, a UR
arm's driver, MoveIt's controllers) or as one
``trajectory_msgs/JointTrajectory`` on ``joint_path_command`` (``~execute
topic``: industrial_robot_client's interface).

The goal holds every joint of the robot at every knot of the trajectory
(``kinematics.trajectory_points``), stamped zero ("start on arrival").
Before anything is sent, ``check_before_sending`` checks those points as a
controller will; a trajectory it refuses is a configuration error (one
line, exit status 2, nothing sent). When the arm (its ``joint_states``) is
not where the trajectory starts, every point is put off by the time it
takes to go there at ``~approach_speed``, and the controller goes there
first. The player then waits for the result and prints it in one line:
``SUCCESSFUL``, or the error code, its name and its string, and ends with
exit status 0 or 1. Ctrl-C (or ``rosnode kill``) cancels the goal and the
controller stops the arm; on the topic, it sends an empty trajectory,
which stops such controllers. With ``~loop`` the goal is sent again
after each success.

Private parameters: ``~action_ns`` (``arm_controller/follow_joint_trajectory``),
``~path_tolerance`` and ``~goal_tolerance`` (rad or m, every joint; 0
leaves the controller's, -1 lifts it), ``~goal_time_tolerance`` (s, 0: the
controller's), ``~server_timeout`` (s, 10: for the controller to appear),
``~approach_speed`` (rad/s or m/s, 0.5: the fastest joint's peak speed on
the way to the start). A ``~server_timeout`` of 0 waits for ever.
"""

import math
import os
import threading
import time

import actionlib
import rospy
from actionlib.action_client import CommState, get_name_of_constant
from actionlib_msgs.msg import GoalStatus
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

from ..algebra.errors import InputError
from ..kinematics.trajectory_points import (controller_points, largest_velocity_jump,
                                            point_problems)
from .follow_joint_trajectory import ERROR_NAMES, goal_message, joint_trajectory, types
from .parameters import read_parameter

EXECUTE_MODES = ("joint_states", "action", "topic")
# The arm is at the start when every joint is this close to it (rad or m).
START_TOLERANCE = 1e-3
# The peak speed of a quintic move at rest at both ends is 1.875 times its mean.
QUINTIC_PEAK = 1.875
MIN_APPROACH = 0.5          # s: the shortest move to the start
STATE_TIMEOUT = 5.0         # s to wait for the arm's joint_states
CANCEL_TIMEOUT = 5.0        # s to wait for the controller to confirm a cancel
CONNECT_TIMEOUT = 2.0       # s to wait for the subscribers to connect
POLL = 0.05                 # s


def check_before_sending(trajectory, points, joints):
    """Refuse (``InputError``) points that the controller would refuse.

    Joint names, finite values, increasing times, positions within the
    limits: ``kinematics.trajectory_points.point_problems``, the checks the
    simulated controller makes too. The verification of a whole program
    (collisions, speed and acceleration limits) belongs here as well, so
    that nothing reaches a robot unverified.
    """
    problem = point_problems(points.names, points.times, points.positions,
                             points.velocities, points.accelerations, joints)
    if problem:
        raise InputError(f"{trajectory.source}: not sent to the controller: {problem[1]}")


def connected(publisher, timeout=CONNECT_TIMEOUT):
    """Wait (at most ``timeout`` s) until every node the master lists as
    subscribing to ``publisher``'s topic is connected to it, so that a
    ``rosbag record`` started before records the trajectory sent."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not rospy.core.is_shutdown_requested():
        _, subscriptions, _ = rospy.get_master().getSystemState()[2]
        listed = next((nodes for topic, nodes in subscriptions
                       if topic == publisher.resolved_name), [])
        if publisher.get_num_connections() >= len(listed):
            return
        time.sleep(POLL)


def approach_delay(points, names, positions, speed):
    """``(delay s, joint, gap)``: how long the arm, at ``positions`` of the
    joints ``names``, takes to reach the first of ``points`` in a move at
    rest at both ends whose fastest joint peaks at ``speed``; 0 when every
    joint is within ``START_TOLERANCE`` of it (or none is in ``names``)."""
    now = dict(zip(names, positions))
    gaps = {name: abs(now[name] - value)
            for name, value in zip(points.names, points.positions[0].tolist()) if name in now}
    if not gaps or max(gaps.values()) <= START_TOLERANCE:
        return 0.0, None, 0.0
    name = max(gaps, key=gaps.get)
    return max(MIN_APPROACH, QUINTIC_PEAK * gaps[name] / speed), name, gaps[name]


class TrajectoryExecution:
    """``trajectory`` (a ``JointTrajectory``) on the robot's ``joints``,
    executed the ``mode`` way (``action`` or ``topic``); ``InputError`` for
    a bad parameter or a trajectory that ``check_before_sending`` refuses."""

    def __init__(self, trajectory, joints, mode, loop):
        self.mode, self.loop = mode, loop
        self.source = os.path.basename(str(trajectory.source))
        self.action_ns = read_parameter("~action_ns", "arm_controller/follow_joint_trajectory",
                                        str)
        self.path_tolerance = read_parameter("~path_tolerance", 0.0, float)
        self.goal_tolerance = read_parameter("~goal_tolerance", 0.0, float)
        self.goal_time_tolerance = read_parameter("~goal_time_tolerance", 0.0, float)
        self.server_timeout = read_parameter("~server_timeout", 10.0, float, minimum=0)
        self.approach_speed = read_parameter("~approach_speed", 0.5, float, above=0)
        self.points = controller_points(trajectory, joints)
        check_before_sending(trajectory, self.points, joints)
        jump = largest_velocity_jump(trajectory)
        if jump:
            rospy.logwarn(f"trajectory_player: {self.source}: the velocity of {jump[2]} jumps "
                          f"by {jump[0]:.3g} at t = {jump[1]:.3f} s (linear segments meet): "
                          f"no controller follows a jump, the arm leaves the path there")
        self.duration = float(self.points.times[-1])
        self._done = threading.Event()
        self._handle = None         # the goal under way
        self._cancelled = False
        self._stop_topic = None

    def spin(self):
        """Send, wait, report: the exit status (0 for success)."""
        rospy.on_shutdown(self._on_shutdown)
        if self.mode == "topic":
            return self._on_topic()
        # actionlib's ActionClient, not its SimpleActionClient: that one
        # compares each transition's goal handle with the one it stores after
        # sending, and a fast controller's first answer can come before.
        client = actionlib.ActionClient(self.action_ns, types().action)
        where = rospy.resolve_name(self.action_ns)
        if not client.wait_for_server(rospy.Duration(self.server_timeout)):
            if not rospy.core.is_shutdown_requested():
                self._report(f"no action server at {where} after {self.server_timeout:g} s "
                             f"(is the controller running?)", error=True)
            return 1
        while True:
            status = self._run_goal(client, where)
            if status or not self.loop or rospy.core.is_shutdown_requested():
                return status

    def _run_goal(self, client, where):
        trajectory = self._trajectory()

        def every_joint(tolerance):
            return {name: tolerance for name in self.points.names} if tolerance else None

        goal = goal_message(trajectory, every_joint(self.path_tolerance),
                            every_joint(self.goal_tolerance), self.goal_time_tolerance)
        done = self._done = threading.Event()

        def transition(handle):
            if handle.get_comm_state() == CommState.DONE:
                done.set()

        connected(client.pub_goal)
        self._handle = client.send_goal(goal, transition_cb=transition)
        rospy.loginfo(f"trajectory_player: sent {len(trajectory.points)} points "
                      f"({trajectory.points[-1].time_from_start.to_sec():.3f} s) to {where}")
        while not done.wait(POLL):
            if rospy.core.is_shutdown_requested():
                done.wait(CANCEL_TIMEOUT + 1.0)   # (the shutdown hook cancels)
                break
        handle, self._handle = self._handle, None
        return self._outcome(handle)

    def _outcome(self, handle):
        if handle.get_comm_state() != CommState.DONE:
            said = "cancel sent, not confirmed" if self._cancelled else "no result"
            self._report(f"{said} by the controller (goal "
                         f"{CommState.to_string(handle.get_comm_state())})", error=True)
            return 1
        state, result = handle.get_goal_status(), handle.get_result()
        text = handle.get_goal_status_text()
        if state == GoalStatus.SUCCEEDED and result is not None and result.error_code == 0:
            self._report(f"SUCCESSFUL: {self.source} ({self.duration:.3f} s)")
            return 0
        if state in (GoalStatus.PREEMPTED, GoalStatus.RECALLED):
            self._report("cancelled: the controller stopped the arm" if self._cancelled else
                         f"preempted: {text or 'another goal replaced it'}", error=True)
            return 1
        if result is None or state not in (GoalStatus.ABORTED, GoalStatus.REJECTED,
                                           GoalStatus.SUCCEEDED):
            self._report(f"no result from the controller (goal "
                         f"{get_name_of_constant(GoalStatus, state)})", error=True)
            return 1
        code = result.error_code
        verb = "refused" if state == GoalStatus.REJECTED else "failed"
        self._report(f"{verb}: {ERROR_NAMES.get(code, 'error')} ({code})"
                     + (f": {result.error_string}" if result.error_string else ""), error=True)
        return 1

    def _on_topic(self):
        publisher = rospy.Publisher("joint_path_command", JointTrajectory, queue_size=1,
                                    latch=True)
        where = publisher.resolved_name
        # 0 waits for ever, as actionlib's wait_for_server does
        deadline = time.monotonic() + (self.server_timeout or math.inf)
        while publisher.get_num_connections() < 1:
            if rospy.core.is_shutdown_requested():
                return 1
            if time.monotonic() > deadline:
                self._report(f"nobody subscribes to {where} after "
                             f"{self.server_timeout:g} s (is the robot's driver running?)",
                             error=True)
                return 1
            time.sleep(POLL)
        trajectory = self._trajectory()
        self._stop_topic = publisher
        connected(publisher)
        publisher.publish(trajectory)
        end = rospy.get_time() + trajectory.points[-1].time_from_start.to_sec()
        rospy.loginfo(f"trajectory_player: sent {len(trajectory.points)} points on {where}")
        while rospy.get_time() < end:
            if rospy.core.is_shutdown_requested():
                self._report(f"stopped: sent an empty trajectory on {where}", error=True)
                return 1
            time.sleep(POLL)
        self._stop_topic = None     # done: the shutdown must not stop a late arm
        self._report(f"sent: {self.source} ({self.duration:.3f} s) on {where}")
        return 0

    def _trajectory(self):
        """The points as a ``trajectory_msgs/JointTrajectory``, put off to
        give the arm time to reach the first."""
        points = self.points
        delay = self._approach()
        return joint_trajectory(points.names, points.times + delay, points.positions,
                                points.velocities, points.accelerations)

    def _approach(self):
        """Seconds to reach the first point from where ``joint_states`` has the arm."""
        try:
            state = rospy.wait_for_message("joint_states", JointState, STATE_TIMEOUT)
        except rospy.ROSException:
            if not rospy.core.is_shutdown_requested():
                rospy.logwarn(f"trajectory_player: no {rospy.resolve_name('joint_states')} in "
                              f"{STATE_TIMEOUT:g} s: the trajectory goes as it is, from its "
                              f"first point")
            return 0.0
        delay, name, gap = approach_delay(self.points, state.name, state.position,
                                          self.approach_speed)
        if delay:
            rospy.loginfo(f"trajectory_player: the arm is {gap:.4f} from the start "
                          f"({name}): {delay:.2f} s to get there first")
        return delay

    def _on_shutdown(self):
        """rospy's shutdown hook, before the topics close: stop the arm."""
        handle = self._handle
        if handle is not None:
            self._cancelled = True
            handle.cancel()
            self._done.wait(CANCEL_TIMEOUT)
        elif self._stop_topic is not None:
            self._stop_topic.publish(JointTrajectory(joint_names=list(self.points.names)))

    @staticmethod
    def _report(text, error=False):
        (rospy.logerr if error else rospy.loginfo)(f"trajectory_player: {text}")
