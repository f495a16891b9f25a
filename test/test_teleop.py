"""The tool teleop without ROS (``dq_fk.ros.teleop.ToolTeleop``), by the matrix oracle.

test/ros/tool_teleop.test runs the node itself against /tf.
"""

import math
import os

import numpy as np
import pytest

from dq_fk import InputError, KinematicTree
from oracle import LIRL15_ROWS, chain_matrices, quaternion_of_matrix

teleop = pytest.importorskip("dq_fk.ros.teleop")   # rospy, interactive_markers

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
START = [0.0, 0.3, -0.5, 0.0, 0.8, 0.0]


def tool(q):
    return chain_matrices(LIRL15_ROWS, q)[-1]


def target_of(m):
    return m[:3, 3], quaternion_of_matrix(m[:3, :3])


@pytest.fixture
def arm():
    tree = KinematicTree.from_file(os.path.join(ROOT, "urdf", "lirl15.urdf"))
    return teleop.ToolTeleop(tree, "tool0", START)


def test_a_target_moves_the_joints_and_a_failure_holds_them(arm):
    np.testing.assert_allclose(arm.q, START)
    goal = tool([0.25, 0.45, -0.35, 0.3, 0.9, -0.2])
    assert arm.move_to(target_of(goal), now=10.0)
    assert np.abs(tool(arm.q) - goal).max() < 1e-9
    assert arm.failure is None
    held = arm.q.copy()
    far = goal.copy()
    far[:3, 3] = [3.0, 0.0, 0.5]
    assert not arm.move_to(target_of(far), now=10.1)
    np.testing.assert_array_equal(arm.q, held)
    assert arm.failure.startswith("unreachable: position error")
    assert np.all(arm.state(10.1)[1] == 0)   # a failed target moves nothing


def test_velocities_of_a_drag_and_their_twist(arm):
    start = tool(arm.q)
    for k in range(1, 4):
        goal = start.copy()
        goal[:3, 3] += [0.0, 0.0, -0.01 * k]
        assert arm.move_to(target_of(goal), now=1.0 + 0.05 * k)
    before = arm.q.copy()
    goal[:3, 3] += [0.0, 0.0, -0.01]
    assert arm.move_to(target_of(goal), now=1.2)
    q, velocity = arm.state(1.2)
    np.testing.assert_array_equal(q, arm.q)
    np.testing.assert_allclose(velocity, (arm.q - before) / 0.05, rtol=1e-12)
    # the twist is J qdot: the oracle's motion of the tool for that velocity
    h = 1e-6
    ahead, behind = tool(arm.q + h * velocity), tool(arm.q - h * velocity)
    linear = (ahead[:3, 3] - behind[:3, 3]) / (2 * h)
    np.testing.assert_allclose(arm.twist(q, velocity)[:3], linear, atol=1e-7)
    assert math.isclose(np.linalg.norm(linear), 0.01 / 0.05, rel_tol=0.05)
    # still after the window
    assert np.all(arm.state(1.2 + teleop.VELOCITY_WINDOW + 0.01)[1] == 0)


def test_the_start_is_checked():
    tree = KinematicTree.from_file(os.path.join(ROOT, "urdf", "lirl15.urdf"))
    with pytest.raises(InputError, match="expected 6 joint values"):
        teleop.ToolTeleop(tree, "tool0", [0, 0, 0])
    with pytest.raises(InputError, match="no link 'hand'"):
        teleop.ToolTeleop(tree, "hand")
    at_limit = teleop.ToolTeleop(tree, None, [0, 0, 0, 0, 2.182, 0])
    assert at_limit.link == "tool0" and at_limit.q[4] == tree.upper_limits[4]
    resting = teleop.ToolTeleop(tree)
    np.testing.assert_array_equal(resting.q, np.zeros(6))


@pytest.mark.parametrize("initial, message", [
    ([0, 0, 0, 0, 90, 0], "initial positions: joint_5 at 90 rad is outside its limits "
                          "[-2.182, 2.182] rad (degrees given for radians?)"),
    ([10, 0, 0, 0, 0, 0], "initial positions: joint_1 at 10 rad is outside"),
    ([0, 1e308, 0, 0, 0, 0], "initial positions: joint_2 at 1e+308 rad is outside"),
])
def test_a_start_outside_the_limits_is_refused_not_clipped(initial, message):
    """Issue 21, point 16: degrees by mistake put joint_5 at its 2.182 rad
    limit, and 10 or 1e308 were taken, without a word."""
    tree = KinematicTree.from_file(os.path.join(ROOT, "urdf", "lirl15.urdf"))
    with pytest.raises(InputError) as caught:
        teleop.ToolTeleop(tree, "tool0", initial)
    assert str(caught.value).startswith(message), str(caught.value)


@pytest.mark.parametrize("target, frame, failure", [
    (((math.nan, 0, 0.5), (1, 0, 0, 0)), None,
     "target refused: target position: contains NaN or Inf"),
    (((math.inf, 0, 0.5), (1, 0, 0, 0)), None, "target refused: target position: contains"),
    (((0.9, 0, 0.5), (0, 0, 0, 0)), None,
     "target refused: target quaternion: not a unit quaternion (norm 0)"),
    (((0.9, 0, 0.5), (1, 1, 0, 0)), None,
     "target refused: target quaternion: not a unit quaternion (norm 1.41421356)"),
    (((0.9, 0, 0.5), (math.nan, 0, 0, 0)), None,
     "target refused: target quaternion: contains NaN or Inf"),
    (((0.9, 0, 0.5), (1, 0, 0, 0)), "tool0",
     "target in frame 'tool0' ignored: give it in base_link"),
])
def test_a_refused_target_holds_the_arm_and_says_why(arm, target, frame, failure):
    """Issue 21, point 15: these left the status at ok (or the reason
    before): the node only logged a rate-limited warning."""
    goal = tool([0.25, 0.45, -0.35, 0.3, 0.9, -0.2])
    assert arm.move_to(target_of(goal), now=1.0) and arm.failure is None
    held = arm.q.copy()
    assert not arm.move_to(target, now=1.1, frame=frame)
    assert arm.failure.startswith(failure), arm.failure
    np.testing.assert_array_equal(arm.q, held)
    assert arm.move_to(target_of(goal), now=1.2, frame="/base_link")
    assert arm.failure is None
