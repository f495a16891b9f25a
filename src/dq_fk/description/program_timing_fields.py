"""The timing fields of a program file (``trajectory_files``)::

    timing: optimal     # every move as fast as the joint limits allow
    scale: 0.5          # optional, with timing: optimal: slower, 0 to 1
    segments:
      - ...
      - move_linear: {position: [0.9, -0.3, 0.10], speed: max}   # this one
      - move_linear: {position: [0.9, -0.3, 0.35], speed: max, scale: 0.2}

``timing`` is ``given`` (the default: each move's duration or speed) or
``optimal``. A move that goes as fast as the limits allow (``speed: max``,
or any move with ``timing: optimal``) keeps its path and takes the shortest
time from rest to rest within the joints' velocity limits times its
``scale`` and acceleration limits times ``scale^2``: ``scale: 0.5`` takes
exactly twice as long. A move's ``scale`` overrides the program's. Waits
keep their durations. A move's duration or speed under ``timing: optimal``
only sets how densely its path is sampled, so one line switches a program
between its given and its optimal timing. Such a program needs the joints'
acceleration limits (``JointTrajectory.from_file(..., limits=)``).
"""

from ..algebra.errors import InputError
from ..kinematics.program_timing import timing_limits

TIMINGS = ("given", "optimal")
TOP_FIELDS = {"timing", "scale"}
MOVE_FIELDS = {"speed", "scale"}
FASTEST = "max"


def read_program_timing(reader, content):
    """``(optimal, scale)`` of a program's top level: whether every move
    goes as fast as the limits allow, and the scale of their limits."""
    optimal = reader.text(content.get("timing", "given"), "timing", TIMINGS) == "optimal"
    if "scale" in content and not optimal:
        reader.fail("scale", "slows a program with timing: optimal; this one "
                             "has timing: given (give each move a duration or a "
                             "speed, or speed: max and a scale)")
    return optimal, _scale(reader, content, "scale", 1.0)


def read_move_timing(reader, body, where, timing, start=False):
    """``(scale or None, body without speed: max)``: the scale of a move's
    limits if it goes as fast as they allow (``timing``: the program's
    ``(optimal, scale)``); ``start``: the program's first move."""
    fastest = body.get("speed") == FASTEST
    if start and (fastest or "scale" in body):
        reader.fail(where, "the start takes no speed or scale (it is where the "
                           "program starts)")
    if fastest:
        body = {key: value for key, value in body.items() if key != "speed"}
        if "duration" in body:
            reader.fail(where, "give speed: max or a duration, not both")
    optimal, program_scale = timing
    if "scale" in body and not (fastest or optimal):
        reader.fail(f"{where}.scale", "slows a move with speed: max (or a program "
                                      "with timing: optimal); give it one")
    scale = _scale(reader, body, f"{where}.scale", program_scale)
    return (scale if fastest or optimal else None), body


def check_timing_limits(reader, segments, optimal, limits, names):
    """The ``JointLimits`` of ``names`` if a move of ``segments`` goes as
    fast as the limits allow (else None), or the error that names the field
    that asked for it."""
    asking = [s for s in segments if getattr(s, "fastest", None)]
    if not asking:
        return None
    try:
        return timing_limits(limits, names)
    except InputError as error:
        # (a label "segments[3] (move_linear)" is the field segments[3].move_linear)
        field, value = (("timing", "optimal") if optimal else
                        (asking[0].label.replace(" (", ".").rstrip(")") + ".speed", "max"))
        reader.fail(field, f"{value} {error}")


def _scale(reader, content, field, default):
    """``content["scale"]`` (``field`` in the file), or ``default``."""
    if "scale" not in content:
        return default
    value = reader.number(content["scale"], field)
    if not 0 < value <= 1:
        reader.fail(field, f"{value:g} is not in (0, 1]: a scale slows the fastest "
                           f"timing (0.5: half the speed, twice the time)")
    return value


def bounded(reader, body, key, where, bounds, unit, scale=1.0):
    """``body[key]`` (None if absent) times ``scale``, within ``bounds``
    (lowest, highest: after scaling); ``unit`` is the file's."""
    if key not in body:
        return None
    field = f"{where}.{key}"
    value = reader.number(body[key], field)
    if not value > 0:
        reader.fail(field, f"{value:g} is not positive")
    low, high = bounds
    if not low <= value * scale <= high:
        side = "below" if value * scale < low else "above"
        reader.fail(field, f"{value:g} {unit} is {side} the range of a {key}, "
                           f"{low / scale:g} to {high / scale:g} {unit} (a wrong "
                           f"unit?)")
    return value * scale
