"""The nodes' parameters: read with their type checked, and file paths found.

A parameter of the wrong type (``print_rate:=abc``), out of its range, or a
file parameter whose file is not there, is an ``InputError`` whose one line
names the parameter by its full name, so the node stops with that line and
no traceback.

A file parameter (``~dh_file``, ``~trajectory``) may be absolute, a
``package://`` URL, or relative: to the node's working directory (a shell's,
under ``rosrun``), else to this package's folder. Under ``roslaunch`` a
node's working directory is ``~/.ros``, so ``trajectory:=config/...`` finds
the file in the package. When no candidate exists, the message lists every
place looked in.
"""

import math
import os

import rospy

from ..algebra.errors import InputError, shown
from ..description.files import EXPONENT_FLOAT
from ..description.resources import resolve_resource

# Relative file parameters are looked for in this package too.
PACKAGE = "lirl15"

_EXPECTED = {float: "a number", int: "an integer", bool: "true or false", str: "a string",
             list: "a list"}


def read_parameter(name, default, kind, minimum=None, above=None, choices=None,
                   maximum=None):
    """The value of parameter ``name`` (``~x`` private), or ``default``.

    ``kind`` is float, int, bool, str or list. An int is a float; a bool is
    neither a number nor an integer (YAML's ``true`` would be 1); a number
    may come as a string with an exponent (``1e3``, which YAML 1.1 reads as
    a string). ``minimum`` and ``above`` bound a number from below (``>=`` and
    ``>``), ``maximum`` from above (``<=``); ``choices`` lists the strings
    allowed. Raises ``InputError`` naming the parameter.
    """
    value = rospy.get_param(name, default)
    where = rospy.resolve_name(name)
    if kind in (float, int) and isinstance(value, str) and EXPONENT_FLOAT.match(value) \
            and math.isfinite(float(value)):
        value = float(value)   # _rate:=1e3 comes as the string '1e3' (YAML 1.1)
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    elif kind is int and isinstance(value, float) and value.is_integer():
        value = int(value)
    wrong_type = not isinstance(value, kind) or (kind is not bool and isinstance(value, bool))
    bounds = _bounds(minimum, above, maximum)
    if wrong_type or (kind is float and not math.isfinite(value)):
        raise InputError(f"parameter {where} must be {_EXPECTED[kind]}{bounds}, "
                         f"got {shown(value)}")
    if (minimum is not None and value < minimum) or (above is not None and value <= above) \
            or (maximum is not None and value > maximum):
        raise InputError(f"parameter {where} must be {_EXPECTED[kind]}{bounds}, "
                         f"got {shown(value)}")
    if choices is not None and value not in choices:
        allowed = ", ".join(repr(c) for c in choices)
        raise InputError(f"parameter {where} must be one of {allowed}, got {shown(value)}")
    return value


def _bounds(minimum, above, maximum=None):
    low = f" >= {minimum:g}" if minimum is not None else \
        f" > {above:g}" if above is not None else ""
    return low + (f"{' and' if low else ''} <= {maximum:g}" if maximum is not None else "")


def file_parameter(name, path):
    """The local path of the file that parameter ``name`` (value ``path``) names.

    Raises ``InputError`` ("cannot read", the places looked in and the
    parameter) when there is no such file.
    """
    where = rospy.resolve_name(name)
    if path.startswith(("package://", "file://")):
        resolved = resolve_resource(path)
        if resolved is None:
            package = path[len("package://"):].partition("/")[0]
            raise InputError(f"{path}: cannot read: package {package!r} not found on "
                             f"ROS_PACKAGE_PATH (parameter {where})")
        candidates = [resolved]
    elif os.path.isabs(path):
        candidates = [path]
    else:
        candidates = [os.path.abspath(path)]
        in_package = resolve_resource(f"package://{PACKAGE}/{path}")
        if in_package is not None and os.path.abspath(in_package) not in candidates:
            candidates.append(os.path.abspath(in_package))
    for candidate in candidates:
        if os.path.exists(candidate):
            return candidate
    raise InputError(f"{path}: cannot read: no such file (looked for "
                     f"{' and '.join(candidates)}; parameter {where})")
