"""DH chains against matrix oracles written in oracle.py and against PyKDL."""

import math
import os
import traceback

import numpy as np
import pytest
from hypothesis import example, given, strategies as st

import dq_fk
from dq_fk import DHChain, DHJoint, ModifiedDHChain
from dq_fk.kinematics.kernels.numpy_backend import BATCH_CHUNK
from oracle import (chain_matrices, dh_matrix, matrix_of_dq, matrix_of_pose, mdh_matrix,
                    rot_x, rot_y, rot_z, trans)

CONFIG = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "config")
TOL = 1e-12
SAMPLES = 1000


def rows_of(chain):
    return [(j.type, j.theta_offset, j.d, j.a, j.alpha) for j in chain.joints]


def random_configurations(chain, count, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(chain.lower_limits, chain.upper_limits, (count, chain.dof))


def kdl_frames(chain, q):
    """Frames 1..n from PyKDL's Frame.DH, with joint offsets in the joint.

    Only the tests that call this need PyKDL: they skip without it (and fail
    in CI, see conftest.py); the matrix-oracle tests run regardless.
    """
    PyKDL = pytest.importorskip("PyKDL")
    kdl_chain = PyKDL.Chain()
    for j in chain.joints:
        kdl_chain.addSegment(PyKDL.Segment(
            PyKDL.Joint(PyKDL.Joint.RotZ), PyKDL.Frame.DH(j.a, j.alpha, j.d, 0.0)))
    solver = PyKDL.ChainFkSolverPos_recursive(kdl_chain)
    joints = PyKDL.JntArray(chain.dof)
    for i, (value, joint) in enumerate(zip(q, chain.joints)):
        joints[i] = value + joint.theta_offset
    frames = []
    for segment in range(1, chain.dof + 1):
        frame = PyKDL.Frame()
        assert solver.JntToCart(joints, frame, segment) >= 0
        m = np.eye(4)
        m[:3, :3] = [[frame.M[r, c] for c in range(3)] for r in range(3)]
        m[:3, 3] = [frame.p[k] for k in range(3)]
        frames.append(m)
    return frames


@pytest.mark.parametrize("robot", ["lirl15", "ur5"])
def test_fk_and_fk_all_match_pykdl(robot):
    chain = DHChain.from_yaml(os.path.join(CONFIG, f"{robot}_dh.yaml"))
    configurations = random_configurations(chain, SAMPLES, seed=2024)
    batch_tool = chain.fk(configurations)
    batch_frames = chain.fk_all(configurations)
    worst = 0.0
    for k, q in enumerate(configurations):
        expected = kdl_frames(chain, q)
        single_frames = chain.fk_all(q)
        for i, m in enumerate(expected):
            worst = max(worst, np.abs(matrix_of_dq(batch_frames[k, i]) - m).max(),
                        np.abs(matrix_of_dq(single_frames[i]) - m).max())
        worst = max(worst, np.abs(matrix_of_dq(batch_tool[k]) - expected[-1]).max(),
                    np.abs(matrix_of_dq(chain.fk(q)) - expected[-1]).max())
    assert worst < TOL


def test_ur5_zero_pose_matches_the_published_geometry():
    # With all joints at zero the UR5 stretches along -x: x = a2 + a3,
    # y = -(d4 + d6), z = d1 - d5 (Universal Robots' DH table).
    chain = DHChain.from_yaml(os.path.join(CONFIG, "ur5_dh.yaml"))
    np.testing.assert_allclose(dq_fk.position(chain.fk(np.zeros(6))),
                               [-0.81725, -0.19145, -0.005491], atol=1e-12)


def test_lirl15_zero_pose_by_hand():
    # joint_2's -pi/2 offset stands the upper arm up, with the elbow offset
    # a3 above it; the forearm d4 and the flange d6 point along x.
    chain = DHChain.from_yaml(os.path.join(CONFIG, "lirl15_dh.yaml"))
    np.testing.assert_allclose(dq_fk.position(chain.fk(np.zeros(6))),
                               [0.15 + 0.66 + 0.1, 0, 0.45 + 0.61 + 0.11], atol=1e-12)


@given(st.floats(-7, 7), st.floats(-2, 2), st.floats(-2, 2), st.floats(-7, 7))
def test_each_link_is_the_dh_matrix(theta, d, a, alpha):
    link = dq_fk.dq_multiply(dq_fk.h_z(theta, d), dq_fk.h_x(a, alpha))
    np.testing.assert_allclose(matrix_of_dq(link), dh_matrix(theta, d, a, alpha),
                               atol=TOL)
    np.testing.assert_allclose(matrix_of_dq(dq_fk.h_z(theta, d)),
                               rot_z(theta) @ trans(0, 0, d), atol=TOL)
    np.testing.assert_allclose(matrix_of_dq(dq_fk.h_x(a, alpha)),
                               trans(a, 0, 0) @ rot_x(alpha), atol=TOL)


def test_oracles_agree_with_their_definitions():
    # The two written-out DH matrices equal their factor products.
    t, d, a, al = 0.7, 0.2, -0.3, 1.1
    np.testing.assert_allclose(dh_matrix(t, d, a, al),
                               rot_z(t) @ trans(0, 0, d) @ trans(a, 0, 0) @ rot_x(al),
                               atol=1e-15)
    np.testing.assert_allclose(mdh_matrix(al, a, t, d),
                               rot_x(al) @ trans(a, 0, 0) @ rot_z(t) @ trans(0, 0, d),
                               atol=1e-15)


joint_rows = st.tuples(
    st.sampled_from(["revolute", "prismatic"]), st.floats(-4, 4),
    st.floats(-1, 1), st.floats(-1, 1),
    st.one_of(st.floats(-4, 4), st.sampled_from([0.0, math.pi / 2, -math.pi / 2, math.pi])))


@given(st.lists(joint_rows, min_size=1, max_size=8),
       st.sampled_from([DHChain, ModifiedDHChain]), st.integers(0, 2**31))
# Lengths at the bottom of the float range, which hypothesis found once
# made the kernels' sums hold values scaled by 1e308 (inf, then NaN):
@example([("revolute", 0.0, 1.8227805048890994e-304, 0.0, 0.0),
          ("prismatic", 6.103515625e-05, 0.0, 0.0, 0.0)], DHChain, 0)
@example([("revolute", 0.0, 0.0, 0.0, 0.0), ("revolute", 0.0, 0.0, 0.0, 0.0),
          ("prismatic", 3.0, 0.0, 0.0, 0.0), ("prismatic", 1.0, 0.0, 1.0, 0.0),
          ("revolute", 0.0, 0.0, 2.2250738585072014e-308, 0.0)], DHChain, 0)
def test_random_tables_both_conventions_match_oracle(rows, kind, seed):
    joints = [DHJoint(f"j{i}", t, th, d, a, al) for i, (t, th, d, a, al) in enumerate(rows)]
    chain = kind(joints)
    q = np.random.default_rng(seed).uniform(-3, 3, (4, len(rows)))
    convention = "standard" if kind is DHChain else "modified"
    frames = chain.fk_all(q)
    tool = chain.fk(q)
    # a batch above PER_ROW_MAX runs the array kernel; rows repeat q
    positions, quaternions = chain.pose(np.repeat(q, 10, axis=0))
    for k in range(len(q)):
        expected = chain_matrices(rows, q[k], convention)
        w, x, y, z = quaternions[10 * k]
        np.testing.assert_allclose(matrix_of_pose(positions[10 * k], (x, y, z, w)),
                                   expected[-1], atol=TOL)
        for i, m in enumerate(expected):
            np.testing.assert_allclose(matrix_of_dq(frames[k, i]), m, atol=TOL)
        np.testing.assert_allclose(matrix_of_dq(chain.fk(q[k])), expected[-1], atol=TOL)
        np.testing.assert_allclose(matrix_of_dq(tool[k]), expected[-1], atol=TOL)
        links = chain.links(q[k])
        for i, m in enumerate(expected):
            previous = expected[i - 1] if i else np.eye(4)
            np.testing.assert_allclose(matrix_of_dq(links[i]),
                                       np.linalg.inv(previous) @ m, atol=1e-11)
        position, quaternion = chain.pose(q[k])
        np.testing.assert_allclose(position, expected[-1][:3, 3], atol=TOL)
        np.testing.assert_allclose(
            matrix_of_dq(np.concatenate([quaternion, np.zeros(4)]))[:3, :3],
            expected[-1][:3, :3], atol=TOL)


def test_prismatic_joint_slides_along_z():
    chain = DHChain([DHJoint("lift", "prismatic", 0.3, 0.5, 0.2, 0.4),
                     DHJoint("turn", "revolute", 0.0, 0.0, 0.1, 0.0)])
    q = [0.25, 0.6]
    expected = dh_matrix(0.3, 0.5 + 0.25, 0.2, 0.4) @ dh_matrix(0.6, 0.0, 0.1, 0.0)
    np.testing.assert_allclose(matrix_of_dq(chain.fk(q)), expected, atol=TOL)


def test_base_and_tool_transforms():
    base_m = trans(1.0, -2.0, 0.5) @ rot_y(0.3)
    tool_m = trans(0.0, 0.0, 0.12) @ rot_x(math.pi)
    base = dq_fk.dq_from_rotation_translation(
        dq_fk.quat_from_axis_angle([0, 1, 0], 0.3), [1.0, -2.0, 0.5])
    tool = dq_fk.dq_from_rotation_translation(
        dq_fk.quat_from_axis_angle([1, 0, 0], math.pi), [0, 0, 0.12])
    rows = [("revolute", 0.1, 0.4, 0.2, -math.pi / 2), ("revolute", 0.0, 0.0, 0.5, 0.0)]
    chain = DHChain([DHJoint(f"j{i}", *row) for i, row in enumerate(rows)],
                    base=base, tool=tool)
    q = np.array([0.7, -1.2])
    frames = chain_matrices(rows, q)
    np.testing.assert_allclose(matrix_of_dq(chain.fk(q)), base_m @ frames[-1] @ tool_m,
                               atol=TOL)
    np.testing.assert_allclose(matrix_of_dq(chain.fk_all(q)[0]), base_m @ frames[0],
                               atol=TOL)


def test_batch_equals_loop_of_single_calls_any_leading_shape():
    chain = DHChain.from_yaml(os.path.join(CONFIG, "lirl15_dh.yaml"))
    rng = np.random.default_rng(11)
    q = rng.uniform(-3, 3, (3, 7, 6))
    tool, frames = chain.fk(q), chain.fk_all(q)
    assert tool.shape == (3, 7, 8) and frames.shape == (3, 7, 6, 8)
    for index in np.ndindex(3, 7):
        np.testing.assert_allclose(tool[index], chain.fk(q[index]), atol=1e-14)
        np.testing.assert_allclose(frames[index], chain.fk_all(q[index]), atol=1e-14)


def test_batch_spans_several_chunks_and_a_partial_one():
    chain = DHChain.from_yaml(os.path.join(CONFIG, "ur5_dh.yaml"))
    count = 2 * BATCH_CHUNK + 17
    q = np.random.default_rng(5).uniform(-6, 6, (count, 6))
    tool = chain.fk(q)
    for k in (0, BATCH_CHUNK - 1, BATCH_CHUNK, count - 1):
        np.testing.assert_allclose(tool[k], chain.fk(q[k]), atol=1e-14)
    assert chain.fk(q[:0]).shape == (0, 8)


def test_results_are_unit_dual_quaternions():
    chain = DHChain.from_yaml(os.path.join(CONFIG, "lirl15_dh.yaml"))
    q = np.random.default_rng(3).uniform(-100, 100, (5000, 6))
    np.testing.assert_allclose(dq_fk.dq_norm(chain.fk_all(q)), np.broadcast_to([1.0, 0.0], (5000, 6, 2)),
                               atol=1e-14)


def test_kernel_tracebacks_show_the_generated_source():
    chain = DHChain.from_yaml(os.path.join(CONFIG, "lirl15_dh.yaml"))
    kernel = chain._kernels.kernel("dq", "python")
    with pytest.raises(TypeError) as error:
        kernel(*["not a number"] * chain.dof)
    text = "".join(traceback.format_exception(error.value))
    failing_line = [line for line in text.splitlines() if "<dq_fk kernel" in line]
    assert failing_line, text
    # the line of generated code is printed under its "File ..." line
    shown = text.splitlines()[text.splitlines().index(failing_line[-1]) + 1].strip()
    assert shown and shown in kernel.source, text
