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
    assert np.all(arm.velocity(10.1) == 0)   # a failed target moves nothing


def test_velocities_of_a_drag_and_their_twist(arm):
    start = tool(arm.q)
    for k in range(1, 4):
        goal = start.copy()
        goal[:3, 3] += [0.0, 0.0, -0.01 * k]
        assert arm.move_to(target_of(goal), now=1.0 + 0.05 * k)
    before = arm.q.copy()
    goal[:3, 3] += [0.0, 0.0, -0.01]
    assert arm.move_to(target_of(goal), now=1.2)
    velocity = arm.velocity(1.2)
    np.testing.assert_allclose(velocity, (arm.q - before) / 0.05, rtol=1e-12)
    # the twist is J qdot: the oracle's motion of the tool for that velocity
    h = 1e-6
    ahead, behind = tool(arm.q + h * velocity), tool(arm.q - h * velocity)
    linear = (ahead[:3, 3] - behind[:3, 3]) / (2 * h)
    np.testing.assert_allclose(arm.twist(velocity)[:3], linear, atol=1e-7)
    assert math.isclose(np.linalg.norm(linear), 0.01 / 0.05, rel_tol=0.05)
    # still after the window
    assert np.all(arm.velocity(1.2 + teleop.VELOCITY_WINDOW + 0.01) == 0)


def test_the_start_is_checked_and_kept_within_the_limits():
    tree = KinematicTree.from_file(os.path.join(ROOT, "urdf", "lirl15.urdf"))
    with pytest.raises(InputError, match="expected 6 joint values"):
        teleop.ToolTeleop(tree, "tool0", [0, 0, 0])
    with pytest.raises(InputError, match="no link 'hand'"):
        teleop.ToolTeleop(tree, "hand")
    beyond = teleop.ToolTeleop(tree, None, [0, 0, 0, 0, 9.0, 0])
    assert beyond.link == "tool0" and beyond.q[4] == tree.upper_limits[4]
    resting = teleop.ToolTeleop(tree)
    np.testing.assert_array_equal(resting.q, np.zeros(6))
