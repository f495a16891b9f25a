"""Roll-pitch-yaw stays exact near pitch +-90 degrees (and in the URDF generator).

An ``arcsin`` of the matrix entry ``-sin(pitch)`` loses half the digits
there: at pitch pi/2 - 1e-7 it was off by 1.1e-9 rad, and the generated
URDF's rpy with it. Checked against matrices written out in test/oracle.py:
the quaternions here are built in this file from their definition, and the
angles that come back must give back the same matrix.
"""

import math

import numpy as np
import pytest

import dq_fk
from dq_fk.description.urdf_from_dh import urdf_from_dh
from oracle import matrix_of_pose, rot_x, rot_y, rot_z
from urdf_oracle import MatrixURDF

# Near the lock the angles are found from entries of size 1e-7, each with
# rounding 1e-16; what must hold is the matrix, to a few eps.
MATRIX_TOLERANCE = 4e-15
PITCH_TOLERANCE = 1e-15     # rad, a few ulp of pi/2: the arcsin's 1.1e-9 fails it
NEAR_LOCK = [math.pi / 2 - 1e-7, math.pi / 2, -math.pi / 2 + 1e-7, -math.pi / 2,
             math.pi / 2 - 1e-12, math.pi / 2 - 1e-4]


def quaternion_of_rpy(roll, pitch, yaw):
    """(w, x, y, z) of Rz(yaw) Ry(pitch) Rx(roll), from the half angles."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([cy * cp * cr + sy * sp * sr, cy * cp * sr - sy * sp * cr,
                     cy * sp * cr + sy * cp * sr, sy * cp * cr - cy * sp * sr])


def matrix_of_wxyz(q):
    w, x, y, z = q
    return matrix_of_pose((0, 0, 0), (x, y, z, w))


def matrix_of_rpy(rpy):
    return rot_z(rpy[2]) @ rot_y(rpy[1]) @ rot_x(rpy[0])


@pytest.mark.parametrize("pitch", NEAR_LOCK)
def test_rpy_gives_back_the_matrix_near_pitch_90_degrees(pitch):
    rng = np.random.default_rng(int(abs(pitch) * 1e6))
    for roll, yaw in rng.uniform(-math.pi, math.pi, (50, 2)):
        q = quaternion_of_rpy(roll, pitch, yaw)
        rpy = dq_fk.rpy_from_quat(q)
        error = np.abs(matrix_of_rpy(rpy) - matrix_of_wxyz(q)).max()
        assert error <= MATRIX_TOLERANCE, (pitch, roll, yaw, rpy, error)
        assert abs(rpy[1] - pitch) <= PITCH_TOLERANCE, (pitch, rpy[1] - pitch)
        if abs(abs(pitch) - math.pi / 2) >= 1e-7:   # off the lock: the same angles
            np.testing.assert_allclose(rpy, [roll, pitch, yaw], atol=1e-8)


def test_at_the_lock_yaw_is_zero_and_roll_takes_the_rest():
    """At pitch +90 only roll - yaw is defined (at -90, roll + yaw)."""
    for pitch, combined in ((math.pi / 2, 0.2 - (-0.4)), (-math.pi / 2, 0.2 + (-0.4))):
        rpy = dq_fk.rpy_from_quat(quaternion_of_rpy(0.2, pitch, -0.4))
        np.testing.assert_allclose(rpy, [combined, pitch, 0.0], atol=1e-15)
    np.testing.assert_allclose(dq_fk.rpy_from_quat([math.sqrt(0.5), 0, math.sqrt(0.5), 0]),
                               [0, math.pi / 2, 0], atol=1e-15)


def test_random_rotations_against_the_matrix_oracle():
    rng = np.random.default_rng(11)
    q = rng.normal(size=(2000, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    rpy = dq_fk.rpy_from_quat(q)          # batch, checked one by one
    assert np.all(np.abs(rpy[:, [0, 2]]) <= math.pi)
    assert np.all(np.abs(rpy[:, 1]) <= math.pi / 2)
    for quaternion, angles in zip(q, rpy):
        error = np.abs(matrix_of_rpy(angles) - matrix_of_wxyz(quaternion)).max()
        assert error <= MATRIX_TOLERANCE, (quaternion, angles, error)


def test_the_generated_urdf_places_a_tool_near_pitch_90_degrees_exactly(tmp_path):
    """dq-fk urdf writes base and tool placements as rpy: the URDF read with
    matrices gives back the table's placement near the lock."""
    table = tmp_path / "locked.yaml"
    table.write_text(
        "robot: locked\nconvention: standard\nunits: {length: m, angle: rad}\n"
        f"base: {{xyz: [0.1, 0, 0.2], rpy: [-0.3, {-math.pi / 2 + 1e-7!r}, 0.5]}}\n"
        f"tool: {{xyz: [0, 0, 0.1], rpy: [0.2, {math.pi / 2 - 1e-7!r}, -0.4]}}\n"
        "joints:\n  - {name: j, type: revolute, theta_offset: 0, d: 0.3, a: 0.2,"
        " alpha: 0, lower: -1, upper: 1}\n")
    chain = dq_fk.load_dh_table(str(table))
    joints = {j["name"]: j for j in MatrixURDF(urdf_from_dh(chain, str(table))).joints}
    for joint, xyz, rpy in (("tool0_joint", (0, 0, 0.1), (0.2, math.pi / 2 - 1e-7, -0.4)),
                            ("base_link_joint", (0.1, 0, 0.2),
                             (-0.3, -math.pi / 2 + 1e-7, 0.5))):
        expected = matrix_of_wxyz(quaternion_of_rpy(*rpy))
        expected[:3, 3] = xyz
        error = np.abs(joints[joint]["origin"] - expected).max()
        assert error <= MATRIX_TOLERANCE, (joint, error)
