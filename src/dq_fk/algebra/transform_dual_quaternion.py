"""The paper's TransformDualQuaternion library: types with an overloaded ``*``.

``*`` means what the operands call for, as in the paper (Sec. III-B):

* ``Vector * Vector``: the dot product, a float;
* ``Quaternion * Quaternion``: the Hamilton product;
* ``DualQuaternion * DualQuaternion``: the dual quaternion product (eq. 6);
* ``Quaternion * Vector``: the vector rotated; ``DualQuaternion * Vector``:
  the point transformed (rotated, then translated);
* a number times any of them scales it.

Each type wraps an array with the layout of the function modules, and may
hold a batch (``(..., 3)``, ``(..., 4)``, ``(..., 8)``).
"""

import numbers

import numpy as np

from . import dual_quaternion as dqm
from . import quaternion as qm
from .checks import as_array


class _Wrapped:
    _size = 0

    def __init__(self, array):
        self.array = as_array(array, self._size, type(self).__name__)

    def __array__(self, dtype=None):
        return self.array if dtype is None else self.array.astype(dtype)

    def __repr__(self):
        return f"{type(self).__name__}({self.array.tolist()!r})"

    def __neg__(self):
        return type(self)(-self.array)

    def __rmul__(self, other):
        if isinstance(other, numbers.Real):
            return type(self)(other * self.array)
        return NotImplemented

    def _scaled(self, other):
        if isinstance(other, numbers.Real):
            return type(self)(self.array * other)
        return NotImplemented


class Vector(_Wrapped):
    """A 3-vector: ``(x, y, z)``."""

    _size = 3

    def __mul__(self, other):
        if isinstance(other, Vector):
            return np.sum(self.array * other.array, axis=-1)
        return self._scaled(other)

    def __add__(self, other):
        return Vector(self.array + Vector(other).array)


class Quaternion(_Wrapped):
    """A quaternion ``(w, x, y, z)``."""

    _size = 4

    @classmethod
    def from_axis_angle(cls, axis, angle):
        return cls(qm.quat_from_axis_angle(axis, angle))

    def __mul__(self, other):
        if isinstance(other, Quaternion):
            return Quaternion(qm.quat_multiply(self.array, other.array))
        if isinstance(other, Vector):
            return Vector(qm.rotate_vectors(self.array, other.array))
        return self._scaled(other)

    def conjugate(self):
        return Quaternion(qm.quat_conjugate(self.array))

    def inverse(self):
        return Quaternion(qm.quat_inverse(self.array))

    def norm(self):
        return qm.quat_norm(self.array)

    def normalized(self):
        return Quaternion(qm.quat_normalize(self.array))

    def rpy(self):
        return qm.rpy_from_quat(self.array)

    def xyzw(self):
        return qm.xyzw_from_wxyz(self.array)


class DualQuaternion(_Wrapped):
    """A dual quaternion: real ``(w, x, y, z)``, then dual ``(w, x, y, z)``."""

    _size = 8

    @classmethod
    def from_parts(cls, real, dual):
        return cls(dqm.dq_from_parts(np.asarray(real), np.asarray(dual)))

    @classmethod
    def from_rotation_translation(cls, rotation, translation):
        rotation = np.asarray(getattr(rotation, "array", rotation))
        translation = np.asarray(getattr(translation, "array", translation))
        return cls(dqm.dq_from_rotation_translation(rotation, translation))

    @classmethod
    def from_matrix(cls, matrix):
        return cls(dqm.dq_from_matrix(matrix))

    def __mul__(self, other):
        if isinstance(other, DualQuaternion):
            return DualQuaternion(dqm.dq_multiply(self.array, other.array))
        if isinstance(other, Vector):
            return Vector(dqm.transform_points(self.array, other.array))
        return self._scaled(other)

    @property
    def real(self):
        return Quaternion(dqm.real_part(self.array))

    @property
    def dual(self):
        return Quaternion(dqm.dual_part(self.array))

    @property
    def position(self):
        return Vector(dqm.position(self.array))

    @property
    def orientation(self):
        return Quaternion(dqm.orientation(self.array))

    def quaternion_conjugate(self):
        return DualQuaternion(dqm.dq_quaternion_conjugate(self.array))

    def dual_number_conjugate(self):
        return DualQuaternion(dqm.dq_dual_number_conjugate(self.array))

    def combined_conjugate(self):
        return DualQuaternion(dqm.dq_combined_conjugate(self.array))

    def inverse(self):
        return DualQuaternion(dqm.dq_inverse(self.array))

    def norm(self):
        return dqm.dq_norm(self.array)

    def normalized(self):
        return DualQuaternion(dqm.dq_normalize(self.array))

    def matrix(self):
        return dqm.matrix_from_dq(self.array)

    def log(self):
        return DualQuaternion(dqm.dq_log(self.array))

    def exp(self):
        return DualQuaternion(dqm.dq_exp(self.array))

    def sclerp(self, other, tau):
        return DualQuaternion(dqm.sclerp(self.array, other.array, tau))

    def equals(self, other, atol=1e-9):
        """Same pose, up to the sign of the double cover."""
        return dqm.dq_equal(self.array, other.array, atol)
