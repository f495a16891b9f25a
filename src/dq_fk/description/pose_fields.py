"""Poses as the YAML files write them: ``position`` with ``rpy`` or
``quaternion_wxyz``, in the file's ``units``, read the same way by programs
(``trajectory_files``) and scenes (``scene_files``)."""

import numpy as np

from ..algebra.errors import shown
from ..algebra.quaternion import quat_from_rpy
from .files import ANGLE_UNITS, LENGTH_UNITS

POSE_FIELDS = {"position", "rpy", "quaternion_wxyz"}
# A quaternion written to four decimals is 1e-4 from unit; it is normalised.
UNIT_QUATERNION_SLACK = 1e-3


def read_pose(reader, body, where, units):
    """``(position (m), rotation quaternion or None)`` of a pose's fields."""
    if "position" not in body:
        reader.fail(f"{where}.position", "missing")
    metres = LENGTH_UNITS[units[1]]
    position = np.array([reader.length(v, f"{where}.position[{i}]", metres) for i, v in
                         enumerate(_list(reader, body["position"], 3, f"{where}.position"))])
    if "rpy" in body and "quaternion_wxyz" in body:
        reader.fail(where, "give rpy or quaternion_wxyz, not both")
    if "rpy" in body:
        rpy = reader.numbers(body["rpy"], f"{where}.rpy", 3)
        return position, quat_from_rpy(np.array(rpy) * ANGLE_UNITS[units[0]])
    if "quaternion_wxyz" in body:
        quaternion = np.array(reader.numbers(body["quaternion_wxyz"],
                                             f"{where}.quaternion_wxyz", 4))
        norm = float(np.linalg.norm(quaternion))
        if abs(norm - 1.0) > UNIT_QUATERNION_SLACK:
            reader.fail(f"{where}.quaternion_wxyz", f"not a unit quaternion (norm "
                                                    f"{norm:.6g})")
        return position, quaternion / norm
    return position, None


def _list(reader, value, count, field):
    if not isinstance(value, list) or len(value) != count:
        reader.fail(field, f"expected a list of {count} numbers, got {shown(value)}")
    return value
