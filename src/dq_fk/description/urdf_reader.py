"""URDF documents read into ``KinematicTree`` objects.

urdf_parser_py parses the XML; each joint becomes a ``TreeJoint`` whose
origin is the dual quaternion of ``<origin xyz rpy>`` (rotation
``Rz Ry Rx``). A URDF file may be at most ``MAX_URDF_BYTES`` long, no origin
offset beyond ``files.MAX_LENGTH`` metres. Every problem is one
``InputError`` on one line that starts with the source; what urdf_parser_py
would print on stderr (unknown tags and attributes) is kept in the tree's
``urdf_warnings`` instead. ``KinematicTree.from_file`` and
``KinematicTree.from_urdf_string`` call ``tree_from_urdf_file`` and
``tree_from_urdf_text`` (registered with ``kinematics.file_readers``).
"""

import math
import os

import numpy as np

from ..algebra.dual_quaternion import dq_from_rotation_translation
from ..algebra.errors import InputError, has_control, one_line
from ..algebra.quaternion import quat_from_rpy
from ..kinematics import file_readers
from ..kinematics.kinematic_tree import (FIXED, MOVABLE_TYPES, KinematicTree,
                                         TreeJoint)
from .files import MAX_LENGTH, MIB, read_limited
from .resources import resolve_resource

# Real robots' URDFs are well under 1 MB; the cap bounds the time a read
# takes (urdf_parser_py reads about 1 MB/s of joints).
MAX_URDF_BYTES = 8 * MIB


def tree_from_urdf_text(xml, source="robot_description", mesh_search_from=None):
    """The tree of a URDF document.

    With ``mesh_search_from`` (folders to look for ``package://``
    packages from), a mesh file that does not exist is an error too.
    """
    from urdf_parser_py import xml_reflection
    from urdf_parser_py.urdf import URDF
    # urdf_parser_py writes what it skips to stderr, through a module
    # global that its package re-exports: keep those lines instead.
    notes, report = [], (xml_reflection.on_error,
                         xml_reflection.core.on_error)
    xml_reflection.on_error = xml_reflection.core.on_error = notes.append
    try:
        robot = URDF.from_xml_string(xml)
    except Exception as error:  # lxml and urdf_parser_py raise many kinds
        text = one_line(" ".join(str(error).split()))
        raise InputError(f"{source}: not a valid URDF: {text}") from None
    finally:
        xml_reflection.on_error, xml_reflection.core.on_error = report
    try:
        if mesh_search_from is not None:
            missing = missing_meshes(robot, mesh_search_from)
            if missing:
                listed = "; ".join(f"link {link!r}: {uri}"
                                   for link, uri in missing)
                raise InputError(f"{source}: mesh files do not exist: "
                                 f"{listed}")
        tree = tree_from_urdf_robot(robot, source)
    except InputError as error:   # names from the file may hold line breaks
        raise InputError(one_line(str(error))) from None
    tree.urdf_warnings = notes
    return tree


def tree_from_urdf_file(path, check_meshes=False):
    xml = read_limited(path, MAX_URDF_BYTES, "URDF")
    search = [os.path.dirname(os.path.abspath(path))] if check_meshes else None
    return tree_from_urdf_text(xml, source=str(path), mesh_search_from=search)


def tree_from_urdf_robot(robot, source):
    """The tree of a parsed ``urdf_parser_py.urdf.URDF``."""
    names = [("robot", robot.name)] + \
        [("link", link.name) for link in robot.links] + \
        [("joint", joint.name) for joint in robot.joints]
    for kind, name in names:
        if not isinstance(name, str) or not name or has_control(name):
            raise InputError(f"{source}: {kind} name {name!r}: expected a "
                             f"name without control characters or line "
                             f"breaks")
    joints = [_tree_joint(j, source) for j in robot.joints]
    return KinematicTree(robot.name, [link.name for link in robot.links],
                         joints, source)


def _tree_joint(joint, source):
    where = f"{source}: joint {joint.name!r}"
    if joint.type not in MOVABLE_TYPES + (FIXED,):
        raise InputError(f"{where}: type {joint.type!r} is not supported "
                         f"(supported: fixed, {', '.join(MOVABLE_TYPES)})")
    origin = joint.origin
    xyz = list(origin.xyz) if origin is not None and origin.xyz else [0.0] * 3
    rpy = list(origin.rpy) if origin is not None and origin.rpy else [0.0] * 3
    if len(xyz) != 3 or len(rpy) != 3:
        raise InputError(f"{where}: origin needs 3 numbers in xyz and in rpy")
    values = np.array(xyz + rpy, dtype=float)
    if not np.all(np.isfinite(values)):
        raise InputError(f"{where}: origin is not finite")
    if np.max(np.abs(values[:3])) > MAX_LENGTH:
        raise InputError(f"{where}: origin xyz is beyond {MAX_LENGTH:g} m")
    pose = dq_from_rotation_translation(quat_from_rpy(values[3:]), values[:3])
    pose.flags.writeable = False
    axis = (1.0, 0.0, 0.0)
    lower, upper = -math.inf, math.inf
    if joint.type != FIXED:
        if joint.axis is not None:
            axis = np.asarray(joint.axis, dtype=float)
            if axis.shape != (3,):
                raise InputError(f"{where}: axis needs 3 numbers")
            norm = np.linalg.norm(axis)
            if not math.isfinite(norm) or norm == 0.0:
                raise InputError(f"{where}: axis {list(axis)} has no direction")
            axis = tuple((axis / norm).tolist())
        if joint.type != "continuous":
            if joint.limit is None:
                raise InputError(f"{where}: {joint.type} joint has no <limit>")
            lower, upper = float(joint.limit.lower or 0.0), float(joint.limit.upper or 0.0)
            if math.isnan(lower) or math.isnan(upper):
                raise InputError(f"{where}: a limit is not a number")
    mimic = None
    if joint.mimic is not None:
        # (an explicit multiplier="0" is zero, not the default 1)
        multiplier, offset = joint.mimic.multiplier, joint.mimic.offset
        mimic = (joint.mimic.joint,
                 1.0 if multiplier is None else float(multiplier),
                 0.0 if offset is None else float(offset))
        if not (math.isfinite(mimic[1]) and math.isfinite(mimic[2])):
            raise InputError(f"{where}: mimic multiplier and offset must be "
                             f"finite")
    return TreeJoint(joint.name, joint.type, joint.parent, joint.child, pose,
                     axis, lower, upper, mimic)


def missing_meshes(robot, search_from=()):
    """``[(link, uri)]`` of mesh files a parsed URDF names that do not exist."""
    missing = []
    for link in robot.links:
        for element in list(link.visuals) + list(link.collisions):
            filename = getattr(element.geometry, "filename", None)
            if filename is None:
                continue
            path = resolve_resource(filename, search_from)
            if path is None or not os.path.isfile(path):
                missing.append((link.name, filename))
    return missing


file_readers.register("URDF text", tree_from_urdf_text)
file_readers.register("URDF file", tree_from_urdf_file)
