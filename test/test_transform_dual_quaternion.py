"""The paper's overloaded `*`: vectors, quaternions, dual quaternions."""

import math

import numpy as np
import pytest

from dq_fk import DualQuaternion, InputError, Quaternion, Vector
from oracle import matrix_of_dq, rot_z, trans


def test_vector_times_vector_is_the_dot_product():
    assert Vector([1, 2, 3]) * Vector([4, -5, 6]) == 1 * 4 - 2 * 5 + 3 * 6
    np.testing.assert_array_equal((2.0 * Vector([1, 2, 3])).array, [2, 4, 6])


def test_quaternion_times_quaternion_is_hamilton():
    i, j, k = Quaternion([0, 1, 0, 0]), Quaternion([0, 0, 1, 0]), Quaternion([0, 0, 0, 1])
    np.testing.assert_array_equal((i * j).array, k.array)
    np.testing.assert_array_equal((j * i).array, (-k).array)
    np.testing.assert_array_equal((i * i).array, [-1, 0, 0, 0])


def test_quaternion_times_vector_rotates():
    quarter = Quaternion.from_axis_angle([0, 0, 1], math.pi / 2)
    np.testing.assert_allclose((quarter * Vector([1, 0, 0])).array, [0, 1, 0], atol=1e-15)


def test_dual_quaternion_product_and_point_transform():
    a = DualQuaternion.from_rotation_translation(
        Quaternion.from_axis_angle([0, 0, 1], 0.4), Vector([1, 2, 3]))
    b = DualQuaternion.from_rotation_translation(
        Quaternion.from_axis_angle([0, 0, 1], -1.1), [0.5, 0, 0])
    expected = trans(1, 2, 3) @ rot_z(0.4) @ trans(0.5, 0, 0) @ rot_z(-1.1)
    np.testing.assert_allclose(matrix_of_dq((a * b).array), expected, atol=1e-15)
    np.testing.assert_allclose((a * b).matrix(), expected, atol=1e-15)
    np.testing.assert_allclose((a * Vector([0, 0, 1])).array,
                               (trans(1, 2, 3) @ rot_z(0.4) @ [0, 0, 1, 1])[:3], atol=1e-15)
    np.testing.assert_allclose((a * a.inverse()).array, [1, 0, 0, 0, 0, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(a.position.array, [1, 2, 3], atol=1e-15)
    assert a.equals(-a)
    assert not a.equals(b)


def test_wrong_sizes_are_refused():
    with pytest.raises(InputError, match=r"Quaternion: expected shape \(\.\.\., 4\)"):
        Quaternion([1, 0, 0])
    with pytest.raises(InputError, match="DualQuaternion: expected numbers"):
        DualQuaternion(["a"] * 8)
