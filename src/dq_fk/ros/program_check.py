"""The trajectory player's check of its program at load (``verify``), and the
planned tool path it publishes.

Given ``~scene`` (a scene file), the player verifies the program in it
before it plays or sends a single point: collisions all along, the limits
(``~limits``: a MoveIt-style joint_limits.yaml; default: the URDF's
positions and velocities; a program with ``timing: optimal`` is timed
within the ``<robot>_joint_limits.yaml`` found beside it even so, and a
waypoint trajectory of linear segments, whose velocity steps break any
acceleration limit, still plays), as played (looping or once). A program that
collides or breaks a limit is refused, one line naming the segment and the
time, and the node ends with a configuration error (exit 2), unless
``~allow_violations`` is true: then each problem is a warning and it plays.
It publishes ``~planned_path`` (``visualization_msgs/Marker``, latched):
the tool's path as a line strip coloured by the clearance, green, orange
within ``~warning_distance`` (0.05 m) of the scene, red where it collides
(with the scene or itself) or breaks a limit.
"""

import rospy
from visualization_msgs.msg import Marker

from ..algebra.dual_quaternion import position
from ..algebra.errors import InputError
from ..kinematics.tool_model import ToolModel
from ..verification import verify
from ..verification.profile import BAD, CLEAR, NEAR, clearance_profile, path_states
from .collision_monitor import DEFAULT_WARNING
from .collision_node import (CLEAR_RGBA, COLLIDING_RGBA, COLLISION_BACKEND, WARNED_RGBA,
                             collision_from_parameters)
from .messages import path_marker
from .parameters import read_parameter

PATH_WIDTH = 0.006


def check_program(trajectory, loop, limits):
    """Verify ``trajectory`` if ``~scene`` is set, within ``limits`` (the
    ``~limits`` file's; None: the URDF's): the ``Marker`` of its planned
    path, or None without a scene; ``InputError`` if refused."""
    if not read_parameter("~scene", "", str):
        return None
    allow = read_parameter("~allow_violations", False, bool)
    warning = read_parameter("~warning_distance", DEFAULT_WARNING, float, minimum=0)
    model, scene, _, _ = collision_from_parameters("trajectory_player")
    report = verify(trajectory, model, scene, limits, loop=loop, backend=COLLISION_BACKEND)
    problems = report.problems()
    if problems and not allow:
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        raise InputError(f"{trajectory.source}: refused: {problems[0]}{more}; "
                         f"_allow_violations:=true plays it anyway")
    for line in problems:
        rospy.logwarn(f"trajectory_player: {trajectory.source}: {line}")
    least = report.clearance
    rospy.loginfo(f"trajectory_player: verified in {scene.source}: "
                  f"{'ok' if report.ok else 'NOT OK'}, least clearance "
                  f"{1000 * least.clearance:.1f} mm at {least.clearance_time:.3f} s "
                  f"({least.label}), cycle {report.duration:.3f} s")
    return _path(report, model, warning)


def _path(report, model, warning):
    times, clearance = clearance_profile(report, model, scene_within=warning)
    tool = ToolModel(model.tree)
    points = position(tool.pose(report.motion.at(times)))
    rgba = {CLEAR: CLEAR_RGBA, NEAR: WARNED_RGBA, BAD: COLLIDING_RGBA}
    colours = [rgba[s] for s in path_states(report, times, clearance, warning)]
    return path_marker(model.tree.root, "planned_path", points, colours, PATH_WIDTH,
                       rospy.Time.now())


def planned_path_publisher():
    return rospy.Publisher("~planned_path", Marker, queue_size=1, latch=True)
