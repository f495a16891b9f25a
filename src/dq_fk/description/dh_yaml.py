"""DH tables in YAML files: reading, checking, and the chain they describe.

The format (see ``config/lirl15_dh.yaml``)::

    robot: lirl15
    convention: standard        # or modified (Craig)
    units: {length: m, angle: rad}   # angle may be deg
    base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}   # optional
    tool: {xyz: [0, 0, 0], rpy: [0, 0, 0]}   # optional
    joints:
      - {name: joint_1, type: revolute, theta_offset: 0, d: 0.45,
         a: 0.15, alpha: -pi/2, lower: -pi, upper: pi}
    named_configurations:       # optional, in the file's units
      zero: [0, 0, 0, 0, 0, 0]

In a table in radians, angles may be written as multiples of pi (``pi/2``,
``-3*pi/4``). Every problem is an ``InputError`` whose message starts with
the file and field, on one line (control characters and line breaks from the
file are escaped, long values shortened). A table may be at most
``MAX_TABLE_BYTES`` long and no length in it beyond ``files.MAX_LENGTH``
metres.

``DHChain.from_yaml`` and ``ModifiedDHChain.from_yaml`` call
``load_dh_table`` (registered with ``kinematics.file_readers``).
"""

import numpy as np

from ..algebra.dual_quaternion import dq_from_rotation_translation
from ..algebra.errors import shown
from ..algebra.quaternion import quat_from_rpy
from ..kinematics import file_readers
from ..kinematics.dh_chain import DHChain, DHJoint, ModifiedDHChain
from ..kinematics.dh_convention import JOINT_TYPES, REVOLUTE
from .files import ANGLE_UNITS, LENGTH_UNITS, MIB, FieldReader, read_yaml

CONVENTIONS = {"standard": DHChain, "modified": ModifiedDHChain}

_TOP_FIELDS = {"robot", "convention", "units", "base", "tool", "joints",
               "named_configurations", "description"}
_JOINT_FIELDS = {"name", "type", "theta_offset", "d", "a", "alpha",
                 "lower", "upper"}
# A DH table is a few kB. PyYAML (pure Python, the only loader that survives
# deep nesting: libyaml's composer recurses in C) reads about 0.25 MB/s of
# dense YAML, so the cap also bounds the time: about 4 s.
MAX_TABLE_BYTES = 1 * MIB


def load_dh_table(path, expected_convention=None):
    """The ``DHChain`` or ``ModifiedDHChain`` that the file at ``path`` describes.

    With ``expected_convention`` set, a file of the other convention is refused.
    """
    reader = FieldReader(path)
    content = reader.mapping(read_yaml(path, MAX_TABLE_BYTES, "DH table"),
                             "top level", _TOP_FIELDS,
                             required=("convention", "units", "joints"))
    convention = reader.text(content["convention"], "convention",
                             tuple(CONVENTIONS))
    if expected_convention and convention != expected_convention:
        reader.fail("convention", f"is {convention!r}; this loader reads "
                                  f"{expected_convention!r} DH tables "
                                  f"(use {CONVENTIONS[convention].__name__})")
    units = reader.mapping(content["units"], "units", {"length", "angle"},
                           required=("length", "angle"))
    metres = LENGTH_UNITS[reader.text(units["length"], "units.length",
                                      tuple(LENGTH_UNITS))]
    radians = ANGLE_UNITS[reader.text(units["angle"], "units.angle",
                                      tuple(ANGLE_UNITS))]
    raw_joints = content["joints"]
    if not isinstance(raw_joints, list) or not raw_joints:
        reader.fail("joints", f"expected a non-empty list, got {shown(raw_joints)}")
    joints = [_joint(reader, raw, f"joints[{i}]", metres, radians)
              for i, raw in enumerate(raw_joints)]
    base = _placement(reader, content.get("base"), "base", metres, radians)
    tool = _placement(reader, content.get("tool"), "tool", metres, radians)
    robot = reader.text(content.get("robot", "robot"), "robot")
    chain = CONVENTIONS[convention](joints, base=base, tool=tool, name=robot,
                                    source=str(path))
    chain.named_configurations = _named(reader, content, joints, metres,
                                        radians)
    return chain


def _joint(reader, raw, field, metres, radians):
    reader.mapping(raw, field, _JOINT_FIELDS, required=sorted(_JOINT_FIELDS))
    name = reader.text(raw["name"], f"{field}.name")
    field = f"{field} ({name})"
    kind = reader.text(raw["type"], f"{field}.type", JOINT_TYPES)
    # "pi/2" means radians, so it is read only from a table in radians.
    pi = radians == 1.0
    angles = {key: reader.number(raw[key], f"{field}.{key}", allow_pi=pi)
              for key in ("theta_offset", "alpha")}
    lengths = {key: reader.length(raw[key], f"{field}.{key}", metres)
               for key in ("d", "a")}
    revolute = kind == REVOLUTE
    limits = {key: reader.number(raw[key], f"{field}.{key}",
                                 allow_pi=pi and revolute)
              for key in ("lower", "upper")}
    if limits["lower"] > limits["upper"]:
        reader.fail(f"{field}.lower", f"{shown(raw['lower'])} is above upper "
                                      f"{shown(raw['upper'])}")
    limit_scale = radians if revolute else metres
    return DHJoint(name=name, type=kind,
                   theta_offset=angles["theta_offset"] * radians,
                   d=lengths["d"], a=lengths["a"],
                   alpha=angles["alpha"] * radians,
                   lower=limits["lower"] * limit_scale,
                   upper=limits["upper"] * limit_scale)


def _placement(reader, raw, field, metres, radians):
    if raw is None:
        return None
    reader.mapping(raw, field, {"xyz", "rpy"}, required=("xyz", "rpy"))
    reader.numbers(raw["xyz"], f"{field}.xyz", 3)
    xyz = np.array([reader.length(v, f"{field}.xyz[{i}]", metres)
                    for i, v in enumerate(raw["xyz"])])
    rpy = np.array(reader.numbers(raw["rpy"], f"{field}.rpy", 3,
                                  allow_pi=radians == 1.0)) * radians
    return dq_from_rotation_translation(quat_from_rpy(rpy), xyz)


def _named(reader, content, joints, metres, radians):
    raw = content.get("named_configurations") or {}
    if not isinstance(raw, dict):
        reader.fail("named_configurations", "expected a mapping of name to list")
    scale = np.array([radians if j.type == REVOLUTE else metres for j in joints])
    return {reader.text(str(name), "named_configurations"): np.array(
                reader.numbers(values, f"named_configurations.{name}",
                               len(joints), allow_pi=radians == 1.0)) * scale
            for name, values in raw.items()}


file_readers.register("DH table", load_dh_table)
