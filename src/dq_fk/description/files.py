"""Reading the project's files, and writing them atomically.

``read_limited`` caps a file's size, so that a huge or endless file is one
error, not a hang; ``read_text`` and ``read_yaml`` build on it, and
``FieldReader`` reads the fields of a parsed file, naming the file and the
field in every ``InputError``. ``atomic_output`` and ``write_atomically``
write so that a reader sees the old file or the new one, never half of one.
"""

import contextlib
import math
import os
import re
import stat
import tempfile

import yaml

from ..algebra.errors import InputError, has_control, listed, one_line, shown

# A number with an exponent and no dot (1e3, 1e-3), which YAML 1.1 (PyYAML,
# rosparam, roslaunch's _name:=value) reads as a string.
EXPONENT_FLOAT = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)[eE][+-]?\d+$")
_PI_MULTIPLE = re.compile(
    r"^\s*([+-])?\s*(\d+(?:\.\d*)?|\.\d+)?\s*\*?\s*pi\s*(?:/\s*(\d+(?:\.\d*)?))?\s*$")

MIB = 2 ** 20
# The units a file may state, as factors to metres and radians.
LENGTH_UNITS = {"m": 1.0, "mm": 1e-3}
ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0}
# No robot is a million kilometres long: a length beyond this (m) is a wrong
# unit or junk, and would overflow forward kinematics long before 1e308.
MAX_LENGTH = 1e9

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
            self.fail(field, f"unknown field(s) {listed(unknown)}; "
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
        elif isinstance(value, str) and EXPONENT_FLOAT.match(value):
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


class _DuplicateKey(yaml.constructor.ConstructorError):
    pass


# libyaml's parser when PyYAML has it (Debian's does): it reads a YAML file
# about three times as fast as PyYAML's own (2 MiB of waypoints: 4 s against
# 14 s). Its composer recurses in C, without Python's recursion limit, so
# a document is first scanned event by event (libyaml's parser does not
# recurse; 0.5 s for 2 MiB) and refused beyond MAX_YAML_DEPTH levels (a
# 100,000-deep one would crash it) or MAX_YAML_NODES values, which bound
# what the construction costs (about 5 s, 300 MB).
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
MAX_YAML_DEPTH = 64
MAX_YAML_NODES = 300_000


class UniqueKeyLoader(_SAFE_LOADER):
    """``yaml.SafeLoader`` that refuses a mapping with a key given twice.

    PyYAML keeps the last value silently, so a DH row with ``d`` twice
    would lose the first. Keys merged in with ``<<`` may still be
    overridden by the mapping's own keys, as YAML says.
    """

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.setdefault(key, key_node)
                except TypeError:      # unhashable: PyYAML's own error follows
                    continue
                if first is not key_node:
                    raise _DuplicateKey(problem=f"key {shown(key)} given twice, "
                                                f"{_where(first, key_node)}",
                                        problem_mark=key_node.start_mark)
        return super().construct_mapping(node, deep)


def _where(first, second):
    """"at lines 3 and 7", or "on line 3 (columns 5 and 40)"."""
    a, b = first.start_mark, second.start_mark
    if a.line == b.line:
        return f"on line {a.line + 1} (columns {a.column + 1} and {b.column + 1})"
    return f"at lines {a.line + 1} and {b.line + 1}"


def read_yaml(path, limit, what):
    """The parsed content of a YAML file, or ``InputError`` naming it.

    Safe loading only (no Python objects), and a key given twice in one
    mapping is an error naming the key and both lines.
    """
    text = read_text(path, limit, what)
    try:
        _check_shape(path, text, what)
        return yaml.load(text, Loader=UniqueKeyLoader)
    except _DuplicateKey as error:
        raise InputError(one_line(f"{path}: {error.problem}")) from None
    except yaml.reader.ReaderError as error:   # a control character
        line = text.count("\n", 0, error.position) + 1
        raise InputError(f"{path}: YAML error at line {line}: character "
                         f"#x{error.character:04x}: {error.reason}") from None
    except yaml.YAMLError as error:
        where = getattr(error, "problem_mark", None)
        line = f" at line {where.line + 1}" if where is not None else ""
        problem = getattr(error, "problem", None) or "invalid YAML"
        raise InputError(one_line(f"{path}: YAML error{line}: {problem}")) from None


def _check_shape(path, text, what):
    """``InputError`` if the YAML ``text`` nests deeper than MAX_YAML_DEPTH or
    holds more than MAX_YAML_NODES values (scalars, lists, mappings)."""
    depth = nodes = 0
    for event in yaml.parse(text, Loader=UniqueKeyLoader):
        if isinstance(event, yaml.NodeEvent):
            nodes += 1
            if nodes > MAX_YAML_NODES:
                raise InputError(f"{path}: too large: over {MAX_YAML_NODES:,} "
                                 f"values, the most a {what} may hold")
        if isinstance(event, yaml.CollectionStartEvent):
            depth += 1
            if depth > MAX_YAML_DEPTH:
                raise InputError(f"{path}: YAML error: nested too deeply (over "
                                 f"{MAX_YAML_DEPTH} levels)")
        elif isinstance(event, yaml.CollectionEndEvent):
            depth -= 1




@contextlib.contextmanager
def atomic_output(path, suffix=".tmp"):
    """A temporary path in ``path``'s folder to write the file to.

    When the block ends without an error the file becomes ``path`` (mode
    644) in one rename; otherwise, Ctrl-C included, it is removed. A folder
    that cannot be made or written is an ``InputError`` naming ``path``.
    """
    folder = os.path.dirname(os.path.abspath(path))
    try:
        os.makedirs(folder, exist_ok=True)
        handle, temporary = tempfile.mkstemp(prefix=".dq-fk-", suffix=suffix,
                                             dir=folder)
        os.close(handle)
    except OSError as error:
        raise InputError(f"{path}: cannot write: {error.strerror}") from None
    try:
        yield temporary
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException as error:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        if isinstance(error, OSError):
            raise InputError(f"{path}: cannot write: "
                             f"{error.strerror or error}") from None
        raise


def write_atomically(path, text):
    """Write ``text`` (UTF-8) to ``path`` through ``atomic_output``."""
    with atomic_output(path) as temporary:
        with open(temporary, "w", encoding="utf-8") as stream:
            stream.write(text)
