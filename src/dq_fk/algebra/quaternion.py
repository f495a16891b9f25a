"""Quaternions as ``(..., 4)`` arrays, scalar first: ``(w, x, y, z)``.

Every function broadcasts over leading axes. ``xyzw_from_wxyz`` and
``wxyz_from_xyzw`` reorder arrays to and from ROS's ``(x, y, z, w)``; the
ROS messages themselves are filled field by field, by name, in
``dq_fk.ros.messages``.
"""

import numpy as np

# The first column of R rounds to zero below this: pitch is +-pi/2 to
# rounding, and yaw is taken as 0 (see rpy_from_quat).
_GIMBAL_LOCK = 8 * np.finfo(float).eps
# One sign for every printed quaternion (the node's line, dq-fk fk and its
# JSON, dq-fk plot): canonical_sign decides at this many decimals, the node's,
# so that all of them show the same sign for the same pose.
SIGN_DECIMALS = 4
# ... and a deciding component under this many units of that last place
# keeps the sign of the quaternion shown before.
SIGN_BAND = 10


def hamilton(pw, px, py, pz, qw, qx, qy, qz):
    """Components of the Hamilton product ``p q``, for floats or arrays."""
    return (pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw)


def split_components(*arrays):
    """The last-axis components of each array: floats when all are 1-D.

    One formula then serves a single value (fast, on Python floats) and a
    batch (on numpy arrays).
    """
    arrays = [np.asarray(a, dtype=float) for a in arrays]
    if all(a.ndim == 1 for a in arrays):
        return [a.tolist() for a in arrays]
    return [[a[..., i] for i in range(a.shape[-1])] for a in arrays]


def join_components(parts):
    """Inverse of ``split_components`` for one result."""
    if all(isinstance(p, float) for p in parts):
        return np.array(parts)
    return np.stack(np.broadcast_arrays(*parts), axis=-1)


def quat_multiply(p, q):
    """Hamilton product ``p q`` of ``(..., 4)`` arrays."""
    p, q = split_components(p, q)
    return join_components(hamilton(*p, *q))


def quat_conjugate(q):
    """``(w, -x, -y, -z)``."""
    return np.asarray(q, dtype=float) * np.array([1.0, -1.0, -1.0, -1.0])


def quat_norm(q):
    return np.linalg.norm(q, axis=-1)


def quat_normalize(q):
    q = np.asarray(q, dtype=float)
    return q / quat_norm(q)[..., None]


def quat_inverse(q):
    q = np.asarray(q, dtype=float)
    return quat_conjugate(q) / np.sum(q * q, axis=-1)[..., None]


def quat_from_axis_angle(axis, angle):
    """Unit quaternion of a rotation by ``angle`` (rad) about ``axis`` (eq. 4).

    ``axis`` need not be unit length; it must not be zero.
    """
    axis = np.asarray(axis, dtype=float)
    norm = np.linalg.norm(axis, axis=-1)[..., None]
    if np.any(norm == 0.0):
        raise ValueError("quat_from_axis_angle: axis is zero")
    half = 0.5 * np.asarray(angle, dtype=float)[..., None]
    return np.concatenate([np.cos(half), np.sin(half) * axis / norm], axis=-1)


def pure_quat(v):
    """The quaternion ``(0, v)`` of a 3-vector (eq. 5)."""
    v = np.asarray(v, dtype=float)
    return np.concatenate([np.zeros(v.shape[:-1] + (1,)), v], axis=-1)


def rotate_vectors(q, v):
    """``q v q*`` for a unit quaternion ``q`` and 3-vectors ``v``."""
    return quat_multiply(quat_multiply(q, pure_quat(v)),
                         quat_conjugate(q))[..., 1:]


def matrix_from_quat(q):
    """``(..., 3, 3)`` rotation matrix of unit quaternions ``(..., 4)``."""
    w, x, y, z = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z),
                  2 * (x * z + w * y)], axis=-1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z),
                  2 * (y * z - w * x)], axis=-1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x),
                  1 - 2 * (x * x + y * y)], axis=-1),
    ], axis=-2)


def quat_from_matrix(m):
    """Unit quaternion (``w >= 0``) of ``(..., 3, 3)`` rotation matrices.

    Shepperd's method: build the quaternion from the largest of its four
    squared components, so no division is by a small number.
    """
    m = np.asarray(m, dtype=float)
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    candidates = np.stack([
        np.stack([1 + m00 + m11 + m22, m[..., 2, 1] - m[..., 1, 2],
                  m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], -1),
        np.stack([m[..., 2, 1] - m[..., 1, 2], 1 + m00 - m11 - m22,
                  m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0]], -1),
        np.stack([m[..., 0, 2] - m[..., 2, 0], m[..., 0, 1] + m[..., 1, 0],
                  1 - m00 + m11 - m22, m[..., 1, 2] + m[..., 2, 1]], -1),
        np.stack([m[..., 1, 0] - m[..., 0, 1], m[..., 0, 2] + m[..., 2, 0],
                  m[..., 1, 2] + m[..., 2, 1], 1 - m00 - m11 + m22], -1),
    ], axis=-2)
    diagonal = np.stack([1 + m00 + m11 + m22, 1 + m00 - m11 - m22,
                         1 - m00 + m11 - m22, 1 - m00 - m11 + m22], -1)
    best = np.argmax(diagonal, axis=-1)
    q = np.take_along_axis(candidates, best[..., None, None], axis=-2)[..., 0, :]
    q = quat_normalize(q)
    return np.where(q[..., :1] < 0, -q, q)


def rpy_from_quat(q):
    """Roll, pitch, yaw (rad) of unit quaternions, ROS's fixed-axis XYZ.

    ``R = Rz(yaw) Ry(pitch) Rx(roll)``, as tf's ``getRPY`` returns them:
    pitch in [-pi/2, pi/2], roll and yaw in [-pi, pi]. Yaw comes from the
    first column of ``R``; pitch and roll from ``Rz(-yaw) R = Ry(pitch)
    Rx(roll)``, each as an ``atan2`` of two of its entries. No ``arcsin``,
    which loses half the digits near pitch +-pi/2 (1e-9 rad at 1e-7 from
    it), and roll takes up whatever yaw has, so the three angles give back
    ``R`` to rounding even there. At pitch +-pi/2 itself (the first column
    of ``R`` rounding to zero) only roll - yaw or roll + yaw is defined:
    yaw is 0 and roll takes the rest.
    """
    w, x, y, z = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    r00, r10, r20 = 1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)
    r01, r11 = 2 * (x * y - w * z), 1 - 2 * (x * x + z * z)
    r02, r12 = 2 * (x * z + w * y), 2 * (y * z - w * x)
    cos_pitch = np.hypot(r00, r10)
    yaw = np.where(cos_pitch > _GIMBAL_LOCK, np.arctan2(r10, r00), 0.0)
    c, s = np.cos(yaw), np.sin(yaw)
    pitch = np.arctan2(-r20, c * r00 + s * r10)
    roll = np.arctan2(s * r02 - c * r12, c * r11 - s * r01)
    return np.stack([roll, pitch, yaw], axis=-1)


def quat_from_rpy(rpy):
    """Unit quaternion of roll, pitch, yaw: ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    roll, pitch, yaw = np.moveaxis(np.asarray(rpy, dtype=float), -1, 0)
    zeros = np.zeros_like(roll)
    ones = np.ones_like(roll)
    qx = quat_from_axis_angle(np.stack([ones, zeros, zeros], -1), roll)
    qy = quat_from_axis_angle(np.stack([zeros, ones, zeros], -1), pitch)
    qz = quat_from_axis_angle(np.stack([zeros, zeros, ones], -1), yaw)
    return quat_multiply(qz, quat_multiply(qy, qx))


# Half the last place (rad) of printed angles (degrees to 2 decimals: the
# node's line, dq-fk plot): the ``margin`` of ``wrap_rpy`` for them.
PRINTED_MARGIN = np.radians(0.005)


def wrap_rpy(rpy, margin):
    """Roll and yaw (rad) in ``(-pi + margin, pi + margin]``; pitch as it is.

    An angle within ``margin`` of -pi (-180 degrees) becomes the same angle
    near +pi, so a value that would print as -180.00 prints as +180.00:
    ``margin`` is half the last printed place, in radians.
    """
    rpy = np.array(rpy, dtype=float)
    ends = rpy[..., ::2]
    ends[ends <= -np.pi + margin] += 2.0 * np.pi
    return rpy


def canonical_sign(q, previous=None, decimals=SIGN_DECIMALS):
    """``q`` or ``-q`` (one rotation): the one every printed output shows.

    The first component that does not round to zero at ``decimals`` places
    is positive. Only those digits decide: a component of 1e-7 does not, so
    rounding noise cannot flip every printed sign. Where the deciding
    component is small (under ``SIGN_BAND`` units of that last place) the
    choice is ambiguous, since a small motion moves it across zero or the
    rounding threshold; there, given ``previous`` (the quaternion shown
    before), the sign nearer to it is kept, so the values stay continuous.
    ``(..., 4)`` arrays, ``previous`` broadcasting with ``q``.
    """
    q = np.asarray(q, dtype=float)
    shown = np.round(np.abs(q), decimals) > 0.0
    first = np.argmax(shown, axis=-1)[..., None]
    leading = np.take_along_axis(q, first, axis=-1)[..., 0]
    sign = np.where(leading < 0.0, -1.0, 1.0)
    if previous is not None:
        ambiguous = np.abs(leading) < SIGN_BAND * 10.0 ** -decimals
        nearer = np.where(np.sum(q * previous, axis=-1) < 0.0, -1.0, 1.0)
        sign = np.where(ambiguous, nearer, sign)
    return q * sign[..., None]


class SignMemory:
    """``canonical_sign`` along a stream: remembers the quaternion it chose last.

    The node keeps one for its printed lines, so a line's sign is continuous
    with the line before where the choice is ambiguous.
    """

    def __init__(self):
        self.last = None

    def __call__(self, q):
        self.last = canonical_sign(q, self.last)
        return self.last


def canonical_signs(quaternions):
    """``canonical_sign`` along a sequence ``(T, 4)``, each given the one before."""
    memory = SignMemory()
    return np.array([memory(q) for q in np.asarray(quaternions, float)])


def xyzw_from_wxyz(q):
    """ROS order ``(x, y, z, w)`` from the library's ``(w, x, y, z)``."""
    return np.roll(np.asarray(q, dtype=float), -1, axis=-1)


def wxyz_from_xyzw(q):
    """The library's ``(w, x, y, z)`` from ROS order ``(x, y, z, w)``."""
    return np.roll(np.asarray(q, dtype=float), 1, axis=-1)
