"""Poses as ``dq-fk fk`` reports them: JSON-ready records and their text.

A record holds the position (m), the quaternion in the library's
``(w, x, y, z)`` and ROS's ``(x, y, z, w)`` order, with the sign every
printed quaternion takes (``algebra.quaternion.canonical_sign``), and
roll-pitch-yaw in rad and deg. The text prints ``DECIMALS`` places (half
as many for degrees), never ``-0.000000``, and an angle that would print as
-180 degrees is given as +180, in the record too. Before the poses:
``limit_warnings`` for joint values outside their limits and ``overflow``
for a pose that is not finite, which is never printed.
"""

import math

import numpy as np

from ..algebra.dual_quaternion import orientation, position
from ..algebra.quaternion import canonical_sign, rpy_from_quat, wrap_rpy, xyzw_from_wxyz
from ..kinematics.dh_convention import REVOLUTE

DECIMALS = 6
# Half the last printed place of the coarser of rad (6 decimals) and deg (3).
ANGLE_MARGIN = math.radians(0.5e-3)


def pose_record(name, dq):
    """``{frame, position, quaternion_wxyz, quaternion_xyzw, rpy, rpy_deg}``."""
    quat = canonical_sign(orientation(dq))
    rpy = wrap_rpy(rpy_from_quat(quat), ANGLE_MARGIN)
    # (+ 0.0: JSON gets 0.0 where the arithmetic left -0.0)
    return {"frame": name, "position": (position(dq) + 0.0).tolist(),
            "quaternion_wxyz": (quat + 0.0).tolist(),
            "quaternion_xyzw": (xyzw_from_wxyz(quat) + 0.0).tolist(),
            "rpy": (rpy + 0.0).tolist(), "rpy_deg": (np.degrees(rpy) + 0.0).tolist()}


def row(values, digits=DECIMALS):
    """Numbers with sign at ``digits`` decimals, rounded first, so that
    -1e-17 prints as +0.000000, not -0.000000."""
    return "  ".join(f"{round(v, digits) + 0.0:+.{digits}f}" for v in values)


def format_pose(record):
    return "\n".join([
        f"{record['frame']}:",
        f"  position (m)          {row(record['position'])}",
        f"  quaternion (w,x,y,z)  {row(record['quaternion_wxyz'])}",
        f"  quaternion (x,y,z,w)  {row(record['quaternion_xyzw'])}  (ROS)",
        f"  rpy (rad)             {row(record['rpy'])}",
        f"  rpy (deg)             {row(record['rpy_deg'], DECIMALS // 2)}",
    ])


def limit_warnings(joints, q, degrees=False):
    """One message per joint value outside its limits, in the units it was
    given in (revolute values in degrees with ``degrees``), as the node
    warns about joint states."""
    messages = []
    for joint, value in zip(joints, q):
        if joint.lower <= value <= joint.upper:
            continue
        scale, unit = (1.0, "m") if joint.type != REVOLUTE else \
            ((math.degrees(1.0), "deg") if degrees else (1.0, "rad"))
        messages.append(f"joint {joint.name!r} at {value * scale:.6g} {unit} is "
                        f"outside its limits [{joint.lower * scale:.6g}, "
                        f"{joint.upper * scale:.6g}] {unit}")
    return messages


def overflow(joints, q, poses):
    """What is wrong when one of ``poses`` (``(name, dq)``) is not finite (a
    prismatic value of 1e308), else None."""
    for name, dq in poses:
        if not np.all(np.isfinite(dq)):
            # only a length overflows: sines and cosines of any angle are finite
            lengths = [(abs(v), j.name, v) for j, v in zip(joints, q)
                       if j.type != REVOLUTE]
            culprit = (f"prismatic joint {max(lengths)[1]!r} at "
                       f"{max(lengths)[2]:.6g} m is too far out" if lengths
                       else "the joint values are too large")
            return f"the pose of the {name} overflows (not finite): {culprit}"
    return None
