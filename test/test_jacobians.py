"""Jacobians against oracles that share no code with dq_fk.

* central finite differences of test/oracle.py's 4x4 matrices (DH chains,
  standard and modified, revolute and prismatic, with a base and a tool)
  and of test/urdf_oracle.py's (a URDF tree with a prismatic lift, a
  continuous joint, skew axes and mimic joints);
* PyKDL's ChainJntToJacSolver on LIRL15 and UR5, at 1e-10;
* J qdot against the twist from two evaluations of the matrix oracle;
* the pose Jacobian through the oracle's own matrix of a dual quaternion.

Every case runs on both backends, one configuration and a batch.
"""

import math
import os

import numpy as np
import pytest

import dq_fk
from dq_fk import DHChain, DHJoint, InputError, KinematicTree, ModifiedDHChain
from dq_fk.algebra import backend as backends
from oracle import LIRL15_ROWS, chain_matrices, dq_of_matrix, dq_product, matrix_of_dq
from urdf_oracle import MatrixURDF

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CONFIG = os.path.join(ROOT, "config")
BRANCHY = os.path.join(HERE, "urdf", "branchy.urdf")
LIRL15_URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
BACKENDS = ["numpy", "numba"]
STEP = 1e-5            # central differences: truncation and rounding ~1e-11
FD_TOL = 1e-8
KDL_TOL = 1e-10
MIXED_ROWS = [("revolute", 0.3, 0.2, 0.1, -math.pi / 2),
              ("prismatic", -0.4, 0.05, 0.3, math.pi / 3),
              ("revolute", 0.0, 0.0, 0.25, 0.0),
              ("revolute", 1.1, -0.1, 0.0, math.pi / 2)]
BASE = dq_fk.dq_from_rotation_translation(
    dq_fk.quat_from_axis_angle([0, 0, 1], 0.7), [0.1, -0.2, 0.3])
TOOL = dq_fk.dq_from_rotation_translation(
    dq_fk.quat_from_axis_angle([1, 1, 0], -0.4), [0.0, 0.05, 0.12])


def use(backend):
    if backend == "numba" and not backends.numba_available():
        pytest.skip("numba is not installed (apt-get install python3-numba)")
    return backend


def chain_of(rows, kind, base=None, tool=None):
    joints = [DHJoint(f"j{i}", t, th, d, a, al, lower=-2.5, upper=2.5)
              for i, (t, th, d, a, al) in enumerate(rows)]
    return kind(joints, base=base, tool=tool)


def dh_oracle(rows, convention, base=None, tool=None):
    left = np.eye(4) if base is None else matrix_of_dq(base)
    right = np.eye(4) if tool is None else matrix_of_dq(tool)
    return lambda q: left @ chain_matrices(rows, q, convention)[-1] @ right


CHAINS = {
    "lirl15": (lambda: chain_of(LIRL15_ROWS, DHChain), dh_oracle(LIRL15_ROWS, "standard")),
    "standard_prismatic": (lambda: chain_of(MIXED_ROWS, DHChain),
                           dh_oracle(MIXED_ROWS, "standard")),
    "modified_prismatic": (lambda: chain_of(MIXED_ROWS, ModifiedDHChain),
                           dh_oracle(MIXED_ROWS, "modified")),
    "lirl15_base_tool": (lambda: chain_of(LIRL15_ROWS, DHChain, BASE, TOOL),
                         dh_oracle(LIRL15_ROWS, "standard", BASE, TOOL)),
    "modified_base_tool": (lambda: chain_of(MIXED_ROWS, ModifiedDHChain, BASE, TOOL),
                           dh_oracle(MIXED_ROWS, "modified", BASE, TOOL)),
}


def tree_oracle(path, link):
    with open(path, encoding="utf-8") as stream:
        oracle = MatrixURDF(stream.read())
    tree = KinematicTree.from_file(path)
    return tree, lambda q: oracle.link_poses(dict(zip(tree.joint_names, q)))[link]


TREES = {   # (file, link): the left arm with the lift and the torso; a mimic of a mimic
    "branchy_left_tool": (BRANCHY, "left_tool"),
    "branchy_finger_c": (BRANCHY, "finger_c"),
    "branchy_camera": (BRANCHY, "camera"),
    "lirl15_tool0": (LIRL15_URDF, "tool0"),
}


def skew_vector(m):
    return np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]]) / 2


def finite_difference_jacobian(matrix, q, direction=None):
    """(v, w) columns by central differences of ``matrix(q)``: v the tool
    point's velocity, w from dR R^T, in the base frame. With ``direction``,
    the one column of that joint velocity."""
    directions = np.eye(len(q)) if direction is None else [direction]
    columns = []
    for u in directions:
        ahead, behind = matrix(q + STEP * u), matrix(q - STEP * u)
        derivative = (ahead - behind) / (2 * STEP)
        rotation = matrix(q)[:3, :3]
        columns.append(np.concatenate([derivative[:3, 3],
                                       skew_vector(derivative[:3, :3] @ rotation.T)]))
    return np.column_stack(columns)


def configurations(count, dof, seed, low=-2.5, high=2.5):
    return np.random.default_rng(seed).uniform(low, high, (count, dof))


def in_tool_frame(jacobian, rotation):
    return np.vstack([rotation.T @ jacobian[:3], rotation.T @ jacobian[3:]])


def check_against(matrix, jacobian_of, pose_jacobian_of, fk_of, q):
    """The Jacobians of one configuration against the oracle ``matrix``."""
    expected = finite_difference_jacobian(matrix, q)
    rotation = matrix(q)[:3, :3]
    np.testing.assert_allclose(jacobian_of(q, "base"), expected, rtol=0, atol=FD_TOL)
    np.testing.assert_allclose(jacobian_of(q, "tool"), in_tool_frame(expected, rotation),
                               rtol=0, atol=FD_TOL)
    # The pose Jacobian through the oracle's matrix of a dual quaternion: that
    # matrix is quadratic in the components, so its central difference with a
    # step of one column is the exact derivative along the column.
    x = fk_of(q)
    np.testing.assert_allclose(matrix_of_dq(x), matrix(q), rtol=0, atol=1e-12)
    pose_jacobian = pose_jacobian_of(q)
    assert pose_jacobian.shape == (8, len(q))
    for i in range(len(q)):
        column = pose_jacobian[:, i]
        moved = (matrix_of_dq(x + column) - matrix_of_dq(x - column)) / 2
        by_oracle = (matrix(q + STEP * np.eye(len(q))[i]) -
                     matrix(q - STEP * np.eye(len(q))[i])) / (2 * STEP)
        np.testing.assert_allclose(moved, by_oracle, rtol=0, atol=FD_TOL)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("model", sorted(CHAINS))
def test_chain_jacobians_match_finite_differences_of_the_matrix_oracle(model, backend):
    backend = use(backend)
    make, matrix = CHAINS[model]
    chain = make()
    q = configurations(60, chain.dof, seed=21)
    batch = chain.jacobian(q, backend=backend)
    batch_tool = chain.jacobian(q, frame="tool", backend=backend)
    batch_pose = chain.pose_jacobian(q, backend=backend)
    assert batch.shape == (60, 6, chain.dof) and batch_pose.shape == (60, 8, chain.dof)
    for k in range(len(q)):
        check_against(matrix, lambda v, f: chain.jacobian(v, frame=f, backend=backend),
                      lambda v: chain.pose_jacobian(v, backend=backend),
                      lambda v: chain.fk(v, backend=backend), q[k])
        np.testing.assert_allclose(batch[k], chain.jacobian(q[k], backend=backend),
                                   rtol=0, atol=1e-13)
        np.testing.assert_allclose(batch_tool[k], chain.jacobian(list(q[k]), "tool",
                                                                 backend=backend),
                                   rtol=0, atol=1e-13)
        np.testing.assert_allclose(batch_pose[k], chain.pose_jacobian(
            q[k], backend=backend), rtol=0, atol=1e-13)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("case", sorted(TREES))
def test_tree_jacobians_match_finite_differences_of_the_urdf_oracle(case, backend):
    backend = use(backend)
    path, link = TREES[case]
    tree, matrix = tree_oracle(path, link)
    n = len(tree.joint_names)
    q = configurations(40, n, seed=4, low=-1.0, high=1.0)
    index = tree.link_index(link)
    batch = tree.jacobian(q, link=link, backend=backend)
    assert batch.shape == (40, 6, n)
    for k in range(len(q)):
        check_against(matrix,
                      lambda v, f: tree.jacobian(v, link=link, frame=f, backend=backend),
                      lambda v: tree.pose_jacobian(v, link=link, backend=backend),
                      lambda v: tree.fk(v, backend=backend)[index], q[k])
        np.testing.assert_allclose(batch[k], tree.jacobian(q[k], link, backend=backend),
                                   rtol=0, atol=1e-13)


def test_a_tree_link_moves_only_with_the_joints_on_its_way_from_the_root():
    tree = KinematicTree.from_file(BRANCHY)
    q = configurations(1, len(tree.joint_names), seed=9, low=-1, high=1)[0]
    columns = dict(zip(tree.joint_names, tree.jacobian(q, link="left_tool").T))
    for name in ("right_shoulder", "finger_a_joint"):
        assert not np.any(columns[name]), name
    for name in ("lift_joint", "torso_joint", "left_shoulder", "left_elbow"):
        assert np.abs(columns[name]).max() > 1e-3, name
    # finger_c mimics finger_b (x5), which mimics finger_a (x-1): its column
    # is finger_a's, and the tree's only leaf is not unique
    finger = dict(zip(tree.joint_names, tree.jacobian(q, link="finger_c").T))
    assert np.abs(finger["finger_a_joint"]).max() > 1e-3
    with pytest.raises(InputError, match="leaf links"):
        tree.jacobian(q)
    with pytest.raises(InputError, match="no link 'hand'"):
        tree.jacobian(q, link="hand")


def kdl_jacobian(chain, q):
    """PyKDL's ChainJntToJacSolver at q (the tool point, base frame, v then w)."""
    PyKDL = pytest.importorskip("PyKDL")
    kdl_chain = PyKDL.Chain()
    for j in chain.joints:
        kdl_chain.addSegment(PyKDL.Segment(
            PyKDL.Joint(PyKDL.Joint.RotZ), PyKDL.Frame.DH(j.a, j.alpha, j.d, 0.0)))
    joints = PyKDL.JntArray(chain.dof)
    for i, (value, joint) in enumerate(zip(q, chain.joints)):
        joints[i] = value + joint.theta_offset
    jacobian = PyKDL.Jacobian(chain.dof)
    assert PyKDL.ChainJntToJacSolver(kdl_chain).JntToJac(joints, jacobian) >= 0
    return np.array([[jacobian[r, c] for c in range(chain.dof)] for r in range(6)])


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("robot", ["lirl15", "ur5"])
def test_jacobian_matches_pykdl(robot, backend):
    backend = use(backend)
    chain = DHChain.from_yaml(os.path.join(CONFIG, f"{robot}_dh.yaml"))
    q = np.random.default_rng(2024).uniform(chain.lower_limits, chain.upper_limits,
                                            (300, chain.dof))
    batch = chain.jacobian(q, backend=backend)
    for k in range(len(q)):
        expected = kdl_jacobian(chain, q[k])
        np.testing.assert_allclose(batch[k], expected, rtol=0, atol=KDL_TOL)
        np.testing.assert_allclose(chain.jacobian(q[k], backend=backend), expected,
                                   rtol=0, atol=KDL_TOL)
        # Yoshikawa's measure of KDL's own Jacobian
        assert math.isclose(chain.manipulability(q[k], backend=backend),
                            math.sqrt(abs(np.linalg.det(expected @ expected.T))),
                            rel_tol=1e-6, abs_tol=1e-12)


@pytest.mark.parametrize("model", sorted(CHAINS))
def test_jacobian_times_joint_velocity_is_the_twist_of_two_fk_evaluations(model):
    make, matrix = CHAINS[model]
    chain = make()
    rng = np.random.default_rng(77)
    for _ in range(50):
        q = rng.uniform(-2.5, 2.5, chain.dof)
        qdot = rng.normal(size=chain.dof)
        twist = finite_difference_jacobian(matrix, q, qdot)[:, 0]
        np.testing.assert_allclose(chain.jacobian(q) @ qdot, twist, rtol=0,
                                   atol=FD_TOL * np.abs(qdot).sum())
        # the pose Jacobian's product is 0.5 xi x, xi = (w, v - w x t)
        v, w = twist[:3], twist[3:]
        x = dq_of_matrix(matrix(q))
        x *= np.sign(np.dot(x, chain.fk(q)))   # (fk's sign of the pose, +-x alike)
        t = matrix(q)[:3, 3]
        xi = np.concatenate([[0.0], w, [0.0], v - np.cross(w, t)])
        expected = 0.5 * dq_product(xi, x)
        np.testing.assert_allclose(chain.pose_jacobian(q) @ qdot, expected, rtol=0,
                                   atol=FD_TOL * np.abs(qdot).sum())


def test_manipulability_and_smallest_singular_value_vanish_at_a_singularity():
    chain = DHChain.from_yaml(os.path.join(CONFIG, "lirl15_dh.yaml"))
    wrist_straight = [0.3, 0.4, -0.6, 0.8, 0.0, -0.2]   # joint_5 at 0: axes 4 and 6 line up
    assert chain.smallest_singular_value(wrist_straight) < 1e-12
    assert chain.manipulability(wrist_straight) < 1e-12
    ready = chain.named_configurations["ready"]
    assert chain.smallest_singular_value(ready) > 1e-2
    assert chain.manipulability(ready) > 1e-3
    q = configurations(7, 6, seed=3).reshape(7, 6)
    assert chain.manipulability(q).shape == (7,)
    singular_values = np.linalg.svd(kdl_jacobian(chain, q[2]), compute_uv=False)
    assert math.isclose(chain.smallest_singular_value(q)[2], singular_values[-1],
                        rel_tol=1e-8)


def test_bad_arguments_name_what_is_wrong():
    chain = chain_of(LIRL15_ROWS, DHChain)
    with pytest.raises(InputError, match="frame: 'world' is not one of base, tool"):
        chain.jacobian(np.zeros(6), frame="world")
    with pytest.raises(InputError, match="joint 'j2' is NaN"):
        chain.jacobian([0, 0, math.nan, 0, 0, 0])
    with pytest.raises(InputError, match="expected 6 joint values"):
        chain.pose_jacobian([0, 0])
    assert chain.jacobian(np.zeros((2, 3, 6))).shape == (2, 3, 6, 6)
