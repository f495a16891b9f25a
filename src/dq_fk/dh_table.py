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
``MAX_TABLE_BYTES`` long and no length in it beyond ``MAX_LENGTH`` metres.

``read_limited`` and ``read_yaml`` are the file reading that the other
readers (trajectories, URDF) share: a size cap, so that a huge or endless
file is one error, not a hang, and every failure one ``InputError``.
"""

import math
import os
import re
import reprlib
import stat
import unicodedata

import numpy as np
import yaml

from .dh import DHChain, DHJoint, JOINT_TYPES, ModifiedDHChain, REVOLUTE
from .dual_quaternion import dq_from_rotation_translation
from .errors import InputError
from .quaternion import quat_from_rpy

CONVENTIONS = {"standard": DHChain, "modified": ModifiedDHChain}
LENGTH_UNITS = {"m": 1.0, "mm": 1e-3}
ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0}

_TOP_FIELDS = {"robot", "convention", "units", "base", "tool", "joints",
               "named_configurations", "description"}
_JOINT_FIELDS = {"name", "type", "theta_offset", "d", "a", "alpha",
                 "lower", "upper"}
_EXPONENT_FLOAT = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)[eE][+-]?\d+$")
_PI_MULTIPLE = re.compile(
    r"^\s*([+-])?\s*(\d+(?:\.\d*)?|\.\d+)?\s*\*?\s*pi\s*(?:/\s*(\d+(?:\.\d*)?))?\s*$")

MIB = 2 ** 20
# A DH table is a few kB. PyYAML (pure Python, the only loader that survives
# deep nesting: libyaml's composer recurses in C) reads about 0.25 MB/s of
# dense YAML, so the cap also bounds the time: about 4 s.
MAX_TABLE_BYTES = 1 * MIB
# No robot is a million kilometres long: a length beyond this (m) is a wrong
# unit or junk, and would overflow forward kinematics long before 1e308.
MAX_LENGTH = 1e9

# Values quoted in messages are shortened: a YAML alias bomb quoted in full
# would take minutes and gigabytes.
_SHOWN = reprlib.Repr()
_SHOWN.maxstring = _SHOWN.maxother = 80
_SHOWN.maxlist = _SHOWN.maxtuple = _SHOWN.maxdict = 8
_SHOWN.maxlevel = 3


def shown(value):
    """``repr(value)``, shortened, for a message."""
    return _SHOWN.repr(value)


def has_control(text):
    """Does ``text`` hold a control character or a line break?"""
    return not text.isprintable() and any(
        unicodedata.category(c) in ("Cc", "Zl", "Zp") for c in text)


def one_line(text):
    """``text`` with control characters and line breaks escaped (``\\n``)."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def read_limited(path, limit, what):
    """The bytes of the file at ``path``, at most ``limit`` of them.

    A larger (or endless, like /dev/zero) file, a directory, or one that
    cannot be read is an ``InputError`` naming ``path``; ``what`` names the
    kind of file in the message about its size.
    """
    too_large = InputError(f"{path}: too large: over {limit / MIB:g} MiB, "
                           f"the most a {what} may be")
    try:
        with open(path, "rb") as stream:
            info = os.fstat(stream.fileno())
            if stat.S_ISREG(info.st_mode) and info.st_size > limit:
                raise too_large
            data = stream.read(limit + 1)
    except OSError as error:
        raise InputError(f"{path}: cannot read: "
                         f"{error.strerror or error}") from None
    if len(data) > limit:
        raise too_large
    return data


class FieldReader:
    """Field access that names the file and the field in every error."""

    def __init__(self, path):
        self.path = str(path)

    def fail(self, field, message):
        raise InputError(one_line(f"{self.path}: {field}: {message}"))

    def mapping(self, value, field, allowed, required=()):
        if not isinstance(value, dict):
            self.fail(field, f"expected a mapping, got {_kind(value)}")
        unknown = sorted(str(k)[:80] for k in value if k not in allowed)
        if unknown:
            self.fail(field, f"unknown field(s) {', '.join(unknown)}; "
                             f"expected {', '.join(sorted(allowed))}")
        for key in required:
            if key not in value:
                self.fail(f"{field}.{key}" if field else key, "missing")
        return value

    def number(self, value, field, allow_pi=False):
        if isinstance(value, bool):
            self.fail(field, f"expected a number, got {value!r}")
        if isinstance(value, int):
            # float() of an int beyond 1.8e308 raises OverflowError
            result = float(value) if abs(value) < 2 ** 1024 else math.inf
        elif isinstance(value, float):
            result = value
        elif isinstance(value, str) and _EXPONENT_FLOAT.match(value):
            # YAML 1.1 reads 1e-3 (no dot) as a string; it is a number.
            result = float(value)
        elif allow_pi and isinstance(value, str) and _PI_MULTIPLE.match(value):
            sign, factor, divisor = _PI_MULTIPLE.match(value).groups()
            if divisor is not None and float(divisor) == 0.0:
                self.fail(field, f"{shown(value)} divides by zero")
            result = (-1.0 if sign == "-" else 1.0) * float(factor or 1) * \
                math.pi / float(divisor or 1)
        else:
            hint = " or a multiple of pi like -pi/2" if allow_pi else ""
            self.fail(field, f"expected a number{hint}, got {shown(value)}")
        if not math.isfinite(result):
            self.fail(field, f"{shown(value)} is not finite")
        return result

    def length(self, value, field, metres):
        """A length in the file's unit ``metres``: in metres, within MAX_LENGTH."""
        result = self.number(value, field) * metres
        if not abs(result) <= MAX_LENGTH:
            self.fail(field, f"{shown(value)} is beyond {MAX_LENGTH:g} m")
        return result

    def text(self, value, field, choices=None):
        if not isinstance(value, str) or not value:
            self.fail(field, f"expected a non-empty string, got {shown(value)}")
        if has_control(value):   # a name is printed, written to URDF, sent to tf
            self.fail(field, f"{shown(value)} holds a control character or "
                             f"a line break")
        if not value.isascii():
            try:
                value.encode("utf-8")
            except UnicodeEncodeError:   # YAML's "\ud800": no character
                self.fail(field, f"{shown(value)} is not valid Unicode text")
        if choices is not None and value not in choices:
            self.fail(field, f"{shown(value)} is not one of {', '.join(choices)}")
        return value

    def numbers(self, value, field, count, allow_pi=False):
        if not isinstance(value, list) or len(value) != count:
            self.fail(field, f"expected a list of {count} numbers, "
                             f"got {shown(value)}")
        return [self.number(v, f"{field}[{i}]", allow_pi)
                for i, v in enumerate(value)]


def _kind(value):
    return "nothing" if value is None else type(value).__name__


def read_text(path, limit, what):
    """The UTF-8 text of the file at ``path`` (see ``read_limited``)."""
    try:
        return read_limited(path, limit, what).decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(f"{path}: not UTF-8 text") from None


def read_yaml(path, limit=MAX_TABLE_BYTES, what="DH table"):
    """The parsed content of a YAML file, or ``InputError`` naming it."""
    text = read_text(path, limit, what)
    try:
        return yaml.safe_load(text)
    except yaml.reader.ReaderError as error:   # a control character
        line = text.count("\n", 0, error.position) + 1
        raise InputError(f"{path}: YAML error at line {line}: character "
                         f"#x{error.character:04x}: {error.reason}") from None
    except yaml.YAMLError as error:
        where = getattr(error, "problem_mark", None)
        line = f" at line {where.line + 1}" if where is not None else ""
        problem = getattr(error, "problem", None) or "invalid YAML"
        raise InputError(one_line(f"{path}: YAML error{line}: {problem}")) from None
    except RecursionError:
        raise InputError(f"{path}: YAML error: nested too deeply") from None


def load_dh_table(path, expected_convention=None):
    """The ``DHChain`` or ``ModifiedDHChain`` that the file at ``path`` describes.

    With ``expected_convention`` set, a file of the other convention is refused.
    """
    reader = FieldReader(path)
    content = reader.mapping(read_yaml(path), "top level", _TOP_FIELDS,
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
