"""dq_fk: robot forward kinematics with unit dual quaternions.

Conventions, kept by every module of the package:

* Quaternions are Hamilton quaternions (``ij = k``), stored scalar first:
  ``(w, x, y, z)``. ``algebra.quaternion.xyzw_from_wxyz`` and
  ``wxyz_from_xyzw`` reorder arrays to and from ROS's ``(x, y, z, w)``;
  ROS messages are filled field by field, by name, in ``ros.messages`` only.
* A dual quaternion is stored real part first: ``(rw, rx, ry, rz, dw, dx,
  dy, dz)``. A rigid transform that rotates by ``r`` and then translates by
  ``t`` is ``dq = r + eps * 0.5 * t * r``.
* ``dq_a_b`` is the pose of frame ``b`` in frame ``a`` (what a ROS
  ``TransformStamped`` with ``header.frame_id = a`` and ``child_frame_id = b``
  carries), so poses compose left to right: ``dq_a_c = dq_a_b * dq_b_c``.
* Standard DH: frame ``i`` in frame ``i-1`` is
  ``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` (paper eq. 9), ``DHChain``. Modified
  (Craig) DH: ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``, ``ModifiedDHChain``
  (``kinematics.dh_convention`` defines both, once).
* Units are radians and metres.

Functions work on arrays and broadcast over leading axes: ``(..., 4)`` for
quaternions, ``(..., 8)`` for dual quaternions. Bad input raises
``InputError``, a ``ValueError`` whose message names the field or joint.

The package is in rooms, each importing only the rooms before it:
``algebra`` (quaternions, dual quaternions, the paper's types), then
``kinematics`` (DH chains, kinematic trees, kernels, trajectories), then
``collision`` (geometry, scenes, the fast and the exact collision models), then
``description`` (files in and out), then ``verification`` (a program
checked before it runs), then ``ros`` (the nodes), ``render``
(RViz under Xvfb, plots) and ``cli`` (the ``dq-fk`` command); ``system``
(child processes, /proc) imports nothing of ours. This module gathers the
public names.
"""

from . import description as _description  # registers the file readers
from .algebra.dual_quaternion import (
    IDENTITY, dq_combined_conjugate, dq_dual_number_conjugate, dq_equal,
    dq_exp, dq_from_matrix, dq_from_rotation_translation, dq_from_translation,
    dq_inverse, dq_log, dq_multiply, dq_norm, dq_normalize,
    dq_quaternion_conjugate, matrix_from_dq, orientation, position, sclerp,
    transform_points)
from .algebra.errors import InputError
from .algebra.quaternion import (
    matrix_from_quat, quat_conjugate, quat_from_axis_angle, quat_from_matrix,
    quat_from_rpy, quat_inverse, quat_multiply, quat_norm, quat_normalize,
    rotate_vectors, rpy_from_quat, wxyz_from_xyzw, xyzw_from_wxyz)
from .algebra.transform_dual_quaternion import DualQuaternion, Quaternion, Vector
from .collision.model import CollisionModel
from .collision.scene import Scene
from .description.dh_yaml import load_dh_table
from .kinematics.dh_chain import DHChain, DHJoint, ModifiedDHChain
from .kinematics.dh_convention import h_x, h_z
from .kinematics.kinematic_tree import KinematicTree
from .kinematics.joint_limits import JointLimits
from .kinematics.trajectory import JointTrajectory
from .verification import verify

__all__ = [
    "IDENTITY", "dq_combined_conjugate", "dq_dual_number_conjugate", "dq_equal",
    "dq_exp", "dq_from_matrix", "dq_from_rotation_translation",
    "dq_from_translation", "dq_inverse", "dq_log", "dq_multiply", "dq_norm",
    "dq_normalize", "dq_quaternion_conjugate", "matrix_from_dq", "orientation",
    "position", "sclerp", "transform_points",
    "InputError",
    "matrix_from_quat", "quat_conjugate", "quat_from_axis_angle",
    "quat_from_matrix", "quat_from_rpy", "quat_inverse", "quat_multiply",
    "quat_norm", "quat_normalize", "rotate_vectors", "rpy_from_quat",
    "wxyz_from_xyzw", "xyzw_from_wxyz",
    "DualQuaternion", "Quaternion", "Vector",
    "load_dh_table",
    "DHChain", "DHJoint", "ModifiedDHChain", "h_x", "h_z",
    "KinematicTree", "JointTrajectory", "CollisionModel", "Scene",
    "JointLimits", "verify",
]
