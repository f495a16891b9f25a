"""Dual quaternion algebra laws, checked against 4x4 matrices written in oracle.py."""

import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

import dq_fk
from oracle import axis_angle_matrix, matrix_of_dq, rot_z, trans

TOL = 1e-12

unit = st.floats(-1.0, 1.0)
angles = st.floats(-2 * math.pi, 2 * math.pi)
lengths = st.floats(-3.0, 3.0)
axes = st.tuples(unit, unit, unit).filter(lambda v: np.linalg.norm(v) > 1e-3)
translations = st.tuples(lengths, lengths, lengths)


@st.composite
def poses(draw):
    """A unit dual quaternion and its matrix, built independently."""
    axis, angle, t = draw(axes), draw(angles), draw(translations)
    dq = dq_fk.dq_from_rotation_translation(
        dq_fk.quat_from_axis_angle(axis, angle), t)
    return dq, trans(*t) @ axis_angle_matrix(axis, angle)


@given(poses())
def test_construction_matches_rodrigues_matrix(pose):
    dq, m = pose
    np.testing.assert_allclose(matrix_of_dq(dq), m, atol=TOL)
    np.testing.assert_allclose(dq_fk.matrix_from_dq(dq), m, atol=TOL)


@given(poses(), poses())
def test_product_is_matrix_product(a, b):
    product = dq_fk.dq_multiply(a[0], b[0])
    np.testing.assert_allclose(matrix_of_dq(product), a[1] @ b[1], atol=TOL)


@given(poses(), poses(), poses())
def test_product_is_associative(a, b, c):
    left = dq_fk.dq_multiply(dq_fk.dq_multiply(a[0], b[0]), c[0])
    right = dq_fk.dq_multiply(a[0], dq_fk.dq_multiply(b[0], c[0]))
    np.testing.assert_allclose(left, right, atol=TOL)


@given(poses())
def test_inverse(pose):
    dq, m = pose
    for inverse in (dq_fk.dq_inverse(dq), dq_fk.dq_quaternion_conjugate(dq)):
        np.testing.assert_allclose(matrix_of_dq(inverse), np.linalg.inv(m),
                                   atol=TOL)
        np.testing.assert_allclose(dq_fk.dq_multiply(dq, inverse),
                                   dq_fk.IDENTITY, atol=TOL)


@given(poses(), poses())
def test_product_of_units_is_unit(a, b):
    norm = dq_fk.dq_norm(dq_fk.dq_multiply(a[0], b[0]))
    np.testing.assert_allclose(norm, [1.0, 0.0], atol=TOL)


@given(poses())
def test_q_and_minus_q_are_one_pose(pose):
    dq, m = pose
    np.testing.assert_allclose(matrix_of_dq(-dq), m, atol=TOL)
    assert dq_fk.dq_equal(dq, -dq)
    np.testing.assert_allclose(dq_fk.transform_points(-dq, [0.3, -1, 2]),
                               dq_fk.transform_points(dq, [0.3, -1, 2]), atol=TOL)


@given(poses(), translations)
def test_transform_points_matches_matrix(pose, point):
    dq, m = pose
    expected = (m @ np.array([*point, 1.0]))[:3]
    np.testing.assert_allclose(dq_fk.transform_points(dq, point), expected,
                               atol=TOL)


@given(poses())
def test_position_and_orientation_eqs_19_20(pose):
    dq, m = pose
    np.testing.assert_allclose(dq_fk.position(dq), m[:3, 3], atol=TOL)
    r = dq_fk.orientation(dq)
    assert abs(np.linalg.norm(r) - 1) < TOL
    np.testing.assert_allclose(matrix_of_dq(np.concatenate([r, np.zeros(4)]))[:3, :3],
                               m[:3, :3], atol=TOL)


@given(poses())
def test_matrix_round_trip(pose):
    dq, m = pose
    assert dq_fk.dq_equal(dq_fk.dq_from_matrix(m), dq, atol=1e-10)


@given(poses())
def test_three_conjugates(pose):
    dq, _ = pose
    r, d = dq[:4], dq[4:]
    star = np.array([1, -1, -1, -1])
    np.testing.assert_array_equal(dq_fk.dq_quaternion_conjugate(dq),
                                  np.concatenate([r * star, d * star]))
    np.testing.assert_array_equal(dq_fk.dq_dual_number_conjugate(dq),
                                  np.concatenate([r, -d]))
    np.testing.assert_array_equal(dq_fk.dq_combined_conjugate(dq),
                                  np.concatenate([r * star, -d * star]))


@given(poses(), st.floats(0.5, 2.0), st.tuples(unit, unit, unit, unit))
def test_normalize_restores_unit_and_orthogonality(pose, scale, noise):
    dq, m = pose
    damaged = dq * scale + 1e-3 * np.array([0, 0, 0, 0, *noise])
    fixed = dq_fk.dq_normalize(damaged)
    np.testing.assert_allclose(dq_fk.dq_norm(fixed), [1.0, 0.0], atol=TOL)
    np.testing.assert_allclose(matrix_of_dq(fixed)[:3, :3], m[:3, :3], atol=TOL)


@given(poses())
def test_exp_inverts_log(pose):
    dq, _ = pose
    assert dq_fk.dq_equal(dq_fk.dq_exp(dq_fk.dq_log(dq)), dq, atol=1e-10)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 1e-6, 1e-4, 3e-4, 0.5, 3.0, math.pi])
def test_log_exp_near_small_and_large_angles(angle):
    dq = dq_fk.dq_from_rotation_translation(
        dq_fk.quat_from_axis_angle([1, 2, -0.5], angle), [0.4, -0.2, 0.9])
    assert dq_fk.dq_equal(dq_fk.dq_exp(dq_fk.dq_log(dq)), dq, atol=1e-12)


def test_sclerp_follows_a_screw():
    # From identity to a screw about z (angle 2, pitch 0.3/2): the halfway
    # pose is half the rotation and half the advance, known without sclerp.
    start = dq_fk.IDENTITY
    end = dq_fk.dq_from_rotation_translation(
        dq_fk.quat_from_axis_angle([0, 0, 1], 2.0), [0, 0, 0.3])
    for tau in (0.0, 0.25, 0.5, 1.0):
        expected = trans(0, 0, 0.3 * tau) @ rot_z(2.0 * tau)
        np.testing.assert_allclose(matrix_of_dq(dq_fk.sclerp(start, end, tau)),
                                   expected, atol=TOL)


@given(poses(), poses())
def test_sclerp_end_points_and_shortest_path(a, b):
    assert dq_fk.dq_equal(dq_fk.sclerp(a[0], b[0], 0.0), a[0], atol=1e-10)
    assert dq_fk.dq_equal(dq_fk.sclerp(a[0], b[0], 1.0), b[0], atol=1e-10)
    np.testing.assert_allclose(dq_fk.sclerp(a[0], -b[0], 0.5),
                               dq_fk.sclerp(a[0], b[0], 0.5), atol=1e-10)


def test_functions_broadcast_over_leading_axes():
    rng = np.random.default_rng(7)
    q = dq_fk.quat_normalize(rng.normal(size=(3, 5, 4)))
    dq = dq_fk.dq_from_rotation_translation(q, rng.normal(size=(3, 5, 3)))
    product = dq_fk.dq_multiply(dq, dq[0])
    assert product.shape == (3, 5, 8)
    for i in range(3):
        for j in range(5):
            np.testing.assert_allclose(product[i, j],
                                       dq_fk.dq_multiply(dq[i, j], dq[0, j]),
                                       atol=1e-15)
