"""URDF documents read into ``KinematicTree`` objects.

The reader takes every URDF that urdfdom, the parser of
robot_state_publisher and check_urdf, takes, and reads the XML itself
(``urdf_xml``: text or bytes, any encoding declaration, no entities):

* Kinematics are read as urdfdom reads them, with its defaults, and what it
  refuses there is refused: the robot's name, the links' names, and each
  joint's name, type, parent, child, ``<origin>``, ``<axis>``, ``<limit>``
  (a revolute or prismatic joint needs one, with effort and velocity) and
  ``<mimic>``; ``<safety_controller>``, ``<calibration>`` and
  ``<dynamics>`` must be well-formed; numbers as urdfdom reads them.
* Refused beyond urdfdom, each with what to do: floating and planar joints
  (joint states cannot drive them), a mimic joint whose target is not in the
  file, an axis of length zero, an origin beyond ``files.MAX_LENGTH`` m,
  names with control characters, and what ``KinematicTree`` checks of the
  tree (one root, no cycles, no repeated names).
* Everything else does not affect kinematics and is skipped, as urdfdom
  skips what it cannot read in it: links' visuals, collisions, inertials
  and materials, ``<gazebo>``, ``<transmission>``, any other element. What
  urdfdom or urdf_parser_py would report in it is kept in the tree's
  ``urdf_warnings`` (``urdf_other_elements``).

Every problem is one ``InputError`` on one line that starts with the
source. ``KinematicTree.from_file`` and ``KinematicTree.from_urdf_string``
call ``tree_from_urdf_file`` and ``tree_from_urdf_text`` (registered with
``kinematics.file_readers``); ``read_urdf`` also gives the mesh files the
URDF names (``dq-fk check``).
"""

import math
import os
import sys
from dataclasses import dataclass

import numpy as np

from ..algebra.dual_quaternion import dq_from_rotation_translation
from ..algebra.errors import InputError, has_control, one_line, shown
from ..algebra.quaternion import quat_from_rpy
from ..kinematics import file_readers
from ..kinematics.kinematic_tree import FIXED, MOVABLE_TYPES, KinematicTree, TreeJoint
from . import urdf_other_elements
from .files import MAX_LENGTH, MIB, read_limited
from .urdf_xml import parse_xml, urdf_number, urdf_vector

# Real robots' URDFs are well under 1 MB; the cap bounds the time a read takes.
MAX_URDF_BYTES = 8 * MIB
# A mesh check lists this many missing files, then the count.
LISTED_MESHES = 3

SUPPORTED_TYPES = (FIXED,) + MOVABLE_TYPES
# What each of the joint types urdfdom knows but joint states cannot drive
# is told to do instead (robot_state_publisher 1.15 publishes nothing for a
# floating joint, and a planar one fixed at its origin).
UNSUPPORTED_TYPES = {
    "floating": "joint states cannot move a floating joint, and "
                "robot_state_publisher publishes no transform for it; {cut} "
                "and publish {parent!r} -> {child!r} from the node that knows "
                "that pose (localisation, a simulator, a tracker, "
                "static_transform_publisher), or make it fixed",
    "planar": "joint states cannot move a planar joint (robot_state_publisher "
              "publishes it fixed at its origin); model it as two prismatic "
              "joints and a revolute joint through two extra links, or make "
              "it fixed",
}
# Where a floating joint cuts the URDF: above it only its parent link (a
# world frame) at the root, or the rest of the robot (an arm carrying an
# object or a tool changer) below it.
FLOATING_CUTS = {
    True: "remove the joint and the links above it",
    False: "describe the links from {child!r} down as a robot of their own "
           "(without the joint)",
}
# The optional elements of a joint urdfdom checks: (attributes it needs,
# attributes that must be numbers if given).
_CHECKED_JOINT_ELEMENTS = {
    "limit": (("effort", "velocity"), ("lower", "upper")),
    "safety_controller": (("k_velocity",),
                          ("soft_lower_limit", "soft_upper_limit", "k_position")),
    "calibration": ((), ("rising", "falling")),
    "mimic": (("joint",), ("multiplier", "offset")),
    "dynamics": ((), ("damping", "friction")),
}
_TEXT_ATTRIBUTES = {"joint"}


@dataclass(frozen=True)
class URDFDocument:
    """A URDF read: its tree (with ``urdf_warnings``) and the meshes it names."""
    tree: KinematicTree
    meshes: tuple = ()      # ((link, uri), ...): link by link, visuals then collisions
    folder: str = None      # where a file came from: packages are looked for from there

    def missing_meshes(self, search_from=None):
        """``[(link, uri)]`` of the mesh files that do not exist.

        ``package://`` packages are looked for on ROS's package path, else
        from ``search_from`` (default: the file's folder) upwards.
        """
        if search_from is None:
            search_from = [self.folder] if self.folder else []
        return urdf_other_elements.missing_meshes(self.meshes, search_from)


def read_urdf(data, source="robot_description", folder=None):
    """The ``URDFDocument`` of a URDF given as text or bytes."""
    root = parse_xml(data, source, MAX_URDF_BYTES)
    try:
        return _document(root, source, folder)
    except InputError as error:   # names from the file may hold line breaks
        raise InputError(one_line(str(error))) from None


def read_urdf_file(path):
    """``read_urdf`` of the file at ``path``; ``-`` reads standard input."""
    if path == "-":
        data = sys.stdin.buffer.read(MAX_URDF_BYTES + 1)
        return read_urdf(data, source="<stdin>", folder=os.getcwd())
    return read_urdf(read_limited(path, MAX_URDF_BYTES, "URDF"), source=str(path),
                     folder=os.path.dirname(os.path.abspath(path)))


def tree_from_urdf_text(xml, source="robot_description", mesh_search_from=None):
    """The tree of a URDF document.

    With ``mesh_search_from`` (folders to look for ``package://``
    packages from), a mesh file that does not exist is an error too.
    """
    document = read_urdf(xml, source)
    if mesh_search_from is not None:
        _require_meshes(document, source, mesh_search_from)
    return document.tree


def tree_from_urdf_file(path, check_meshes=False):
    document = read_urdf_file(path)
    if check_meshes:
        _require_meshes(document, str(path))
    return document.tree


def _require_meshes(document, source, search_from=None):
    missing = document.missing_meshes(search_from)
    if missing:
        raise _meshes_error(source, missing)


def _meshes_error(source, missing):
    return InputError(one_line(f"{source}: {describe_missing_meshes(missing)}"))


def describe_missing_meshes(missing):
    """One short line naming the first few of ``[(link, uri)]`` and the count."""
    listed = "; ".join(f"link {link!r}: {uri}" for link, uri in missing[:LISTED_MESHES])
    more = len(missing) - LISTED_MESHES
    tail = f"; and {more} more ({len(missing)} in all)" if more > 0 else ""
    return f"mesh files do not exist: {listed}{tail}"


def report(document, require_meshes=False):
    """``(summary, warnings)`` of a URDF for ``dq-fk check``: one line on its
    tree, and one line per warning, missing mesh files among them (an
    ``InputError`` instead with ``require_meshes``)."""
    tree, missing = document.tree, document.missing_meshes()
    if missing and require_meshes:
        raise _meshes_error(tree.source, missing)
    warnings = [f"warning: {note}" for note in tree.urdf_warnings]
    if missing:
        warnings.append(one_line(f"warning: {tree.source}: "
                                 f"{describe_missing_meshes(missing)} "
                                 f"(--require-meshes makes this an error)"))
    mimic = [j for j in tree.movable_joints if j.mimic]
    summary = (f"{tree.source}: robot {tree.name!r}, root {tree.root!r}: "
               f"{len(tree.link_names)} links, {len(tree.joints)} joints "
               f"({len(tree.joint_names)} independent, {len(mimic)} mimic, "
               f"{len(tree.joints) - len(tree.movable_joints)} fixed)")
    return one_line(summary), warnings


def _document(root, source, folder):
    if root.tag != "robot":
        raise InputError(f"{source}: not a URDF: the root element is "
                         f"<{shown(root.tag)[1:-1]}>, not <robot>")
    name = root.get("name")
    if name is None:
        raise InputError(f"{source}: <robot> has no name")
    _check_name(name, "robot", source, allow_empty=True)
    urdf_other_elements.check_unique_materials(root, source)
    links = []
    for element in root.findall("link"):
        link = element.get("name")
        if link is None:
            raise InputError(f"{source}: a <link> has no name")
        _check_name(link, "link", source)
        links.append(link)
    if not links:
        raise InputError(f"{source}: no <link> (a URDF needs at least one)")
    elements = root.findall("joint")
    children = {child.get("link") for child in (e.find("child") for e in elements)
                if child is not None}
    joints = [_joint(element, source, children) for element in elements]
    names = {joint.name for joint in joints}
    for joint in joints:
        if joint.mimic and joint.mimic[0] not in names:
            raise InputError(f"{source}: joint {joint.name!r} mimics "
                             f"{joint.mimic[0]!r}, which is not a joint of this "
                             f"URDF; name the joint it follows in <mimic "
                             f"joint=...>, add that joint, or remove the <mimic> "
                             f"element (then {joint.name!r} is a joint of its own)")
    tree = KinematicTree(name, links, joints, source)
    tree.urdf_warnings = urdf_other_elements.warnings(root, source)
    return URDFDocument(tree, tuple(urdf_other_elements.meshes(root)), folder)


def _check_name(name, kind, source, allow_empty=False):
    if (not name and not allow_empty) or has_control(name):
        raise InputError(f"{source}: {kind} name {name!r}: expected a name "
                         f"without control characters or line breaks")


def _joint(element, source, children):
    """The ``TreeJoint`` of a ``<joint>``; ``children``: every joint's child link."""
    name = element.get("name")
    if name is None:
        raise InputError(f"{source}: a <joint> has no name")
    _check_name(name, "joint", source)
    where = f"{source}: joint {name!r}"
    pose = origin_pose(element.find("origin"), where)
    parent, child = (_link_of(element, role, where) for role in ("parent", "child"))
    kind = element.get("type")
    if kind is None:
        raise InputError(f"{where}: no type")
    if kind in UNSUPPORTED_TYPES:
        cut = FLOATING_CUTS[parent not in children].format(child=child)
        advice = UNSUPPORTED_TYPES[kind].format(parent=parent, child=child, cut=cut)
        raise InputError(f"{where}: type {kind!r} is not supported: {advice}")
    if kind not in SUPPORTED_TYPES:
        raise InputError(f"{where}: type {shown(kind)} is not a URDF joint "
                         f"type (fixed, revolute, continuous, prismatic; "
                         f"floating and planar are not supported)")
    values = {tag: _checked_element(element.find(tag), where)
              for tag in _CHECKED_JOINT_ELEMENTS}
    if kind == FIXED:
        return TreeJoint(name, kind, parent, child, pose)
    axis = _axis(element.find("axis"), where)
    lower, upper = -math.inf, math.inf
    limit = values["limit"]
    if kind in ("revolute", "prismatic"):
        if limit is None:
            raise InputError(f"{where}: {kind} joint has no <limit>")
        lower, upper = limit.get("lower", 0.0), limit.get("upper", 0.0)
    # velocity="0" is the placeholder of URDFs that state no speed (urdfdom
    # requires the attribute), not a joint that cannot move
    velocity = limit["velocity"] if limit is not None and limit["velocity"] > 0 else math.inf
    mimic = values["mimic"]
    if mimic is not None:
        mimic = (mimic["joint"], mimic.get("multiplier", 1.0), mimic.get("offset", 0.0))
    return TreeJoint(name, kind, parent, child, pose, axis, lower, upper, mimic, velocity)


def _link_of(element, role, where):
    link = element.find(role)
    name = None if link is None else link.get("link")
    if name is None:
        raise InputError(f"{where}: no {role} link (<{role} link=\"...\"/>)")
    return name


def origin_pose(origin, where):
    """The dual quaternion of ``<origin xyz rpy>`` (zero where not given)."""
    values = []
    for key in ("xyz", "rpy"):
        text = None if origin is None else origin.get(key)
        vector = [0.0] * 3 if text is None else urdf_vector(text, 3)
        if vector is None:
            raise InputError(f"{where}: <origin> {key}: expected 3 numbers, "
                             f"got {shown(text)}")
        values.append(np.array(vector))
    xyz, rpy = values
    if np.max(np.abs(xyz)) > MAX_LENGTH:
        raise InputError(f"{where}: origin xyz is beyond {MAX_LENGTH:g} m")
    pose = dq_from_rotation_translation(quat_from_rpy(rpy), xyz)
    pose.flags.writeable = False
    return pose


def _axis(axis, where):
    """The unit axis of a movable joint (urdfdom's default: x)."""
    text = None if axis is None else axis.get("xyz")
    if text is None:
        return (1.0, 0.0, 0.0)
    vector = urdf_vector(text, 3)
    if vector is None:
        raise InputError(f"{where}: <axis> xyz: expected 3 numbers, got {shown(text)}")
    norm = math.sqrt(sum(v * v for v in vector))
    if not math.isfinite(norm) or norm == 0.0:
        raise InputError(f"{where}: axis {vector} has no direction")
    return tuple(v / norm for v in vector)


def _checked_element(element, where):
    """The attributes of one of ``_CHECKED_JOINT_ELEMENTS``, checked as
    urdfdom checks them: ``{name: value}``, or None without the element."""
    if element is None:
        return None
    required, optional = _CHECKED_JOINT_ELEMENTS[element.tag]
    read = {}
    for key in required + optional:
        text = element.get(key)
        if text is None:
            if key in required:
                raise InputError(f"{where}: <{element.tag}> has no {key}")
            continue
        if key in _TEXT_ATTRIBUTES:
            read[key] = text
            continue
        read[key] = urdf_number(text)
        if read[key] is None:
            raise InputError(f"{where}: <{element.tag}> {key}: not a number: "
                             f"{shown(text)}")
    if element.tag == "dynamics" and not read:
        raise InputError(f"{where}: <dynamics> has neither damping nor friction")
    return read


file_readers.register("URDF text", tree_from_urdf_text)
file_readers.register("URDF file", tree_from_urdf_file)
