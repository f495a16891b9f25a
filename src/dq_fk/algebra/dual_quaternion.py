"""Unit dual quaternions as ``(..., 8)`` arrays: real part, then dual part.

A rigid transform that rotates by the unit quaternion ``r`` and then
translates by ``t`` (in the parent frame) is ``dq = r + eps * 0.5 * t * r``
(paper eqs. 2-5). ``dq_parent_child`` is the pose of ``child`` in ``parent``;
poses compose left to right: ``dq_a_c = dq_multiply(dq_a_b, dq_b_c)``.

Renormalisation policy: no function renormalises silently. A product of
unit dual quaternions is unit to about 1e-16, and each further product adds
about as much, so code that composes poses incrementally calls
``dq_normalize`` at least every ``RENORMALIZE_EVERY`` products. The chains
never accumulate: every pose is computed afresh from the joint values.
"""

import numpy as np

from .backend import check_backend
from .quaternion import (hamilton, join_components, matrix_from_quat,
                         pure_quat, quat_conjugate, quat_from_matrix,
                         quat_multiply, split_components)

IDENTITY = np.array([1.0, 0, 0, 0, 0, 0, 0, 0])
RENORMALIZE_EVERY = 1000
# Batches of at least this many rows are read out by compiled loops.
COMPILED_MIN = 256

# Below this rotation half-angle the log/exp series replace the closed
# forms, whose divisions by sin(phi) and phi**2 would lose precision.
_SMALL_HALF_ANGLE = 1e-4


def real_part(dq):
    return np.asarray(dq, dtype=float)[..., :4]


def dual_part(dq):
    return np.asarray(dq, dtype=float)[..., 4:]


def dq_from_parts(real, dual):
    real, dual = np.broadcast_arrays(np.asarray(real, dtype=float),
                                     np.asarray(dual, dtype=float))
    return np.concatenate([real, dual], axis=-1)


def dq_multiply(a, b):
    """Dual quaternion product ``a b`` (eq. 6)."""
    a, b = split_components(a, b)
    real = hamilton(*a[:4], *b[:4])
    dual = [x + y for x, y in zip(hamilton(*a[:4], *b[4:]),
                                  hamilton(*a[4:], *b[:4]))]
    return join_components(list(real) + dual)


def dq_quaternion_conjugate(dq):
    """``r* + eps d*``: the inverse of a unit dual quaternion."""
    return dq_from_parts(quat_conjugate(real_part(dq)),
                         quat_conjugate(dual_part(dq)))


def dq_dual_number_conjugate(dq):
    """``r - eps d``."""
    return dq_from_parts(real_part(dq), -dual_part(dq))


def dq_combined_conjugate(dq):
    """``r* - eps d*``: the conjugate used to transform points."""
    return dq_from_parts(quat_conjugate(real_part(dq)),
                         -quat_conjugate(dual_part(dq)))


def dq_norm(dq):
    """The dual-number norm ``(|r|, r.d / |r|)`` as ``(..., 2)``.

    A unit dual quaternion has norm ``(1, 0)``.
    """
    r, d = real_part(dq), dual_part(dq)
    nr = np.linalg.norm(r, axis=-1)
    return np.stack([nr, np.sum(r * d, axis=-1) / nr], axis=-1)


def dq_normalize(dq):
    """The nearest unit dual quaternion: ``|r| = 1`` and ``r.d = 0``.

    Dividing by ``|r|`` alone leaves a dual part that is not orthogonal to
    the real part, which is not a rigid transform.
    """
    r, d = real_part(dq), dual_part(dq)
    nr = np.linalg.norm(r, axis=-1)[..., None]
    if np.any(nr == 0.0):
        raise ValueError("dq_normalize: real part is zero")
    r = r / nr
    d = d / nr
    d = d - np.sum(r * d, axis=-1)[..., None] * r
    return dq_from_parts(r, d)


def dq_inverse(dq):
    """Inverse of any dual quaternion with a non-zero real part.

    ``(r + eps d)^-1 = r^-1 - eps r^-1 d r^-1``.
    """
    r, d = real_part(dq), dual_part(dq)
    r_inv = quat_conjugate(r) / np.sum(r * r, axis=-1)[..., None]
    return dq_from_parts(r_inv,
                         -quat_multiply(quat_multiply(r_inv, d), r_inv))


def dq_from_rotation_translation(rotation, translation):
    """``r + eps 0.5 t r`` from a unit quaternion and a translation (eq. 3)."""
    r = np.asarray(rotation, dtype=float)
    return dq_from_parts(r, 0.5 * quat_multiply(pure_quat(translation), r))


def dq_from_translation(translation):
    translation = np.asarray(translation, dtype=float)
    identity = np.zeros(translation.shape[:-1] + (4,))
    identity[..., 0] = 1.0
    return dq_from_rotation_translation(identity, translation)


def position(dq):
    """Translation ``2 d r*`` (eq. 19), shape ``(..., 3)``.

    On a batch, the vector part of ``d r*`` written out,
    ``rw dv - dw rv + rv x dv``, compiled when the numba backend runs.
    """
    dq = np.asarray(dq, dtype=float)
    if dq.ndim < 2:
        return 2.0 * quat_multiply(dual_part(dq),
                                   quat_conjugate(real_part(dq)))[..., 1:]
    flat = dq.reshape(-1, 8)
    if flat.shape[0] >= COMPILED_MIN and check_backend(None) == "numba":
        from .compiled import positions
        out = positions(np.ascontiguousarray(flat))
    else:
        rw, rx, ry, rz, dw, dx, dy, dz = flat.T
        out = np.empty((flat.shape[0], 3))
        out[:, 0] = rw * dx - dw * rx + ry * dz - rz * dy
        out[:, 1] = rw * dy - dw * ry + rz * dx - rx * dz
        out[:, 2] = rw * dz - dw * rz + rx * dy - ry * dx
        out *= 2.0
    return out.reshape(dq.shape[:-1] + (3,))


def orientation(dq):
    """Rotation quaternion ``r`` (eq. 20), ``(w, x, y, z)``."""
    return real_part(dq).copy()


def matrix_from_dq(dq):
    """``(..., 4, 4)`` homogeneous matrix of unit dual quaternions."""
    dq = np.asarray(dq, dtype=float)
    m = np.zeros(dq.shape[:-1] + (4, 4))
    m[..., :3, :3] = matrix_from_quat(real_part(dq))
    m[..., :3, 3] = position(dq)
    m[..., 3, 3] = 1.0
    return m


def matrix_rows(w, x, y, z, dw, dx, dy, dz):
    """The top three rows of the homogeneous matrix of one unit dual
    quaternion ``(w, x, y, z, dw, dx, dy, dz)``, as 12 numbers row by row
    (the translation, ``2 d r*``, at 3, 7 and 11).

    Plain arithmetic on numbers, so that numba compiles this one text
    (``collision.compiled_matrices``) and Python runs it on floats
    (``collision.exact``): the same operations in the same order, the same
    numbers. On a handful of poses numpy's calls on 8 numbers cost more."""
    return (1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (w * dx - dw * x + y * dz - z * dy),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (w * dy - dw * y + z * dx - x * dz),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
            2 * (w * dz - dw * z + x * dy - y * dx))


def dq_from_matrix(m):
    """Unit dual quaternion of ``(..., 4, 4)`` homogeneous matrices."""
    m = np.asarray(m, dtype=float)
    return dq_from_rotation_translation(quat_from_matrix(m[..., :3, :3]),
                                        m[..., :3, 3])


def transform_points(dq, points):
    """Points ``(..., 3)`` mapped by ``dq``: ``r p r* + t``."""
    r = real_part(dq)
    rotated = quat_multiply(quat_multiply(r, pure_quat(points)),
                            quat_conjugate(r))[..., 1:]
    return rotated + position(dq)


def dq_equal(a, b, atol=1e-9):
    """True where ``a`` and ``b`` are the same pose: ``dq`` and ``-dq`` are."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    same = np.all(np.abs(a - b) <= atol, axis=-1)
    opposite = np.all(np.abs(a + b) <= atol, axis=-1)
    return same | opposite


def dq_log(dq):
    """Logarithm of unit dual quaternions: pure dual quaternions ``(..., 8)``.

    The result is ``0.5 * theta_hat * s_hat`` (dual angle times screw
    axis), with the real part's scalar made non-negative first so the
    rotation angle lies in ``[0, pi]``.
    """
    dq = np.asarray(dq, dtype=float)
    dq = np.where(dq[..., :1] < 0, -dq, dq)
    w, v = dq[..., 0], dq[..., 1:4]
    wd, vd = dq[..., 4], dq[..., 5:8]
    sin_phi = np.linalg.norm(v, axis=-1)
    phi = np.arctan2(sin_phi, w)
    small = phi < _SMALL_HALF_ANGLE
    safe_sin = np.where(small, 1.0, sin_phi)
    phi2 = phi * phi
    # phi / sin(phi) and (1 - phi cot(phi)) / sin(phi)**2, with series near 0.
    a = np.where(small, 1.0 + phi2 / 6.0, phi / safe_sin)
    b = np.where(small, 1.0 / 3.0 + 2.0 * phi2 / 15.0,
                 (1.0 - phi * w / safe_sin) / (safe_sin * safe_sin))
    log_real = a[..., None] * v
    log_dual = a[..., None] * vd - (wd * b)[..., None] * v
    zeros = np.zeros(w.shape + (1,))
    return np.concatenate([zeros, log_real, zeros, log_dual], axis=-1)


def dq_exp(xi):
    """Exponential of pure dual quaternions ``(..., 8)``: unit results."""
    xi = np.asarray(xi, dtype=float)
    u, m = xi[..., 1:4], xi[..., 5:8]
    phi = np.linalg.norm(u, axis=-1)
    small = phi < _SMALL_HALF_ANGLE
    safe_phi = np.where(small, 1.0, phi)
    phi2 = phi * phi
    # sin(phi)/phi and (cos(phi) - sin(phi)/phi)/phi**2, with series near 0.
    sinc = np.where(small, 1.0 - phi2 / 6.0, np.sin(phi) / safe_phi)
    c = np.where(small, -1.0 / 3.0 + phi2 / 30.0,
                 (np.cos(phi) - sinc) / (safe_phi * safe_phi))
    um = np.sum(u * m, axis=-1)
    real = np.concatenate([np.cos(phi)[..., None], sinc[..., None] * u], -1)
    dual = np.concatenate([(-um * sinc)[..., None],
                           sinc[..., None] * m + (um * c)[..., None] * u], -1)
    return dq_from_parts(real, dual)


def sclerp(a, b, tau):
    """Screw linear interpolation from ``a`` (``tau = 0``) to ``b`` (``1``).

    Takes the shorter way round: ``b`` and ``-b`` give the same path.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    tau = np.asarray(tau, dtype=float)[..., None]
    delta = dq_multiply(dq_quaternion_conjugate(a), b)
    return dq_multiply(a, dq_exp(tau * dq_log(delta)))
