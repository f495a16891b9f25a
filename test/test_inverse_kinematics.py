"""Inverse kinematics: round trips and honest failures, judged by matrix oracles.

Targets come from test/oracle.py's (and test/urdf_oracle.py's) 4x4 matrices
at random joint values; every solution is put back through the oracle, so
a wrong answer reported as converged fails here whatever dq_fk computed.
"""

import math
import os

import numpy as np
import pytest

from dq_fk import DHChain, DHJoint, InputError, KinematicTree
from oracle import LIRL15_ROWS, chain_matrices, dq_of_matrix
from urdf_oracle import MatrixURDF

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CONFIG = os.path.join(ROOT, "config")
TOLERANCE = 1e-9          # m and rad, the solver's defaults
ORACLE_SLACK = 1e-12      # the oracle's own rounding
REACH = 0.45 + 0.15 + 0.61 + 0.11 + 0.66 + 0.1   # LIRL15: no pose is farther (m)


def rows_of(chain):
    return [(j.type, j.theta_offset, j.d, j.a, j.alpha) for j in chain.joints]


def pose_distance(a, b):
    """Position (m) and rotation (rad) between two 4x4 poses: the rotation
    from |Ra - Rb| = 2 sqrt(2) sin(angle / 2) (Frobenius), exact near 0."""
    chord = np.linalg.norm(a[:3, :3] - b[:3, :3]) / (2 * math.sqrt(2))
    return float(np.linalg.norm(a[:3, 3] - b[:3, 3])), 2 * math.asin(min(1.0, chord))


def check_round_trips(solve, matrix, q_true, lower, upper):
    """Solve for the oracle's pose at every row of ``q_true``; every
    solution converged, within the limits, and at the target by the oracle."""
    targets = np.array([dq_of_matrix(matrix(q)) for q in q_true])
    result = solve(targets)
    assert list(result.status) == ["converged"] * len(q_true)
    assert np.all(result.success)
    assert np.all((result.q >= lower) & (result.q <= upper))
    for k, q in enumerate(q_true):
        position, rotation = pose_distance(matrix(result.q[k]), matrix(q))
        assert position <= TOLERANCE + ORACLE_SLACK, k
        assert rotation <= TOLERANCE + ORACLE_SLACK, k
        assert result.position_error[k] <= TOLERANCE
        assert result.rotation_error[k] <= TOLERANCE
    return result


@pytest.mark.parametrize("robot", ["lirl15", "ur5"])
def test_1000_reachable_targets_all_converge_from_other_seeds(robot):
    chain = DHChain.from_yaml(os.path.join(CONFIG, f"{robot}_dh.yaml"))
    rows = LIRL15_ROWS if robot == "lirl15" else rows_of(chain)
    rng = np.random.default_rng(1000)
    lower, upper = chain.lower_limits, chain.upper_limits
    q_true = rng.uniform(lower, upper, (1000, 6))
    q_true[:20, 2] = upper[2]          # some at a limit
    q_true[20:40, 1] = lower[1]
    seeds = rng.uniform(lower, upper, (1000, 6))
    check_round_trips(lambda targets: chain.ik(targets, q0=seeds, seed=5),
                      lambda q: chain_matrices(rows, q)[-1], q_true, lower, upper)


def test_one_target_gives_floats_and_the_same_answer_in_every_form():
    chain = DHChain.from_yaml(os.path.join(CONFIG, "lirl15_dh.yaml"))
    q = np.array([0.4, 0.3, -0.5, 1.0, 0.7, -0.3])
    m = chain_matrices(LIRL15_ROWS, q)[-1]
    target = dq_of_matrix(m)
    result = chain.ik(target)
    assert result.status == "converged" and result.success is True
    assert isinstance(result.position_error, float) and result.q.shape == (6,)
    assert pose_distance(chain_matrices(LIRL15_ROWS, result.q)[-1], m)[0] <= 1e-9
    by_parts = chain.ik((m[:3, 3], target[:4]))
    np.testing.assert_allclose(by_parts.q, result.q, atol=1e-12)
    # -target is the same pose
    assert chain.ik(-target).status == "converged"
    assert result.describe().startswith("converged: position error")
    # from a seed near the answer it stays on that answer's branch
    near = chain.ik(target, q0=q + 0.01)
    np.testing.assert_allclose(near.q, q, atol=1e-7)
    assert near.seeds == 1


def check_tree_round_trips(path, link, count, seed):
    """IK of ``link`` of the URDF at ``path`` for the URDF oracle's poses of
    ``count`` random configurations (continuous joints within +-pi)."""
    tree = KinematicTree.from_file(path)
    with open(path, encoding="utf-8") as stream:
        oracle = MatrixURDF(stream.read())

    def matrix(q):
        return oracle.link_poses(dict(zip(tree.joint_names, q)))[link]
    lower, upper = tree.lower_limits, tree.upper_limits
    low = np.where(np.isfinite(lower), lower, -math.pi)
    high = np.where(np.isfinite(upper), upper, math.pi)
    q_true = np.random.default_rng(seed).uniform(low, high, (count, len(lower)))
    check_round_trips(lambda targets: tree.ik(targets, link=link, seed=2),
                      matrix, q_true, lower, upper)


def test_urdf_tree_round_trips_for_lirl15_tool0():
    check_tree_round_trips(os.path.join(ROOT, "urdf", "lirl15.urdf"), "tool0", 200, 33)


def test_urdf_tree_with_a_prismatic_lift_a_continuous_joint_and_a_branch():
    check_tree_round_trips(os.path.join(HERE, "urdf", "branchy.urdf"), "left_tool", 100, 8)


def test_targets_outside_the_workspace_are_unreachable_with_the_closest_pose():
    chain = DHChain.from_yaml(os.path.join(CONFIG, "lirl15_dh.yaml"))
    rng = np.random.default_rng(4)
    directions = rng.normal(size=(12, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    positions = (REACH + 1.0) * directions
    quaternions = rng.normal(size=(12, 4))
    quaternions /= np.linalg.norm(quaternions, axis=1, keepdims=True)
    result = chain.ik((positions, quaternions), seeds=20)
    assert list(result.status) == ["unreachable"] * 12
    assert not np.any(result.success)
    lower, upper = chain.lower_limits, chain.upper_limits
    assert np.all((result.q >= lower) & (result.q <= upper))
    for k in range(12):
        reached = chain_matrices(LIRL15_ROWS, result.q[k])[-1]
        # the error it reports is the oracle's distance from its pose to the target
        assert math.isclose(result.position_error[k],
                            np.linalg.norm(reached[:3, 3] - positions[k]), abs_tol=1e-9)
        assert result.position_error[k] >= 1.0 - 1e-9
        np.testing.assert_allclose(result.pose[k], chain.fk(result.q[k]), atol=1e-12)
        # and that pose is the oracle's, up to the sign of a dual quaternion
        oracle = dq_of_matrix(reached)
        np.testing.assert_allclose(result.pose[k] * np.sign(np.dot(result.pose[k], oracle)),
                                   oracle, atol=1e-12)
    one = chain.ik((positions[0], quaternions[0]), seeds=20)
    assert one.status == "unreachable" and one.success is False
    assert one.describe().startswith("unreachable: position error")


def planar_arm(lower2, upper2):
    """Two revolute joints with parallel z axes, links of 0.5 and 0.4 m."""
    return DHChain([DHJoint("shoulder", "revolute", 0.0, 0.0, 0.5, 0.0, -math.pi, math.pi),
                    DHJoint("elbow", "revolute", 0.0, 0.0, 0.4, 0.0, lower2, upper2)])


def planar_target(q1, q2):
    """The planar arm's tool pose, written out: both its IK solutions have
    |q2| equal to this q2 (the position fixes the elbow angle's size)."""
    x = 0.5 * math.cos(q1) + 0.4 * math.cos(q1 + q2)
    y = 0.5 * math.sin(q1) + 0.4 * math.sin(q1 + q2)
    half = (q1 + q2) / 2
    return ([x, y, 0.0], [math.cos(half), 0.0, 0.0, math.sin(half)])


def test_a_target_beyond_the_joint_limits_is_limited_not_converged():
    arm = planar_arm(0.1, 0.5)
    result = arm.ik(planar_target(0.3, 1.0))
    assert result.status == "limited" and not result.success
    assert result.q[1] <= 0.5 and result.position_error > 0.01
    assert "beyond the joint limits" in result.describe()
    free = arm.ik(planar_target(0.3, 1.0), respect_limits=False)
    assert free.status == "converged"
    np.testing.assert_allclose(free.q, [0.3, 1.0], atol=1e-9)
    inside = arm.ik(planar_target(0.3, 0.4))
    assert inside.status == "converged"
    np.testing.assert_allclose(inside.q, [0.3, 0.4], atol=1e-9)
    # out of reach of both links, limits or none
    assert arm.ik(([1.2, 0, 0], [1, 0, 0, 0])).status == "unreachable"


def test_a_whole_turn_brings_a_revolute_joint_within_its_limits():
    # the elbow may only be in [4, 5] rad: the pose of -2 rad is reached at 2 pi - 2
    arm = planar_arm(4.0, 5.0)
    result = arm.ik(planar_target(0.2, -2.0), q0=[0.0, 4.5])
    assert result.status == "converged"
    assert math.isclose(result.q[1], 2 * math.pi - 2.0, abs_tol=1e-9)


def test_bad_targets_and_options_are_refused_by_name():
    chain = planar_arm(-1, 1)
    with pytest.raises(InputError, match="target quaternion: not a unit quaternion"):
        chain.ik(([0.5, 0, 0], [1, 1, 0, 0]))
    with pytest.raises(InputError, match="target: not a unit dual quaternion"):
        chain.ik([1, 0, 0, 0, 1, 0, 0, 0])
    with pytest.raises(InputError, match="target position: contains NaN"):
        chain.ik(([math.nan, 0, 0], [1, 0, 0, 0]))
    with pytest.raises(InputError, match=r"target: expected shape \(\.\.\., 8\)"):
        chain.ik([1, 0, 0])
    with pytest.raises(InputError, match=r"q0: expected shape \(\.\.\., 2\)"):
        chain.ik(([0.5, 0, 0], [1, 0, 0, 0]), q0=[0, 0, 0])
    with pytest.raises(InputError, match="seeds: expected a whole number, at least 1, got 0"):
        chain.ik(([0.5, 0, 0], [1, 0, 0, 0]), seeds=0)
    # a quaternion given to 7 digits (of 0.4 rad about z) is taken, normalised
    position = planar_target(0.1, 0.3)[0]
    assert chain.ik((position, [0.9800666, 0, 0, 0.1986693])).rotation_error < 1e-6


def test_unreachable_rests_on_as_many_seeds_as_the_search_had():
    """Issue 21, point 9: "unreachable" ("not even without limits") came
    from 5 seeds drawn within the limits against the search's 200 (or
    ``seeds``): with LIRL15's limits narrowed to +-0.6 rad, targets of
    joint values within its real limits (so reachable without the narrow
    ones, by construction) came back unreachable."""
    chain = DHChain.from_yaml(os.path.join(CONFIG, "lirl15_dh.yaml"))
    narrow = DHChain([DHJoint(j.name, j.type, j.theta_offset, j.d, j.a, j.alpha, -0.6, 0.6)
                      for j in chain.joints])
    q = np.random.default_rng(0).uniform(chain.lower_limits, chain.upper_limits,
                                         (300, 6))[[39, 84, 96, 139, 186, 258, 297]]
    targets = np.array([dq_of_matrix(chain_matrices(LIRL15_ROWS, row)[-1]) for row in q])
    assert np.all(np.abs(q).max(axis=1) > 0.6)   # each needs a joint beyond +-0.6
    result = narrow.ik(targets, seeds=20)
    assert list(result.status) == ["limited"] * len(q)
    assert np.all(narrow.ik(targets, respect_limits=False, seeds=20).success)


def test_the_pose_reached_is_the_fk_of_q_however_far_the_target():
    """Issue 21, point 3: the pose reached was ``goal delta^*``, which loses
    digits with the goal's distance (3.5e-8 m at 9.9e8 m; at 1e16 m it was
    another pose); it is the FK of the q returned."""
    chain = DHChain.from_yaml(os.path.join(CONFIG, "lirl15_dh.yaml"))
    for distance in (1e3, 5e8, 9.9e8):
        result = chain.ik(((distance, 0, 0), (1, 0, 0, 0)), seeds=2)
        assert result.status == "unreachable"
        reached = chain_matrices(LIRL15_ROWS, result.q)[-1]
        oracle = dq_of_matrix(reached)
        np.testing.assert_allclose(result.pose * np.sign(np.dot(result.pose, oracle)),
                                   oracle, atol=1e-12)
        assert math.isclose(result.position_error,
                            np.linalg.norm(reached[:3, 3] - [distance, 0, 0]), rel_tol=1e-12)


@pytest.mark.parametrize("call, message", [
    (lambda c: c.ik(([0.5, 0, 0], [1, 0, 0, 0]), position_tolerance=math.nan),
     "position_tolerance: expected a positive number, got nan"),
    (lambda c: c.ik(([0.5, 0, 0], [1, 0, 0, 0]), rotation_tolerance=math.inf),
     "rotation_tolerance: expected a positive number, got inf"),
    (lambda c: c.ik(([0.5, 0, 0], [1, 0, 0, 0]), seeds=2.5),
     "seeds: expected a whole number, at least 1, got 2.5"),
    (lambda c: c.ik(([0.5, 0, 0], [1, 0, 0, 0]), max_iterations=True),
     "max_iterations: expected a whole number, at least 1, got True"),
    (lambda c: c.ik((np.zeros((2, 3)), np.tile([1.0, 0, 0, 0], (3, 1)))),
     r"target: \(2,\) position\(s\) and \(3,\) quaternion\(s\) do not pair up"),
    (lambda c: c.ik(([1e10, 0, 0], [1, 0, 0, 0])),
     r"target position: 1e\+10 m from the base, beyond 1e\+09 m"),
    (lambda c: c.ik([1, 0, 0, 0, 0, 1e10, 0, 0]),
     r"target: 2e\+10 m from the base, beyond 1e\+09 m"),
])
def test_bad_options_are_input_errors_by_name(call, message):
    """Issue 21, point 8: a NaN tolerance was taken (and a reachable target
    then called unreachable); these raised TypeError or ValueError."""
    with pytest.raises(InputError, match=message):
        call(planar_arm(-1, 1))
