"""MoveIt-style joint limits files (``config/lirl15_joint_limits.yaml``)::

    joint_limits:
      joint_1:
        has_velocity_limits: true
        max_velocity: 2.0            # rad/s (m/s for a prismatic joint)
        has_acceleration_limits: true
        max_acceleration: 4.0        # rad/s^2
        has_jerk_limits: false       # optional, with max_jerk
        max_jerk: 0.0

A MoveIt config package's ``joint_limits.yaml`` reads unchanged: its
``has_position_limits`` / ``min_position`` / ``max_position`` override the
URDF's positions, ``has_effort_limits`` / ``max_effort`` and the top-level
``default_velocity_scaling_factor`` / ``default_acceleration_scaling_factor``
are read and not used. A limit counts only where its ``has_..._limits`` is
true, as in MoveIt. Values are radians and metres (MoveIt's files have no
units). Every problem is an ``InputError`` naming the file and the field.

``limits_for(given, robot, joints, near)``: the limits of the command line
and the nodes: the file given, or ``<robot>_joint_limits.yaml`` found
beside one of the files ``near`` (the model, the program) or in
``../config`` of its folder, as the collision files are found.
"""

import os

from ..kinematics.joint_limits import JointLimits
from .collision_files import beside
from .files import MIB, FieldReader, read_yaml

MAX_LIMITS_BYTES = 1 * MIB
_TOP = {"joint_limits", "default_velocity_scaling_factor",
        "default_acceleration_scaling_factor", "cartesian_limits"}
# has_<kind>_limits: (the value fields, what they override in JointLimits)
_KINDS = {"velocity": (("max_velocity",), ("velocity",)),
          "acceleration": (("max_acceleration",), ("acceleration",)),
          "jerk": (("max_jerk",), ("jerk",)),
          "position": (("min_position", "max_position"), ("lower", "upper")),
          "effort": (("max_effort",), ())}
_FIELDS = {f"has_{kind}_limits" for kind in _KINDS} | \
    {name for values, _ in _KINDS.values() for name in values} | {"angle_wraparound"}


def read_joint_limits(path, joints):
    """The ``JointLimits`` of the robot's ``joints`` (``tree.commanded_joints``,
    ``chain.joints``), the file at ``path`` overriding the model's."""
    reader = FieldReader(path)
    document = reader.mapping(read_yaml(reader.path, MAX_LIMITS_BYTES, "joint limits file"),
                              "top level", _TOP, required=("joint_limits",))
    given = document["joint_limits"]
    entries = reader.mapping(given, "joint_limits", set(given) if isinstance(given, dict)
                             else set())
    overrides = {}
    for name, entry in entries.items():
        field = f"joint_limits.{reader.text(name, 'joint_limits (a joint name)')}"
        reader.mapping(entry, field, _FIELDS)
        values = {}
        for kind, (fields, keys) in _KINDS.items():
            flag = entry.get(f"has_{kind}_limits", False)
            if not isinstance(flag, bool):
                reader.fail(f"{field}.has_{kind}_limits", f"expected true or false, "
                                                          f"got {flag!r}")
            if not flag:
                continue
            for value_field, key in zip(fields, keys or (None,) * len(fields)):
                if value_field not in entry:
                    reader.fail(f"{field}.{value_field}", f"missing (has_{kind}_limits "
                                                          f"is true)")
                value = reader.number(entry[value_field], f"{field}.{value_field}")
                if kind != "position" and not value > 0:
                    reader.fail(f"{field}.{value_field}", f"{value!r} is not positive")
                if key is not None:
                    values[key] = value
        overrides[name] = values
    return JointLimits.of(joints, overrides, reader.path)


def limits_for(given, robot, joints, near=()):
    """The ``JointLimits`` of ``joints`` from the file ``given``, else from
    ``<robot>_joint_limits.yaml`` beside a file of ``near`` or in
    ``../config`` of its folder (a program in ``config/trajectories``:
    ``config``); None if no file is given or found."""
    name = f"{robot}_joint_limits.yaml"
    for path in near:
        folder = os.path.dirname(os.path.abspath(path))
        given = given or beside(path, name) or beside(folder, name)
    return read_joint_limits(given, joints) if given else None
