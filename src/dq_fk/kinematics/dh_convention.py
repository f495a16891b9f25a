"""The Denavit-Hartenberg conventions, defined once.

Each row of a DH table is two screw motions about axes of the current frame,
each a rotation about an axis and a translation along the same axis (the two
commute):

* the z screw, ``theta`` about z and ``d`` along z: the paper's
  ``h_z = Rz(theta) Tz(d)`` (eq. 10);
* the x screw, ``alpha`` about x and ``a`` along x: the paper's
  ``h_x = Tx(a) Rx(alpha)`` (eq. 12).

Standard DH multiplies them z then x, ``h_z * h_x`` (eq. 17), so the pose of
frame i in frame i-1 is ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``. Modified (Craig)
DH multiplies x then z, ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``, with row i
holding ``alpha_{i-1}, a_{i-1}, theta_i, d_i``. A revolute joint adds its
value to ``theta`` (``theta_offset`` in the table); a prismatic joint adds
its value to ``d`` and keeps ``theta = theta_offset``.

The chains' ``links``, their generated kernels and the transform
publisher's DH mode take the convention from here and nowhere else.
"""

import numpy as np

STANDARD = "standard"
MODIFIED = "modified"
REVOLUTE = "revolute"
PRISMATIC = "prismatic"
JOINT_TYPES = (REVOLUTE, PRISMATIC)

# Which screw comes first in a row.
FACTOR_ORDER = {STANDARD: ("z", "x"), MODIFIED: ("x", "z")}
# The order of rotation and translation inside each screw, as the paper
# writes them; they commute, and keeping the paper's order lets the kernels
# merge the translations Tz(d) Tx(a) of a standard row into one.
SCREW_ELEMENTS = {"z": ("rotate", "translate"), "x": ("translate", "rotate")}
# The quaternion component (w, x, y, z) of each screw axis.
_AXIS_COMPONENT = {"x": 1, "z": 3}
AXIS_VECTORS = {"x": (1.0, 0.0, 0.0), "z": (0.0, 0.0, 1.0)}


def row_screws(convention, joint):
    """The two screws of a DH row in multiplication order.

    Each is ``(axis, angle, distance, moving)``: the constant angle (rad) and
    distance (m) from the table, and ``moving``, which of the two the joint's
    value adds to ("angle", "distance") or None.
    """
    revolute = joint.type == REVOLUTE
    screws = {"z": ("z", joint.theta_offset, joint.d,
                    "angle" if revolute else "distance"),
              "x": ("x", joint.alpha, joint.a, None)}
    return [screws[axis] for axis in FACTOR_ORDER[convention]]


def moved(screw_of_row, value):
    """``(angle, distance)`` of a screw of ``row_screws`` with the joint at ``value``.

    ``value`` a number or an array; the unmoved parameter stays the table's.
    """
    _, angle, distance, moving = screw_of_row
    if moving == "angle":
        return angle + value, distance
    if moving == "distance":
        return angle, distance + value
    return angle, distance


def z_screw(joint):
    """The z screw (the joint's own motion) of a DH row, as ``row_screws``."""
    return row_screws(STANDARD, joint)[0]


def screw_components(axis, cos_half, sin_half, distance, zero=0.0):
    """The 8 components of a screw about ``axis`` ("x" or "z").

    Real part ``(c, s e)``, dual part ``0.5 * (0, distance e) * real``
    ``= (-0.5 distance s, 0.5 distance c e)``, where ``c, s`` are the cosine
    and sine of half the angle and ``e`` the axis. On floats or on arrays of
    one shape (``zero`` then an array of zeros of that shape).
    """
    real = [cos_half, zero, zero, zero]
    dual = [-0.5 * distance * sin_half, zero, zero, zero]
    real[_AXIS_COMPONENT[axis]] = sin_half
    dual[_AXIS_COMPONENT[axis]] = 0.5 * distance * cos_half
    return tuple(real + dual)


def screw(axis, angle, distance):
    """Unit dual quaternions ``(..., 8)`` of screws about ``axis``."""
    angle, distance = np.broadcast_arrays(np.asarray(angle, dtype=float),
                                          np.asarray(distance, dtype=float))
    half = 0.5 * angle
    return np.stack(screw_components(axis, np.cos(half), np.sin(half),
                                     distance, np.zeros_like(half)), axis=-1)


def h_z(theta, d):
    """``Rz(theta) Tz(d)`` as a unit dual quaternion (eqs. 10, 13, 15)."""
    return screw("z", theta, d)


def h_x(a, alpha):
    """``Tx(a) Rx(alpha)`` as a unit dual quaternion (eqs. 12, 14, 16)."""
    return screw("x", alpha, a)
