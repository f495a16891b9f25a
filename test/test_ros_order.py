"""Quaternion order at the ROS boundary: a case a swapped order cannot pass."""

import math

import numpy as np

import dq_fk

# 45 degrees about z, written from the definition: w = cos(pi/8), z = sin(pi/8).
W, Z = math.cos(math.pi / 8), math.sin(math.pi / 8)


def test_45_degrees_about_z_in_both_orders():
    wxyz = dq_fk.quat_from_axis_angle([0, 0, 1], math.pi / 4)
    np.testing.assert_allclose(wxyz, [W, 0, 0, Z], atol=1e-15)
    np.testing.assert_allclose(dq_fk.xyzw_from_wxyz(wxyz), [0, 0, Z, W], atol=1e-15)
    np.testing.assert_allclose(dq_fk.wxyz_from_xyzw([0, 0, Z, W]), wxyz, atol=1e-15)


def test_45_degrees_about_z_rotates_x_axis_into_the_first_quadrant():
    dq = dq_fk.dq_from_rotation_translation([W, 0, 0, Z], [0, 0, 0])
    np.testing.assert_allclose(dq_fk.transform_points(dq, [1, 0, 0]),
                               [math.sqrt(0.5), math.sqrt(0.5), 0], atol=1e-15)
    np.testing.assert_allclose(dq_fk.rpy_from_quat([W, 0, 0, Z]),
                               [0, 0, math.pi / 4], atol=1e-15)


def test_rpy_round_trip_and_matrix():
    rpy = np.array([0.3, -0.7, 2.1])
    q = dq_fk.quat_from_rpy(rpy)
    np.testing.assert_allclose(dq_fk.rpy_from_quat(q), rpy, atol=1e-14)
    c, s = np.cos(rpy), np.sin(rpy)
    rx = np.array([[1, 0, 0], [0, c[0], -s[0]], [0, s[0], c[0]]])
    ry = np.array([[c[1], 0, s[1]], [0, 1, 0], [-s[1], 0, c[1]]])
    rz = np.array([[c[2], -s[2], 0], [s[2], c[2], 0], [0, 0, 1]])
    np.testing.assert_allclose(dq_fk.matrix_from_quat(q), rz @ ry @ rx, atol=1e-14)
