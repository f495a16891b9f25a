"""Trajectory files: joint-space waypoints in YAML or CSV, and programs of
joint and task-space moves in YAML.

YAML (``.yaml``, ``.yml``)::

    joint_names: [joint_1, joint_2]
    units: {angle: deg, length: m}   # angle rad | deg, length m | mm
    interpolation: quintic           # optional: quintic | linear
    waypoints:
      - {time_from_start: 0.0, positions: [0, 0]}
      - {time_from_start: 2.0, positions: [30, -10]}

CSV (``.csv``): ``#`` lines are comments; the header names every column with
its unit in brackets, time first::

    time_from_start [s],joint_1 [deg],slider [mm]
    0.0,0,0
    2.0,30,150

A file may name any subset of the robot's joints, in any order; the
trajectory carries exactly those.

A program (YAML with ``segments`` instead of ``waypoints``) mixes joint and
task-space moves, like a robot program (``kinematics.task_space``)::

    joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]
    units: {angle: deg, length: m}
    interpolation: quintic        # each segment's time law
    tool_frame: tool0             # optional: the URDF link the poses are of
                                  # (a DH table's is its tool, tool0)
    segments:
      - move_joint: {positions: [0, 0, 0, 0, 90, 0]}      # the start
      - move_linear: {position: [0.9, -0.3, 0.35], rpy: [180, 0, 0], duration: 2.5}
      - move_linear: {position: [0.9, -0.3, 0.10], speed: 0.25}
      - wait: {duration: 0.5}
      - move_circular: {via: {position: [0.85, 0.2, 0.35]},
                        position: [0.65, 0.0, 0.35], duration: 4}
      - attach: {object: part, link: tool0}   # carried from here ...
      - detach: {object: part}                # ... to here (no time)

The first segment is a ``move_joint`` without a duration: where the program
starts (``timing``, ``scale`` and ``speed: max``, for moves as fast as the
joint limits allow: ``program_timing_fields``). Every other segment takes a ``duration`` (s, from a millisecond to a
day), or for ``move_linear`` and ``move_circular`` a ``speed`` (the file's
length unit per second, along the path, on average; 1 um/s to 10 m/s). Poses are of the tool (a DH table's tool, or
``tool_frame``) in the robot's base frame: ``position`` in the file's length
unit, the orientation as ``rpy`` (roll, pitch, yaw about the fixed x, y, z
axes, in the angle unit) or ``quaternion_wxyz``; without either the tool
keeps its orientation. A ``via`` takes ``position`` and optionally an
orientation the tool passes through there. A ``move_joint`` may go to a
pose instead of ``positions``, and ``configuration:`` (top level, or on a
move) says which configuration of the arm (``program_configuration_fields``).
The robot's joints that
``joint_names`` leaves out start at zero (or the nearest limit), and the
whole robot is in the trajectory. Every problem is an ``InputError`` whose
message starts with the file, then the field (``waypoints[2].positions
(joint_3)``; a CSV message also gives the line).

``JointTrajectory.from_file`` calls ``read_trajectory`` (registered with
``kinematics.file_readers``).
"""


import csv
import math
import os
import re

import numpy as np

from ..algebra.errors import InputError, listed, shown
from ..kinematics import file_readers, program_events, program_segments, task_space
from ..kinematics.kinematic_tree import KinematicTree
from ..kinematics.trajectory import INTERPOLATIONS, JointTrajectory
from .dh_urdf_names import TOOL_LINK
from .files import (ANGLE_UNITS, LENGTH_UNITS, MIB, FieldReader, read_text,
                    read_yaml)
from .pose_fields import POSE_FIELDS, read_pose
from .program_configuration_fields import FIELD, move_configuration, read_configuration
from .program_timing_fields import (MOVE_FIELDS, TOP_FIELDS, bounded, check_timing_limits,
                                    read_move_timing, read_program_timing)

# The largest trajectory files read, which bounds the time a read takes:
# libyaml, within files.MAX_YAML_NODES, about 0.45 MB/s of waypoints
# (2 MiB: ~26,000 waypoints, ~4.6 s; smaller segments hit the node cap
# first and are refused in ~1.3 s), CSV about 2.5 MB/s (32 MiB: ~1,000,000
# waypoints, ~13 s).
MAX_YAML_BYTES = 2 * MIB
MAX_CSV_BYTES = 32 * MIB

# Joint types of a DH table and of a URDF: which unit table applies.
_UNITS_BY_JOINT_TYPE = {"revolute": ANGLE_UNITS, "continuous": ANGLE_UNITS,
                        "prismatic": LENGTH_UNITS}

# Limits are compared in radians and metres; a waypoint written exactly at a
# limit in other units (90 deg against pi/2 rad) may land an ulp outside it.
LIMIT_SLACK = 1e-9

_TOP_FIELDS = {"joint_names", "units", "interpolation", "waypoints"}
_PROGRAM_FIELDS = {"joint_names", "units", "interpolation", "tool_frame",
                   "segments", FIELD} | TOP_FIELDS
_MOVE = MOVE_FIELDS | {"duration", FIELD}
_SEGMENT_FIELDS = {"move_joint": POSE_FIELDS | {"positions"} | _MOVE,
                   "move_linear": POSE_FIELDS | {"speed"} | _MOVE,
                   "move_circular": POSE_FIELDS | {"via", "speed"} | _MOVE,
                   "wait": {"duration"},
                   "attach": {"object", "link"},
                   "detach": {"object"}}
_WAYPOINT_FIELDS = {"time_from_start", "positions"}
DURATIONS = (task_space.MIN_DURATION, task_space.MAX_DURATION)    # s
SPEEDS = (task_space.MIN_SPEED, task_space.MAX_SPEED)             # m/s
_HEADER_CELL = re.compile(r"^\s*([^\s\[\]]+)\s*\[\s*([^\s\[\]]+)\s*\]\s*$")


def read_trajectory(path, joints, interpolation=None, model=None, limits=None):
    """The ``JointTrajectory`` in a YAML or CSV file, checked against the robot.

    ``joints`` are the robot's commandable joints: objects with ``name``,
    ``type`` (revolute, continuous or prismatic), ``lower`` and ``upper``
    (rad or m), such as ``DHChain.joints``. The file's values are converted
    by joint type and must lie within the limits. ``interpolation``, if
    given, overrides the file's. A program (``segments``) becomes a
    ``SampledTrajectory``; its task-space moves need ``model``, its moves
    as fast as the limits allow (``program_timing_fields``) ``limits``.
    """
    reader = FieldReader(path)
    extension = os.path.splitext(str(path))[1].lower()
    if extension in (".yaml", ".yml"):
        document = read_yaml(reader.path, MAX_YAML_BYTES,
                             "YAML trajectory (write a longer one as CSV)")
        if isinstance(document, dict) and "segments" in document:
            return _read_program(reader, document, joints, interpolation, model, limits)
        columns, units, times, values, in_file = _parse_yaml(reader, document,
                                                             joints)
    elif extension == ".csv":
        columns, units, times, values = _parse_csv(reader, joints)
        in_file = None
    else:
        raise InputError(f"{path}: unknown trajectory format "
                         f"{extension or '(no extension)'!r}; expected "
                         f".yaml, .yml or .csv")
    scales = np.array([_UNITS_BY_JOINT_TYPE[joint.type][unit]
                       for joint, unit in zip(columns, units)])
    trajectory = JointTrajectory([joint.name for joint in columns], times,
                     np.array(values) * scales,
                     interpolation or in_file or "quintic", source=path)
    _check_limits(reader, columns, units, scales, values)
    return trajectory


def _header(reader, content, joints):
    """``(names, robot joints, unit of each, (angle unit, length unit))``."""
    raw_names = content["joint_names"]
    if not isinstance(raw_names, list) or not raw_names:
        reader.fail("joint_names", f"expected a non-empty list, got "
                                   f"{shown(raw_names)}")
    names = [reader.text(n, f"joint_names[{i}]")
             for i, n in enumerate(raw_names)]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:   # (a program's move would give the later value to the first)
        reader.fail("joint_names", f"repeated: {listed(repeated)}")
    columns = _robot_joints(reader, names, joints, "joint_names")
    units = reader.mapping(content["units"], "units", {"angle", "length"},
                           required=("angle", "length"))
    angle = reader.text(units["angle"], "units.angle", tuple(ANGLE_UNITS))
    length = reader.text(units["length"], "units.length", tuple(LENGTH_UNITS))
    column_units = [angle if _UNITS_BY_JOINT_TYPE[j.type] is ANGLE_UNITS
                    else length for j in columns]
    interpolation = content.get("interpolation")
    if interpolation is not None:
        reader.text(interpolation, "interpolation", INTERPOLATIONS)
    return names, columns, column_units, (angle, length)


def _parse_yaml(reader, document, joints):
    content = reader.mapping(document, "top level", _TOP_FIELDS,
                             required=("joint_names", "units", "waypoints"))
    names, columns, column_units, _ = _header(reader, content, joints)
    interpolation = content.get("interpolation")
    waypoints = content["waypoints"]
    if not isinstance(waypoints, list) or not waypoints:
        reader.fail("waypoints", f"expected a non-empty list, got "
                                 f"{shown(waypoints)}")
    times, values = [], []
    for k, raw in enumerate(waypoints):
        field = f"waypoints[{k}]"
        reader.mapping(raw, field, _WAYPOINT_FIELDS,
                       required=sorted(_WAYPOINT_FIELDS))
        times.append(reader.number(raw["time_from_start"],
                                   f"{field}.time_from_start"))
        row = raw["positions"]
        if not isinstance(row, list) or len(row) != len(names):
            reader.fail(f"{field}.positions",
                        f"expected a list of {len(names)} numbers "
                        f"({', '.join(names)}), got {shown(row)}")
        values.append([reader.number(v, f"{field}.positions ({n})")
                       for n, v in zip(names, row)])
    return columns, column_units, times, values, interpolation


def _parse_csv(reader, joints):
    lines = read_text(reader.path, MAX_CSV_BYTES, "CSV trajectory").splitlines()
    rows = []
    for number, line in enumerate(lines, start=1):
        if line.strip() and not line.lstrip().startswith("#"):
            try:
                rows.append((number, next(csv.reader([line]))))
            except csv.Error as error:   # e.g. a cell over the field size limit
                reader.fail(f"line {number}", f"not CSV: {error}")
    if not rows:
        reader.fail("header", "missing: expected a row like "
                              "'time_from_start [s],joint_1 [deg]'")
    header_line, header = rows[0]
    cells = []
    for index, cell in enumerate(header):
        match = _HEADER_CELL.match(cell)
        if not match:
            reader.fail(f"line {header_line}, column {index + 1}",
                        f"{shown(cell.strip())} does not state its unit in "
                        f"brackets, like 'joint_1 [deg]'")
        cells.append(match.groups())
    if cells[0] != ("time_from_start", "s"):
        reader.fail(f"line {header_line}, column 1", f"expected "
                    f"'time_from_start [s]', got {shown(header[0].strip())}")
    if len(cells) < 2:
        reader.fail(f"line {header_line}", "no joint columns")
    names, units = zip(*cells[1:])
    columns = _robot_joints(reader, names, joints, f"line {header_line}")
    for joint, unit in zip(columns, units):
        table = _UNITS_BY_JOINT_TYPE[joint.type]
        if unit not in table:
            reader.fail(f"line {header_line}, {joint.name} [{unit}]",
                        f"{joint.type} joint {joint.name} takes "
                        f"{' or '.join(table)}")
    if len(rows) == 1:
        reader.fail("waypoints", "none after the header")
    times, values = [], []
    for k, (number, row) in enumerate(rows[1:]):
        field = f"line {number}, waypoints[{k}]"
        if len(row) != len(cells):
            reader.fail(field, f"expected {len(cells)} values, got {len(row)}")
        times.append(_csv_number(reader, row[0], f"{field}.time_from_start"))
        values.append([_csv_number(reader, cell, f"{field}.positions ({n})")
                       for n, cell in zip(names, row[1:])])
    return columns, list(units), times, values


def _csv_number(reader, cell, field):
    try:
        value = float(cell)
    except ValueError:
        value = None
    if value is None:
        reader.fail(field, f"expected a number, got {shown(cell.strip())}")
    if not math.isfinite(value):
        reader.fail(field, f"{shown(cell.strip())} is not finite")
    return value


def _robot_joints(reader, names, joints, field):
    """The robot's joint of each name, or an error naming the strangers."""
    robot = {joint.name: joint for joint in joints}
    unknown = [n for n in names if n not in robot]
    if unknown:
        reader.fail(field, f"unknown joint(s) {listed(unknown)}; the "
                           f"robot's joints are {', '.join(robot)}")
    for name in names:
        if robot[name].type not in _UNITS_BY_JOINT_TYPE:
            reader.fail(field, f"joint {name} is {robot[name].type}; only "
                               f"{', '.join(_UNITS_BY_JOINT_TYPE)} joints move")
    return [robot[n] for n in names]


def _check_limits(reader, columns, units, scales, values, rows=None):
    """Each value within its joint's limits; ``rows`` names the rows' fields
    (default ``waypoints[k]``)."""
    for k, row in enumerate(values):
        for joint, unit, scale, value in zip(columns, units, scales, row):
            field = f"{rows[k] if rows else f'waypoints[{k}]'}.positions ({joint.name})"
            if value * scale < joint.lower - LIMIT_SLACK:
                reader.fail(field, f"{value:.10g} {unit} is below the lower "
                                   f"limit {joint.lower / scale:.10g} {unit}")
            if value * scale > joint.upper + LIMIT_SLACK:
                reader.fail(field, f"{value:.10g} {unit} is above the upper "
                                   f"limit {joint.upper / scale:.10g} {unit}")


def _read_program(reader, document, joints, interpolation, model, limits):
    """The ``SampledTrajectory`` of a program of segments."""
    content = reader.mapping(document, "top level", _PROGRAM_FIELDS,
                             required=("joint_names", "units", "segments"))
    names, columns, column_units, units = _header(reader, content, joints)
    link = (reader.text(content["tool_frame"], "tool_frame")
            if "tool_frame" in content else None)
    if link is not None and model is not None and not isinstance(model, KinematicTree):
        if link != TOOL_LINK:
            reader.fail("tool_frame", f"{shown(link)}: with a DH table the poses are "
                                      f"of its tool, {TOOL_LINK} (or leave tool_frame "
                                      f"out); another link needs the URDF")
        link = None
    raw = content["segments"]
    if not isinstance(raw, list) or not raw:
        reader.fail("segments", f"expected a non-empty list, got {shown(raw)}")
    scales = [_UNITS_BY_JOINT_TYPE[j.type][u] for j, u in zip(columns, column_units)]
    timing = read_program_timing(reader, content)
    configuration = read_configuration(reader, content, "")
    segments = [_segment(reader, item, k, columns, column_units, scales, units, timing,
                         configuration) for k, item in enumerate(raw)]
    first = segments[0]
    if not isinstance(first, program_segments.MoveJoint) or first.duration is not None:
        reader.fail("segments[0]", "expected the start: a move_joint without a "
                                   "duration, like {move_joint: {positions: [...]}}")
    for segment in segments[1:]:
        if isinstance(segment, program_segments.MoveJoint) and \
                segment.duration is None and segment.fastest is None:
            reader.fail(segment.label, "duration: missing (only segments[0], the "
                                       "start, has none)")
    limits = check_timing_limits(reader, segments[1:], timing[0], limits,
                                 [j.name for j in joints])
    return task_space.sample_program(
        joints, first if first.target else first.positions, segments[1:],
        interpolation or content.get("interpolation") or "quintic", reader.path,
        model, link, limits=limits)


def _segment(reader, raw, k, columns, column_units, scales, units, timing,
             configuration):
    field = f"segments[{k}]"
    if not isinstance(raw, dict) or len(raw) != 1:
        reader.fail(field, f"expected one of {', '.join(_SEGMENT_FIELDS)} with its "
                           f"fields, like {{move_linear: {{position: [0.9, 0, 0.3], "
                           f"duration: 2}}}}, got {shown(raw)}")
    kind, body = next(iter(raw.items()))
    if kind not in _SEGMENT_FIELDS:
        reader.fail(field, f"{shown(kind)} is not one of {', '.join(_SEGMENT_FIELDS)}")
    where, label = f"{field}.{kind}", f"{field} ({kind})"
    if kind in ("attach", "detach"):
        required = sorted(_SEGMENT_FIELDS[kind])
        body = reader.mapping(body, where, _SEGMENT_FIELDS[kind], required=required)
        names = {key: reader.text(body[key], f"{where}.{key}") for key in required}
        if kind == "attach":
            return program_events.Attach(label, names["object"], names["link"])
        return program_events.Detach(label, names["object"])
    body = reader.mapping(body, where, _SEGMENT_FIELDS[kind])
    fastest = None
    if kind != "wait":
        fastest, body = read_move_timing(reader, body, where, timing, start=k == 0)
    duration = bounded(reader, body, "duration", where, DURATIONS, "s")
    if kind != "wait":
        configuration = move_configuration(read_configuration(
            reader, body, where, turns=kind == "move_joint"), configuration,
            turns=kind == "move_joint")
    if kind == "move_joint" and "positions" not in body and "position" in body:
        return program_segments.MoveJoint(label, {}, duration, fastest,
                                          read_pose(reader, body, where, units),
                                          configuration)   # (a pose: solved in it)
    if kind == "move_joint":
        extra = sorted(set(body) & (POSE_FIELDS | {FIELD}))
        if extra:
            reader.fail(f"{where}.{extra[0]}", "a move_joint to joint values "
                        "(positions) takes no pose or configuration: its joint "
                        "values are both")
        row = reader.numbers(body.get("positions"), f"{where}.positions", len(columns))
        _check_limits(reader, columns, column_units, scales, [row], [where])
        if "speed" in body:
            reader.fail(f"{where}.speed", f"{shown(body['speed'])}: a joint move takes "
                                          f"a duration, or speed: max")
        return program_segments.MoveJoint(label, {j.name: v * scale for j, v, scale
                                                  in zip(columns, row, scales)},
                                          duration, fastest)
    if kind == "wait":
        if duration is None:
            reader.fail(f"{where}.duration", "missing")
        return program_segments.Wait(label, duration)
    speed = bounded(reader, body, "speed", where, SPEEDS, f"{units[1]}/s",
                     LENGTH_UNITS[units[1]])
    if duration is not None and speed is not None or \
            duration is None and speed is None and fastest is None:
        reader.fail(where, "give a duration (s) or a speed, one of them")
    position, rotation = read_pose(reader, body, where, units)
    if kind == "move_linear":
        return program_segments.MoveLinear(label, position, rotation, duration, speed,
                                           fastest, configuration)
    via = reader.mapping(body.get("via"), f"{where}.via", POSE_FIELDS,
                         required=("position",))
    via_position, via_rotation = read_pose(reader, via, f"{where}.via", units)
    return program_segments.MoveCircular(label, via_position, via_rotation, position,
                                         rotation, duration, speed, fastest, configuration)


file_readers.register("trajectory", read_trajectory)
