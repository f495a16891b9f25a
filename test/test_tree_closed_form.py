"""Closed-form inverse kinematics of URDF models (issue 19), judged by oracles
that share no code with dq_fk.

Every solution goes back through test/urdf_oracle.py (the URDF's XML read
with ElementTree, evaluated as 4x4 matrices); LIRL15's solution set is
compared with ``DHChain.ik_all`` of its published DH table
(config/lirl15_dh.yaml), a model read from another file by another path.
Tolerances: the closed form's check, 1e-12 m and rad, plus the oracle's
own rounding (1e-13); two solutions are the same when every joint agrees
within 1e-9 rad.
"""

import math
import os
import re

import numpy as np
import pytest

import dq_fk
from dq_fk import KinematicTree
from dq_fk.description.urdf_from_dh import urdf_from_dh
from dq_fk.kinematics.closed_form_arms import NoClosedForm
from dq_fk import DHChain, DHJoint
from oracle import chain_matrices, dq_of_matrix, rot_z
from urdf_oracle import MatrixURDF

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LIRL15 = os.path.join(ROOT, "urdf", "lirl15.urdf")
UR5 = os.path.join(ROOT, "test", "urdf", "ur5_layout.urdf")
BRANCHY = os.path.join(ROOT, "test", "urdf", "branchy.urdf")
CHECK = 1e-12 + 1e-13     # m and rad
SAME = 1e-9               # rad
# UR5's published standard DH table (type, theta_offset, d, a, alpha), written here
UR5_ROWS = [("revolute", 0.0, 0.089159, 0.0, math.pi / 2), ("revolute", 0.0, 0.0, -0.425, 0.0),
            ("revolute", 0.0, 0.0, -0.39225, 0.0),
            ("revolute", 0.0, 0.10915, 0.0, math.pi / 2),
            ("revolute", 0.0, 0.09465, 0.0, -math.pi / 2),
            ("revolute", 0.0, 0.0823, 0.0, 0.0)]


def text_of(path):
    with open(path) as f:
        return f.read()


class Model:
    """A URDF as dq_fk reads it and as the oracle reads it."""

    def __init__(self, text, link):
        self.tree = KinematicTree.from_urdf_string(text, source="test URDF")
        self.oracle, self.link = MatrixURDF(text), link

    def pose(self, q):
        return self.oracle.link_poses(dict(zip(self.tree.joint_names, q)))[self.link]

    def targets(self, count, seed):
        """``(q, 4x4 pose)`` of seeded random configurations within the
        limits (+-pi for a continuous joint)."""
        generator = np.random.default_rng(seed)
        lower = np.maximum(self.tree.lower_limits, -math.pi)
        upper = np.minimum(self.tree.upper_limits, math.pi)
        for _ in range(count):
            q = generator.uniform(lower, upper)
            yield q, self.pose(q)


def errors(m, target):
    """Position (m) and rotation (rad) from pose ``m`` to ``target`` (4x4)."""
    relative = m[:3, :3].T @ target[:3, :3]
    skew = 0.5 * (relative - relative.T)
    angle = math.atan2(np.linalg.norm([skew[2, 1], skew[0, 2], skew[1, 0]]),
                       0.5 * (np.trace(relative) - 1.0))
    return np.linalg.norm(m[:3, 3] - target[:3, 3]), abs(angle)


def assert_solves(model, q, target):
    position, rotation = errors(model.pose(q), target)
    assert position <= CHECK and rotation <= CHECK, (q, position, rotation)


def same_rows(a, b):
    """Do two sets of joint vectors hold the same rows (within SAME)?"""
    if len(a) != len(b):
        return False
    used = set()
    for row in a:
        match = [k for k in range(len(b)) if k not in used and
                 np.max(np.abs(b[k] - row)) <= SAME]
        if not match:
            return False
        used.add(match[0])
    return True


@pytest.fixture(scope="module")
def lirl15():
    return Model(text_of(LIRL15), "tool0")


@pytest.fixture(scope="module")
def ur5():
    return Model(text_of(UR5), "ee_link")


def test_lirl15_urdf_is_recognised_and_matches_its_dh_table(lirl15):
    chain = lirl15.tree.closed_form_chain()
    assert chain.closed_form.kind == "spherical"
    assert chain.joint_names == lirl15.tree.joint_names
    np.testing.assert_array_equal(chain.lower_limits, lirl15.tree.lower_limits)
    table = dq_fk.DHChain.from_yaml(os.path.join(ROOT, "config", "lirl15_dh.yaml"))
    total = 0
    for q, target in lirl15.targets(25, seed=3):
        solutions = lirl15.tree.ik_all(dq_of_matrix(target))
        for solution in solutions:
            assert_solves(lirl15, solution.q, target)
            assert solution.position_error <= 1e-12 and solution.rotation_error <= 1e-12
        assert any(np.max(np.abs(s.q - q)) <= SAME for s in solutions)
        expected = table.ik_all(dq_of_matrix(target))
        assert same_rows(solutions.q, expected.q)
        labels = lambda found: sorted((str(s.configuration), tuple(np.round(s.q, 6)))  # noqa: E731
                                      for s in found)
        assert labels(solutions) == labels(expected)
        total += len(solutions)
    assert total >= 25 * 4


def test_ur_layout_urdf_is_recognised_and_matches_the_published_table(ur5):
    """UR-like, though its origins are not DH-shaped (offsets along y,
    quarter turns about y, a tool turned about z): every solution checked
    by the oracle, the set that of UR5's published DH table (base turned
    half a turn about z, the tool found here at q = 0 and checked at random
    q), the continuous wrist joint given once, in (-pi, pi]."""
    assert ur5.tree.closed_form_chain().closed_form.kind == "ur"
    base = rot_z(math.pi)
    tool = np.linalg.inv(base @ chain_matrices(UR5_ROWS, np.zeros(6))[-1]) @ \
        ur5.pose(np.zeros(6))
    for q, target in ur5.targets(5, seed=7):
        off = base @ chain_matrices(UR5_ROWS, q)[-1] @ tool - target
        assert np.max(np.abs(off)) <= 1e-13
    joints = [DHJoint(name, kind, theta, d, a, alpha, low, high)
              for name, (kind, theta, d, a, alpha), low, high in zip(
                  ur5.tree.joint_names, UR5_ROWS, ur5.tree.lower_limits,
                  ur5.tree.upper_limits)]
    table = DHChain(joints, base=dq_of_matrix(base), tool=dq_of_matrix(tool))
    counts = set()
    for q, target in ur5.targets(20, seed=5):
        goal = dq_of_matrix(target)
        every = ur5.tree.ik_all(goal, respect_limits=False)
        assert same_rows(every.q, table.ik_all(goal, respect_limits=False).q)
        counts.add(len(every))
        within = ur5.tree.ik_all(goal)
        assert same_rows(within.q, table.ik_all(goal).q)
        for solution in within:
            assert_solves(ur5, solution.q, target)
            assert np.all(solution.q >= ur5.tree.lower_limits) and \
                np.all(solution.q <= ur5.tree.upper_limits)
            assert -math.pi < solution.q[5] <= math.pi
        assert any(np.max(np.abs(s.q - q)) <= SAME for s in within)
    assert 8 in counts


def test_ur_description_s_rounded_quarter_turns_about_y_are_recognised():
    """ur_description's generated ur5_robot.urdf writes pi/2 as
    1.570796325: about y, where joints 2 to 4 turn, it tilts no axis that
    the recognition compares, so the arm is still UR-like; every solution
    is checked against the file's own (rounded) geometry."""
    model = Model(text_of(UR5).replace("1.5707963267948966", "1.570796325"), "ee_link")
    assert model.tree.closed_form_chain().closed_form.kind == "ur"
    for q, target in model.targets(10, seed=31):
        solutions = model.tree.ik_all(dq_of_matrix(target))
        for solution in solutions:
            assert_solves(model, solution.q, target)
        assert any(np.max(np.abs(s.q - q)) <= SAME for s in solutions)


@pytest.mark.parametrize("configuration", [
    {"shoulder": "back", "elbow": "down", "wrist": "flip"},
    {"elbow": "down"}, {"wrist": "flip"}, {"shoulder": "front", "elbow": "up"}])
def test_ik_configuration_picks_it(lirl15, ur5, configuration):
    for model in (lirl15, ur5):
        for q, target in model.targets(6, seed=11):
            solutions = model.tree.ik_all(dq_of_matrix(target))
            fitting = [s for s in solutions if all(
                getattr(s.configuration, k) == v for k, v in configuration.items())]
            result = model.tree.ik(dq_of_matrix(target), q0=q, configuration=configuration)
            if not fitting:
                assert result.status in ("limited", "unreachable")
                continue
            assert result.status == "converged"
            assert_solves(model, result.q, target)
            # (ties within SAME go to the largest sum of joint values: the
            # wrist flipped with q6 half a turn from q0's is as near either way)
            least = min(np.linalg.norm(s.q - q) for s in fitting)
            nearest = max((s for s in fitting if np.linalg.norm(s.q - q) <= least + SAME),
                          key=lambda s: s.q.sum())
            np.testing.assert_allclose(result.q, nearest.q, atol=SAME)


def test_ik_without_seeds_is_the_solution_nearest_q0(ur5):
    for q, target in ur5.targets(8, seed=13):
        solutions = ur5.tree.ik_all(dq_of_matrix(target))
        start = q + 0.05
        result = ur5.tree.ik(dq_of_matrix(target), q0=start)
        assert result.status == "converged" and result.seeds == 1
        nearest = min(solutions, key=lambda s: np.linalg.norm(s.q - start))
        np.testing.assert_allclose(result.q, nearest.q, atol=SAME)
        assert_solves(ur5, result.q, target)


def test_a_batch_of_targets(lirl15):
    cases = list(lirl15.targets(5, seed=17))
    targets = np.array([dq_of_matrix(m) for _, m in cases])
    batch = lirl15.tree.ik_all(targets)
    for i, (q, target) in enumerate(cases):
        one = batch.for_target(i)
        assert same_rows(one.q, lirl15.tree.ik_all(targets[i]).q)
        for solution in one:
            assert_solves(lirl15, solution.q, target)
    result = lirl15.tree.ik(targets, q0=[q for q, _ in cases])
    assert result.q.shape == (5, 6) and np.all(result.status == "converged")
    np.testing.assert_allclose(result.q, [q for q, _ in cases], atol=SAME)


def with_branch(text):
    """LIRL15 with a joint off the arm, listed first: a camera that pans on
    the base."""
    extra = """
  <link name="camera"/>
  <joint name="camera_pan" type="revolute">
    <parent link="base_link"/><child link="camera"/>
    <origin xyz="0.2 0 1.0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.0" upper="0.6" effort="1" velocity="1"/>
  </joint>"""
    return re.sub(r"(<robot[^>]*>)", lambda m: m.group(1) + extra, text, count=1)


def test_joints_off_the_chain_keep_q0_or_the_middle_of_their_limits(lirl15):
    model = Model(with_branch(text_of(LIRL15)), "tool0")
    assert model.tree.joint_names[0] == "camera_pan"
    with pytest.raises(dq_fk.InputError, match="2 leaf links"):
        model.tree.closed_form_chain()
    for q, target in lirl15.targets(4, seed=19):
        goal = dq_of_matrix(target)
        plain = model.tree.ik_all(goal, link="tool0")
        assert np.all(plain.q[:, 0] == -0.2)          # the middle of (-1, 0.6)
        assert same_rows(plain.q[:, 1:], lirl15.tree.ik_all(goal).q)
        q0 = np.concatenate([[0.5], q])
        given = model.tree.ik_all(goal, q0=q0, link="tool0")
        assert np.all(given.q[:, 0] == 0.5)
        assert [s.configuration for s in given] == [s.configuration for s in plain]
        result = model.tree.ik(goal, q0=q0, link="tool0")
        np.testing.assert_allclose(result.q, q0, atol=SAME)
        numerical = model.tree.ik(goal, q0=q0 + 0.01, link="tool0", seeds=5)
        assert numerical.q[0] == 0.51 and numerical.iterations > 0


def test_a_joint_off_the_chain_takes_q0_clipped_into_its_limits(lirl15):
    """camera_pan's limits (-1, 0.6), by hand: a q0 past either end gives that
    end, row by row for a batch; the arm's joints are solved as without it."""
    model = Model(with_branch(text_of(LIRL15)), "tool0")
    (q_a, target_a), (q_b, target_b) = lirl15.targets(2, seed=23)
    goals = np.array([dq_of_matrix(target_a), dq_of_matrix(target_b)])
    q0 = np.array([np.concatenate([[0.9], q_a]), np.concatenate([[-1.5], q_b])])
    for goal, row, end in zip(goals, q0, (0.6, -1.0)):
        assert np.all(model.tree.ik_all(goal, q0=row, link="tool0").q[:, 0] == end)
        result = model.tree.ik(goal, q0=row, link="tool0")
        assert result.q[0] == end
        np.testing.assert_allclose(result.q[1:], row[1:], atol=SAME)
    assert model.tree.ik(goals, q0=q0, link="tool0").q[:, 0].tolist() == [0.6, -1.0]


def replaced(text, joint, old, new):
    """``text`` with ``old`` replaced by ``new`` inside joint ``joint``'s element."""
    start = text.index(f'<joint name="{joint}"')
    end = text.index("</joint>", start)
    assert old in text[start:end]
    return text[:start] + text[start:end].replace(old, new) + text[end:]


@pytest.mark.parametrize("make, link, why", [
    (lambda: text_of(BRANCHY), "left_tool",
     r"4 movable joints from the root \(lift_joint \(prismatic\), torso_joint "
     r"\(continuous\), left_shoulder"),
    (lambda: urdf_from_dh(dq_fk.ModifiedDHChain.from_yaml(
        os.path.join(ROOT, "test", "config", "panda_mdh.yaml")), "panda"), None,
     "7 movable joints from the root"),
    (lambda: replaced(text_of(LIRL15), "joint_6", '<axis xyz="0 0 1" />',
                      '<axis xyz="0 0 1" /><mimic joint="joint_4" multiplier="-1"/>'),
     None, "joint 'joint_6' mimics 'joint_4'"),
    (lambda: replaced(text_of(LIRL15), "joint_5", '<axis xyz="0 0 1" />',
                      '<axis xyz="0 0.6 0.8" />'),
     None, "the axes of joints 4, 5 and 6 are not at right angles"),
    (lambda: replaced(text_of(UR5), "elbow_joint", 'xyz="0 1 0"', 'xyz="0 1 0.3"'),
     None, "the axes of joints 2 and 3 are not parallel"),
    # a quarter turn written to 9 decimals about x tilts axis 2 by 2e-9 rad:
    # beyond the recognition's 1e-12
    (lambda: replaced(text_of(LIRL15), "joint_1_hx", "-1.5707963267948966", "-1.570796325"),
     None, "the axes of joints 1 and 2 are not perpendicular"),
])
def test_other_models_have_no_closed_form_and_say_why(make, link, why):
    tree = KinematicTree.from_urdf_string(make(), source="test URDF")
    with pytest.raises(NoClosedForm, match=why):
        tree.closed_form_chain(link)
    with pytest.raises(NoClosedForm, match=why):
        tree.ik_all(np.array([1.0, 0, 0, 0, 0, 0, 0, 0]), link=link)
    with pytest.raises(NoClosedForm, match=why):
        tree.ik(tree.fk(np.zeros(len(tree.joint_names)), links=[tree.end_link(link)])[0],
                link=link, configuration={"elbow": "up"})


def test_without_a_closed_form_ik_is_the_numerical_search():
    """Today's answer, unchanged: the search, from q0."""
    tree = KinematicTree.from_file(BRANCHY)
    q = np.array([0.1, 0.2, 0.3, -0.4, 0.2, 0.01, 0.02, 0.3])[:len(tree.joint_names)]
    target = tree.fk(q, links=["left_tool"])[0]
    result = tree.ik(target, q0=q + 0.05, link="left_tool")
    reference = dq_fk.kinematics.inverse_kinematics.solve(
        tree.ik_problem("left_tool"), target, q + 0.05)
    np.testing.assert_array_equal(result.q, reference.q)
    assert result.status == "converged" and result.iterations > 0


def test_a_table_that_does_not_reproduce_the_tree_is_refused(monkeypatch):
    """The FK check is live: rows read 1e-11 m off (as rounding in a far
    intersection of axes can make them) are refused, not solved."""
    from dq_fk.kinematics import tree_dh
    read = tree_dh._dh_row
    monkeypatch.setattr(tree_dh, "_dh_row", lambda before, after: tuple(
        v + (1e-11 if k == 2 else 0.0) for k, v in enumerate(read(before, after))))
    tree = KinematicTree.from_file(UR5)
    with pytest.raises(NoClosedForm, match="does not reproduce the tree's poses"):
        tree.closed_form_chain()


def test_a_joint_without_limits_takes_the_turn_nearest_q0(ur5):
    """UR5's wrist_3_joint is continuous: one solution value in (-pi, pi],
    and ik gives the turn of it nearest q0 (a drag past pi goes on)."""
    generator = np.random.default_rng(29)
    for _ in range(5):
        q = generator.uniform(-3, 3, 6)
        q[5] += 2 * math.pi * generator.integers(-3, 4)
        target = ur5.pose(q)
        result = ur5.tree.ik(dq_of_matrix(target), q0=q + 0.01)
        np.testing.assert_allclose(result.q, q, atol=SAME)
        assert_solves(ur5, result.q, target)
        assert all(-math.pi < s.q[5] <= math.pi
                   for s in ur5.tree.ik_all(dq_of_matrix(target)))
    # asked for turns, the turns asked
    asked = ur5.tree.ik(dq_of_matrix(target), q0=q + 0.01,
                        configuration={"turns": [0, 0, 0, 0, 0, 0]})
    assert -math.pi < asked.q[5] <= math.pi or asked.status != "converged"


def test_q0_is_the_callers_and_stays_as_it_was(ur5):
    """The tree's chain's columns are a view of ``q0`` (a slice): the
    continuous joint's turn taken off for the search is taken off a copy,
    and every answer is an array of its own."""
    generator = np.random.default_rng(31)
    q = generator.uniform(-3, 3, 6)
    q[5] += 4 * math.pi
    target = dq_of_matrix(ur5.pose(q))
    q0 = q + 0.01
    before = q0.copy()
    first, second = ur5.tree.ik(target, q0=q0), ur5.tree.ik(target, q0=q0)
    np.testing.assert_array_equal(q0, before)
    np.testing.assert_allclose(first.q, q, atol=SAME)
    assert not np.shares_memory(first.q, second.q) and not np.shares_memory(first.q, q0)
    solutions = ur5.tree.ik_all(target, q0=q0)
    np.testing.assert_array_equal(q0, before)
    assert not np.shares_memory(solutions.q, q0)
