"""The tool teleop keeps its arm's configuration (issue 19), without ROS.

``dq_fk.ros.teleop.ToolTeleop`` on LIRL15's URDF, judged by the matrix
oracle: poses by test/oracle.py's DH matrices, the configuration of each
joint vector by the labels' definitions computed from the oracle's frames
(test_closed_form_ik.labels). test/ros/tool_teleop.test runs the node.
"""

import os

import numpy as np
import pytest

from dq_fk import KinematicTree
from oracle import LIRL15_ROWS, chain_matrices, quaternion_of_matrix
from test_closed_form_ik import LIMITS, Arm, labels

teleop = pytest.importorskip("dq_fk.ros.teleop")   # rospy, interactive_markers

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
START = [0.0, 0.3, -0.5, 0.0, 0.8, 0.0]
ORACLE = Arm(LIRL15_ROWS, limits=LIMITS["lirl15"])
TOLERANCE = 1e-12 + 1e-13      # m, the closed form's check and the oracle's rounding


def tool(q):
    return chain_matrices(LIRL15_ROWS, q)[-1]


def target_of(m):
    return m[:3, 3], quaternion_of_matrix(m[:3, :3])


def configuration(q):
    return " ".join(labels(ORACLE, q, "spherical")[0])


def over_the_top(x):
    """The start's tool orientation at (x, 0, 1.5): x < 0 puts the wrist
    centre behind joint 1's axis."""
    m = tool(START)
    m[:3, 3] = [x, 0.0, 1.5]
    return m


@pytest.fixture
def tree():
    return KinematicTree.from_file(os.path.join(ROOT, "urdf", "lirl15.urdf"))


def test_a_drag_over_the_top_keeps_the_configuration_then_holds(tree):
    arm = teleop.ToolTeleop(tree, "tool0", START)
    assert configuration(arm.q) == "front up noflip"
    assert arm.configuration == {"shoulder": "front", "elbow": "up", "wrist": "noflip"}
    for k, x in enumerate(np.linspace(0.8, 0.1, 15)):
        goal = over_the_top(x)
        assert arm.move_to(target_of(goal), now=1.0 + 0.05 * k), arm.failure
        assert np.abs(tool(arm.q) - goal)[:3, 3].max() <= TOLERANCE
        assert np.abs(tool(arm.q) - goal)[:3, :3].max() <= 1e-12
        assert configuration(arm.q) == "front up noflip"
    held = arm.q.copy()
    behind = over_the_top(-0.1)
    assert not arm.move_to(target_of(behind), now=2.0)
    np.testing.assert_array_equal(arm.q, held)
    assert arm.failure.startswith("needs another configuration: the arm is front up "
                                  "noflip; the target is reached back "), arm.failure
    # the configurations it names do reach it, by the oracle
    named = arm.failure.split("is reached ")[1].split(" (")[0].split(" or ")
    reaching = {configuration(s.q) for s in tree.ik_all(target_of(behind))}
    assert set(named) == reaching and "front up noflip" not in reaching
    for s in tree.ik_all(target_of(behind)):
        assert np.abs(tool(s.q) - behind)[:3, 3].max() <= TOLERANCE
    # back in front, the drag goes on from where the arm held
    assert arm.move_to(target_of(over_the_top(0.2)), now=2.1)
    assert configuration(arm.q) == "front up noflip"


def test_a_start_at_a_singularity_keeps_the_labels_it_has(tree):
    """At q = 0 LIRL15's wrist is straight (q5 = 0): noflip and flip are
    as near. The wrist's label is left open until a move leaves the
    singularity; keeping "noflip" (the label there) turned joints 4 and 6
    half a turn for a target of q5 = -0.05."""
    arm = teleop.ToolTeleop(tree, "tool0", np.zeros(6))
    assert arm.configuration == {"shoulder": "front", "elbow": "up"}
    q = np.array([0.0, 0.0, 0.0, 0.3, -0.05, 0.2])
    assert arm.move_to(target_of(tool(q)), now=1.0), arm.failure
    np.testing.assert_allclose(arm.q, q, atol=1e-9)
    assert arm.configuration == {"shoulder": "front", "elbow": "up", "wrist": "flip"}
    assert configuration(arm.q) == "front up flip"


def test_a_target_out_of_reach_of_every_configuration_says_unreachable(tree):
    arm = teleop.ToolTeleop(tree, "tool0", START)
    far = tool(START)
    far[:3, 3] = [3.0, 0.0, 0.5]
    assert not arm.move_to(target_of(far), now=1.0)
    assert arm.failure.startswith("unreachable: position error"), arm.failure
    np.testing.assert_array_equal(arm.q, START)


def test_the_nearest_solution_in_the_configuration(tree):
    """Each move is the solution of the kept configuration nearest the
    current joint values, among every solution (ik_all) of the target."""
    arm = teleop.ToolTeleop(tree, "tool0", START)
    generator = np.random.default_rng(23)
    for k in range(20):
        before = arm.q.copy()
        goal = tool(before + generator.uniform(-0.05, 0.05, 6))
        if not arm.move_to(target_of(goal), now=1.0 + k):
            continue
        same = [s.q for s in tree.ik_all(target_of(goal))
                if configuration(s.q) == "front up noflip"]
        nearest = min(same, key=lambda q: np.linalg.norm(q - before))
        np.testing.assert_allclose(arm.q, nearest, atol=1e-9)
        assert configuration(arm.q) == "front up noflip"


def test_switching_allowed_is_the_numerical_search_as_before(tree):
    """~keep_configuration false: inverse kinematics from the current joint
    values, numerically, as the teleop did before (and what the drag above
    did before it kept the configuration): over the top the arm goes on,
    shoulder and elbow changing as they pass the shoulder singularity."""
    arm = teleop.ToolTeleop(tree, "tool0", START, keep_configuration=False)
    assert arm.configuration is None
    for k, x in enumerate(np.linspace(0.8, -0.1, 10)):
        assert arm.move_to(target_of(over_the_top(x)), now=1.0 + 0.05 * k), arm.failure
        assert np.abs(tool(arm.q) - over_the_top(x))[:3, 3].max() <= 1e-9
    assert configuration(arm.q) == "back down noflip"


def test_a_model_without_a_closed_form_follows_numerically():
    tree = KinematicTree.from_file(os.path.join(ROOT, "test", "urdf", "branchy.urdf"))
    arm = teleop.ToolTeleop(tree, "left_tool")
    assert arm.configuration is None
    goal = tree.fk(arm.q + 0.05, links=["left_tool"])[0]
    assert arm.move_to(goal, now=1.0), arm.failure
