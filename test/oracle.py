"""Independent 4x4 homogeneous-matrix oracles for the tests.

Nothing here imports dq_fk: these are the textbook formulas, written out
again, so a shared mistake cannot pass unnoticed.
"""

import math

import numpy as np

# The LIRL15 arm's DH table, (type, theta_offset, d, a, alpha) per joint in
# metres and radians: written out here once, independently of
# config/lirl15_dh.yaml, for every test that needs the arm's true geometry.
LIRL15_ROWS = [("revolute", 0.0, 0.45, 0.15, -math.pi / 2),
               ("revolute", -math.pi / 2, 0.0, 0.61, 0.0),
               ("revolute", 0.0, 0.0, 0.11, -math.pi / 2),
               ("revolute", 0.0, 0.66, 0.0, math.pi / 2),
               ("revolute", 0.0, 0.0, 0.0, -math.pi / 2),
               ("revolute", 0.0, 0.1, 0.0, 0.0)]

# The Franka Emika Panda's published modified-DH (Craig) table, as
# test/config/panda_mdh.yaml gives it, written out here independently:
# (type, theta_offset, d, a, alpha), metres and radians. The YAML also puts
# DH frame 0 on a pedestal (PANDA_MDH_BASE) and the flange on joint 7 (PANDA_MDH_TOOL).
PANDA_MDH_ROWS = [("revolute", 0.0, 0.333, 0.0, 0.0),
                  ("revolute", 0.0, 0.0, 0.0, -math.pi / 2),
                  ("revolute", 0.0, 0.316, 0.0, math.pi / 2),
                  ("revolute", 0.0, 0.0, 0.0825, math.pi / 2),
                  ("revolute", 0.0, 0.384, -0.0825, -math.pi / 2),
                  ("revolute", 0.0, 0.0, 0.0, math.pi / 2),
                  ("revolute", 0.0, 0.0, 0.088, math.pi / 2)]


def rot_x(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_y(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])


def rot_z(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x, y, z):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def dh_matrix(theta, d, a, alpha):
    """Standard DH, written out entry by entry (Spong, eq. 3.10)."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d],
                     [0.0, 0.0, 0.0, 1.0]])


def mdh_matrix(alpha, a, theta, d):
    """Modified DH (Craig, eq. 3.6), entry by entry."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st, 0.0, a],
                     [st * ca, ct * ca, -sa, -sa * d],
                     [st * sa, ct * sa, ca, ca * d],
                     [0.0, 0.0, 0.0, 1.0]])


def axis_angle_matrix(axis, angle):
    """Rodrigues' formula."""
    u = np.asarray(axis, dtype=float)
    u = u / np.linalg.norm(u)
    k = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    m = np.eye(4)
    m[:3, :3] = np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k
    return m


def _hamilton(p, q):
    w1, x1, y1, z1 = p
    w2, x2, y2, z2 = q
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                     w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def matrix_of_pose(translation, quaternion_xyzw):
    """The 4x4 matrix of a ROS pose: a translation and a quaternion (x, y, z, w)."""
    x, y, z, w = quaternion_xyzw
    m = np.eye(4)
    m[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                 [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                 [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
    m[:3, 3] = translation
    return m


def matrix_of_transform(transform):
    """The 4x4 matrix of a ``geometry_msgs/Transform``."""
    t, r = transform.translation, transform.rotation
    return matrix_of_pose((t.x, t.y, t.z), (r.x, r.y, r.z, r.w))


def matrix_of_dq(dq):
    """The 4x4 matrix of a unit dual quaternion ``(real wxyz, dual wxyz)``."""
    dq = np.asarray(dq, dtype=float)
    w, x, y, z = dq[:4]
    conj = dq[:4] * np.array([1, -1, -1, -1])
    return matrix_of_pose(2 * _hamilton(dq[4:], conj)[1:], (x, y, z, w))


def dq_of_matrix(m):
    """The unit dual quaternion of a 4x4 matrix, written here: r + eps t r / 2."""
    w, x, y, z = quaternion_of_matrix(m[:3, :3])
    t = np.concatenate([[0.0], m[:3, 3]])
    return np.concatenate([[w, x, y, z], 0.5 * _hamilton(t, [w, x, y, z])])


def dq_product(a, b):
    """``a b`` of two dual quaternions (real wxyz, dual wxyz), eq. 6 written here."""
    return np.concatenate([_hamilton(a[:4], b[:4]),
                           _hamilton(a[:4], b[4:]) + _hamilton(a[4:], b[:4])])


def quaternion_of_matrix(r):
    """The unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's
    method: from the largest of the four diagonal combinations)."""
    trace = r[0][0] + r[1][1] + r[2][2]
    if trace > 0:
        s = 2 * math.sqrt(trace + 1)
        return np.array([s / 4, (r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s,
                         (r[1][0] - r[0][1]) / s])
    i = max(range(3), key=lambda k: r[k][k])
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2 * math.sqrt(1 + r[i][i] - r[j][j] - r[k][k])
    quaternion = np.zeros(4)
    quaternion[0] = (r[k][j] - r[j][k]) / s
    quaternion[1 + i] = s / 4
    quaternion[1 + j] = (r[j][i] + r[i][j]) / s
    quaternion[1 + k] = (r[k][i] + r[i][k]) / s
    return quaternion


def chain_matrices(rows, q, convention="standard"):
    """Frames 1..n of a DH table ``rows`` of (type, theta_offset, d, a, alpha)."""
    frames, m = [], np.eye(4)
    for (kind, theta, d, a, alpha), qi in zip(rows, q):
        if kind == "revolute":
            theta = theta + qi
        else:
            d = d + qi
        link = (dh_matrix(theta, d, a, alpha) if convention == "standard"
                else mdh_matrix(alpha, a, theta, d))
        m = m @ link
        frames.append(m)
    return frames


PANDA_MDH_BASE = trans(0.0, 0.0, 0.5) @ rot_z(math.pi / 2)
PANDA_MDH_TOOL = trans(0.0, 0.0, 0.107)
