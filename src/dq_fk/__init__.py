"""dq_fk: robot forward kinematics with unit dual quaternions.

Conventions, kept by every module of the package:

* Quaternions are Hamilton quaternions (``ij = k``), stored scalar first:
  ``(w, x, y, z)``. Only ``quaternion.xyzw_from_wxyz`` and
  ``quaternion.wxyz_from_xyzw`` convert to and from ROS's ``(x, y, z, w)``.
* A dual quaternion is stored real part first: ``(rw, rx, ry, rz, dw, dx,
  dy, dz)``. A rigid transform that rotates by ``r`` and then translates by
  ``t`` is ``dq = r + eps * 0.5 * t * r``.
* ``dq_a_b`` is the pose of frame ``b`` in frame ``a`` (what a ROS
  ``TransformStamped`` with ``header.frame_id = a`` and ``child_frame_id = b``
  carries), so poses compose left to right: ``dq_a_c = dq_a_b * dq_b_c``.
* Standard DH: frame ``i`` in frame ``i-1`` is
  ``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` (paper eq. 9), ``DHChain``. Modified
  (Craig) DH: ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``, ``ModifiedDHChain``.
* Units are radians and metres.

Functions work on arrays and broadcast over leading axes: ``(..., 4)`` for
quaternions, ``(..., 8)`` for dual quaternions. Bad input raises
``InputError``, a ``ValueError`` whose message names the field or joint.
"""

from .dh import DHChain, DHJoint, ModifiedDHChain, h_x, h_z
from .dh_table import load_dh_table
from .dual_quaternion import (
    IDENTITY, dq_combined_conjugate, dq_dual_number_conjugate, dq_equal,
    dq_exp, dq_from_matrix, dq_from_rotation_translation, dq_from_translation,
    dq_inverse, dq_log, dq_multiply, dq_norm, dq_normalize,
    dq_quaternion_conjugate, matrix_from_dq, orientation, position, sclerp,
    transform_points)
from .errors import InputError
from .quaternion import (
    matrix_from_quat, quat_conjugate, quat_from_axis_angle, quat_from_matrix,
    quat_from_rpy, quat_inverse, quat_multiply, quat_norm, quat_normalize,
    rotate_vectors, rpy_from_quat, wxyz_from_xyzw, xyzw_from_wxyz)
from .trajectory import JointTrajectory
from .urdf_model import KinematicTree
from .transform_dual_quaternion import DualQuaternion, Quaternion, Vector

__all__ = [name for name in dir() if not name.startswith("_")]
