"""``control_msgs/FollowJointTrajectory``, the action ROS arm controllers
serve, for rospy: control_msgs's own classes where they are installed (a
ROS Noetic machine), else declared here.

Debian 12 ships actionlib and trajectory_msgs but no control_msgs. A
controller accepts a goal only when the type's MD5 sum is its own, and
genmsg computes that sum from the field and constant lines of the
definitions (comments and spacing do not count), so the lines below are
those of control_msgs 1.5 (github.com/ros-controls/control_msgs, tag
1.5.2: ``action/FollowJointTrajectory.action`` and
``msg/JointTolerance.msg``), in their order, without their comments; the
wrappers are those actionlib's genaction makes of every action. genpy
builds the classes from them, with the installed definitions of the types
they use (``std_msgs/Header``, ``actionlib_msgs/GoalID`` and
``GoalStatus``, ``trajectory_msgs/JointTrajectory`` and
``JointTrajectoryPoint``). test/test_follow_joint_trajectory.py checks
every sum against the published ones.

``goal_message`` and ``trajectory_arrays`` convert between the goal's
trajectory and arrays; ``ERROR_NAMES`` names the result's error codes.
"""

import collections
import functools

import numpy as np

PACKAGE = "control_msgs"
ACTION = "FollowJointTrajectory"

GOAL = """trajectory_msgs/JointTrajectory trajectory
JointTolerance[] path_tolerance
JointTolerance[] goal_tolerance
duration goal_time_tolerance
"""
RESULT = """int32 error_code
int32 SUCCESSFUL = 0
int32 INVALID_GOAL = -1
int32 INVALID_JOINTS = -2
int32 OLD_HEADER_TIMESTAMP = -3
int32 PATH_TOLERANCE_VIOLATED = -4
int32 GOAL_TOLERANCE_VIOLATED = -5
string error_string
"""
FEEDBACK = """Header header
string[] joint_names
trajectory_msgs/JointTrajectoryPoint desired
trajectory_msgs/JointTrajectoryPoint actual
trajectory_msgs/JointTrajectoryPoint error
"""
JOINT_TOLERANCE = """string name
float64 position
float64 velocity
float64 acceleration
"""
# genaction: the action and the three messages actionlib sends.
WRAPPERS = {
    "Action": f"{ACTION}ActionGoal action_goal\n{ACTION}ActionResult action_result\n"
              f"{ACTION}ActionFeedback action_feedback\n",
    "ActionGoal": f"Header header\nactionlib_msgs/GoalID goal_id\n{ACTION}Goal goal\n",
    "ActionResult": f"Header header\nactionlib_msgs/GoalStatus status\n{ACTION}Result result\n",
    "ActionFeedback": f"Header header\nactionlib_msgs/GoalStatus status\n"
                      f"{ACTION}Feedback feedback\n",
}
DEFINITIONS = {f"{PACKAGE}/{ACTION}{part}": text for part, text in
               [("Goal", GOAL), ("Result", RESULT), ("Feedback", FEEDBACK)]
               + list(WRAPPERS.items())}
DEFINITIONS[f"{PACKAGE}/JointTolerance"] = JOINT_TOLERANCE
SEPARATOR = "\n" + "=" * 80 + "\n"

# The error codes of the result, by value.
ERROR_NAMES = {0: "SUCCESSFUL", -1: "INVALID_GOAL", -2: "INVALID_JOINTS",
               -3: "OLD_HEADER_TIMESTAMP", -4: "PATH_TOLERANCE_VIOLATED",
               -5: "GOAL_TOLERANCE_VIOLATED"}

Types = collections.namedtuple("Types", [
    "action", "goal", "result", "feedback", "action_goal", "action_result",
    "action_feedback", "joint_tolerance", "source"])


def _installed_definition(name):
    """The definition of an installed message type, without those of the
    types it uses."""
    import importlib
    package, base = name.split("/")
    cls = getattr(importlib.import_module(f"{package}.msg"), base)
    return cls._full_text.split(SEPARATOR)[0]


@functools.lru_cache(maxsize=None)
def declared_types():
    """``Types`` built by genpy from the definitions of this module."""
    import genpy.dynamic
    used = ["std_msgs/Header", "actionlib_msgs/GoalID", "actionlib_msgs/GoalStatus",
            "trajectory_msgs/JointTrajectory", "trajectory_msgs/JointTrajectoryPoint"]
    core = f"{PACKAGE}/{ACTION}Action"
    sections = [DEFINITIONS[core]] + [
        f"MSG: {name}\n{text}" for name, text in DEFINITIONS.items() if name != core
    ] + [f"MSG: {name}\n{_installed_definition(name)}" for name in used]
    classes = genpy.dynamic.generate_dynamic(core, SEPARATOR.join(sections))
    return Types(*(classes[f"{PACKAGE}/{name}"] for name in (
        f"{ACTION}Action", f"{ACTION}Goal", f"{ACTION}Result", f"{ACTION}Feedback",
        f"{ACTION}ActionGoal", f"{ACTION}ActionResult", f"{ACTION}ActionFeedback",
        "JointTolerance")), source="declared here (control_msgs 1.5's definitions)")


@functools.lru_cache(maxsize=None)
def types():
    """control_msgs's ``Types`` where control_msgs is installed, else ``declared_types()``."""
    try:
        from control_msgs import msg
    except ImportError:
        return declared_types()
    return Types(*(getattr(msg, name) for name in (
        f"{ACTION}Action", f"{ACTION}Goal", f"{ACTION}Result", f"{ACTION}Feedback",
        f"{ACTION}ActionGoal", f"{ACTION}ActionResult", f"{ACTION}ActionFeedback",
        "JointTolerance")), source="control_msgs")


def joint_trajectory(names, times, positions, velocities=None, accelerations=None,
                     stamp=None):
    """A ``trajectory_msgs/JointTrajectory``: one point per time (s from its
    start); ``velocities`` and ``accelerations`` ``(K, n)`` or None (the
    points then leave them empty). A zero ``stamp`` means "start now"."""
    import rospy
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    message = JointTrajectory()
    if stamp is not None:
        message.header.stamp = stamp
    message.joint_names = list(names)
    for k, t in enumerate(np.asarray(times, dtype=float).tolist()):
        point = JointTrajectoryPoint()
        point.positions = np.asarray(positions[k], dtype=float).tolist()
        if velocities is not None:
            point.velocities = np.asarray(velocities[k], dtype=float).tolist()
        if accelerations is not None:
            point.accelerations = np.asarray(accelerations[k], dtype=float).tolist()
        point.time_from_start = rospy.Duration.from_sec(t)
        message.points.append(point)
    return message


def goal_message(trajectory, path_tolerance=None, goal_tolerance=None,
                 goal_time_tolerance=0.0):
    """A ``FollowJointTrajectoryGoal`` of a ``trajectory_msgs/JointTrajectory``.

    ``path_tolerance`` and ``goal_tolerance``: ``{joint: position
    tolerance}`` (rad or m); a joint left out takes the controller's
    default, as does a tolerance of 0; -1 lifts the controller's.
    """
    import rospy

    kinds = types()
    goal = kinds.goal()
    goal.trajectory = trajectory
    for tolerances, field in ((path_tolerance, goal.path_tolerance),
                              (goal_tolerance, goal.goal_tolerance)):
        for name, position in (tolerances or {}).items():
            field.append(kinds.joint_tolerance(name=name, position=float(position)))
    goal.goal_time_tolerance = rospy.Duration.from_sec(goal_time_tolerance)
    return goal


def trajectory_arrays(trajectory):
    """``(names, times (K,), positions (K, n), velocities, accelerations)`` of
    a ``trajectory_msgs/JointTrajectory``: each of the last three an array,
    or None when a point leaves that field empty, or a list of each point's
    values when their lengths differ (to be refused by whoever reads it)."""
    points = trajectory.points
    times = np.array([p.time_from_start.to_sec() for p in points], dtype=float)

    def column(field):
        rows = [list(getattr(p, field)) for p in points]
        if not rows or not any(rows):
            return None
        lengths = {len(row) for row in rows}
        return np.array(rows, dtype=float) if len(lengths) == 1 else rows

    return (list(trajectory.joint_names), times, column("positions"),
            column("velocities"), column("accelerations"))


def goal_arrays(goal):
    """What a controller reads of a ``FollowJointTrajectoryGoal``: the
    ``trajectory_arrays`` of its trajectory, its tolerances as ``(joint,
    position, velocity, acceleration)`` entries, its goal time tolerance (s)
    and its trajectory's stamp (a ``rospy.Time``)."""
    def entries(tolerances):
        return [(t.name, t.position, t.velocity, t.acceleration) for t in tolerances]

    return (trajectory_arrays(goal.trajectory), entries(goal.path_tolerance),
            entries(goal.goal_tolerance), goal.goal_time_tolerance.to_sec(),
            goal.trajectory.header.stamp)


def result_message(code, text=""):
    result = types().result()
    result.error_code = int(code)
    result.error_string = text
    return result


def feedback_message(names, stamp, since_start, desired, actual):
    """A ``FollowJointTrajectoryFeedback``: ``desired`` and ``actual`` are
    ``(positions, velocities, accelerations)``, each ``(n,)``; the error is
    desired minus actual. ``since_start``, s since the trajectory's start,
    is the time from start of the desired and the actual point (as
    joint_trajectory_controller gives it in the actual one)."""
    import rospy
    from trajectory_msgs.msg import JointTrajectoryPoint

    feedback = types().feedback()
    feedback.header.stamp = stamp
    feedback.joint_names = list(names)
    error = [np.asarray(d, dtype=float) - np.asarray(a, dtype=float)
             for d, a in zip(desired, actual)]
    for field, state in (("desired", desired), ("actual", actual), ("error", error)):
        point = JointTrajectoryPoint()
        point.positions, point.velocities, point.accelerations = (
            np.asarray(values, dtype=float).tolist() for values in state)
        point.time_from_start = rospy.Duration.from_sec(since_start if state is not error
                                                        else 0.0)
        setattr(feedback, field, point)
    return feedback
