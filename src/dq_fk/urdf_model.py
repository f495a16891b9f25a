"""Kinematic trees from URDF, in unit dual quaternions.

Each URDF joint contributes ``origin * motion(q)``: the fixed pose of the
joint frame in the parent link (``<origin xyz rpy>``, rotation ``Rz Ry Rx``)
times the motion along or about ``<axis>``. Fixed, revolute, continuous,
prismatic and mimic joints are supported; floating and planar joints are
refused. ``fk`` gives every link's pose in the root link.

The independent variables (``joint_names``) are the movable joints that
mimic no other joint; a mimic joint's value is ``multiplier * q + offset``
of the joint it mimics.

A URDF file may be at most ``MAX_URDF_BYTES`` long, no origin offset beyond
``dh_table.MAX_LENGTH`` metres. Every problem is one ``InputError`` on one
line that starts with the source; what urdf_parser_py would print on stderr
(unknown tags and attributes) is kept in ``urdf_warnings`` instead.
"""

import math
import os
from dataclasses import dataclass

import numpy as np

from . import kernel_codegen
from ._checks import joint_values
from .dh_table import MAX_LENGTH, MIB, has_control, one_line, read_limited
from .dual_quaternion import dq_from_rotation_translation
from .errors import InputError
from .quaternion import quat_from_rpy

FIXED = "fixed"
MOVABLE_TYPES = ("revolute", "continuous", "prismatic")
ROTATING_TYPES = ("revolute", "continuous")
# Real robots' URDFs are well under 1 MB; the cap bounds the time a read
# takes (urdf_parser_py reads about 1 MB/s of joints).
MAX_URDF_BYTES = 8 * MIB


@dataclass(frozen=True)
class TreeJoint:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray          # (8,) pose of the joint frame in the parent
    axis: tuple = (1.0, 0.0, 0.0)
    lower: float = -math.inf
    upper: float = math.inf
    mimic: tuple = None         # (joint mimicked, multiplier, offset)


class KinematicTree:
    """A tree of links joined by URDF joints, evaluated in dual quaternions."""

    def __init__(self, name, links, joints, source="URDF"):
        self.name = name
        self.source = source
        # Evaluation runs parents before children; names keep the file's order.
        self.root, self.joints = _ordered_tree(links, joints, source)
        self.link_names = [self.root] + [j.child for j in self.joints]
        self._link_index = {n: i for i, n in enumerate(self.link_names)}
        self.movable_joints = [j for j in joints if j.type != FIXED]
        self.movable_joint_names = [j.name for j in self.movable_joints]
        self.joint_names = [j.name for j in self.movable_joints if not j.mimic]
        self.joints_by_name = {j.name: j for j in self.joints}
        self._mimic_rows = _mimic_rows(self.movable_joints, self.joint_names,
                                       source)
        self._kernels = {}
        self.urdf_warnings = []

    @classmethod
    def from_urdf_string(cls, xml, source="robot_description",
                         mesh_search_from=None):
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
            tree = cls.from_urdf_robot(robot, source)
        except InputError as error:   # names from the file may hold line breaks
            raise InputError(one_line(str(error))) from None
        tree.urdf_warnings = notes
        return tree

    @classmethod
    def from_file(cls, path, check_meshes=False):
        xml = read_limited(path, MAX_URDF_BYTES, "URDF")
        search = [os.path.dirname(os.path.abspath(path))] if check_meshes else None
        return cls.from_urdf_string(xml, source=str(path),
                                    mesh_search_from=search)

    @classmethod
    def from_urdf_robot(cls, robot, source):
        names = [("robot", robot.name)] + \
            [("link", link.name) for link in robot.links] + \
            [("joint", joint.name) for joint in robot.joints]
        for kind, name in names:
            if not isinstance(name, str) or not name or has_control(name):
                raise InputError(f"{source}: {kind} name {name!r}: expected a "
                                 f"name without control characters or line "
                                 f"breaks")
        joints = [_tree_joint(j, source) for j in robot.joints]
        return cls(robot.name, [link.name for link in robot.links], joints,
                   source)

    @property
    def lower_limits(self):
        return np.array([self.joints_by_name[n].lower for n in self.joint_names])

    @property
    def upper_limits(self):
        return np.array([self.joints_by_name[n].upper for n in self.joint_names])

    def link_index(self, link):
        try:
            return self._link_index[link]
        except KeyError:
            raise InputError(f"{self.source}: no link {link!r}") from None

    def movable_positions(self, q):
        """Values of every movable joint ``(..., m)`` from ``joint_names`` values."""
        q = self.check_configuration(q)
        weights, offsets = self._mimic_rows
        return q @ weights.T + offsets

    def fk(self, q):
        """Every link's pose in the root: ``(links, 8)`` or ``(N, links, 8)``.

        ``q`` holds the values of ``joint_names``.
        """
        return self._evaluate("links", self.movable_positions(q),
                              8 * len(self.link_names))

    def joint_transforms(self, movable_positions):
        """Pose of each movable joint's child in its parent, ``(m, 8)`` / ``(N, m, 8)``.

        Takes the values of every movable joint (``movable_joint_names``),
        mimic joints included, as ``robot_state_publisher`` does.
        """
        return self._evaluate("moving", np.asarray(movable_positions, float),
                              8 * len(self.movable_joints))

    def fixed_transforms(self):
        """``[(joint, dq_parent_child)]`` of every fixed joint."""
        return [(j, j.origin.copy()) for j in self.joints if j.type == FIXED]

    def check_configuration(self, q):
        """``q`` as a float array ``(..., n)`` of ``joint_names`` values."""
        return joint_values(q, self.joint_names)

    def _evaluate(self, output, values, width):
        shape = values.shape[:-1]
        if values.ndim == 1:
            out = np.array(self._kernel(output, "scalar")(*values.tolist()))
        else:
            out = kernel_codegen.run_batch(
                self._kernel(output, "numpy"),
                values.reshape(int(np.prod(shape)), len(self.movable_joints)),
                width)
        return out.reshape(shape + (width // 8, 8))

    def _kernel(self, output, backend):
        key = (output, backend)
        if key not in self._kernels:
            program = kernel_codegen.Program(
                [f"q{i}" for i in range(len(self.movable_joints))])
            variable = {j.name: (1.0, f"q{i}")
                        for i, j in enumerate(self.movable_joints)}
            if output == "links":
                states = {self.root: kernel_codegen.DualQuaternionState(
                    program, [1.0] + [0.0] * 7)}
                for joint in self.joints:
                    state = states[joint.parent].copy()
                    _apply_joint(program, state, joint, variable)
                    states[joint.child] = state
                for link in self.link_names:
                    for value in states[link].components():
                        program.output(value)
            else:
                for joint in self.movable_joints:
                    state = kernel_codegen.DualQuaternionState(
                        program, [1.0] + [0.0] * 7)
                    _apply_joint(program, state, joint, variable)
                    for value in state.components():
                        program.output(value)
            self._kernels[key] = kernel_codegen.render(
                program, f"{output}_{backend}", backend)
        return self._kernels[key]


def _apply_joint(program, state, joint, variable):
    """Right-multiply ``state`` by ``origin * motion(q)`` of ``joint``."""
    state.transform(joint.origin)
    if joint.type == FIXED:
        return
    q = variable[joint.name]
    if joint.type in ROTATING_TYPES:
        half = (1.0, program.materialize(program.scale(q, 0.5)))
        s = program.function("sin", half)
        state.rotate([program.function("cos", half)] +
                     [program.scale(s, u) for u in joint.axis])
    else:
        state.translate([program.scale(q, u) for u in joint.axis])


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


def _ordered_tree(links, joints, source):
    """The root link and the joints in parent-before-child order."""
    names = set(links)
    if len(names) != len(links):
        repeated = sorted({n for n in links if links.count(n) > 1})
        raise InputError(f"{source}: link names repeat: {', '.join(repeated)}")
    joint_names = [j.name for j in joints]
    repeated = sorted({n for n in joint_names if joint_names.count(n) > 1})
    if repeated:
        raise InputError(f"{source}: joint names repeat: {', '.join(repeated)}")
    parent_joint = {}
    for joint in joints:
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in names:
                raise InputError(f"{source}: joint {joint.name!r} names "
                                 f"{role} link {link!r}, which does not exist")
        if joint.child in parent_joint:
            raise InputError(f"{source}: link {joint.child!r} is the child of "
                             f"two joints: {parent_joint[joint.child].name!r} "
                             f"and {joint.name!r}")
        parent_joint[joint.child] = joint
    roots = [n for n in links if n not in parent_joint]
    if not roots:
        raise InputError(f"{source}: no root link: the joints form a cycle")
    if len(roots) > 1:
        raise InputError(f"{source}: more than one root link: "
                         f"{', '.join(roots)} (every link but one needs a "
                         f"parent joint)")
    children = {}
    for joint in joints:
        children.setdefault(joint.parent, []).append(joint)
    ordered, frontier = [], [roots[0]]
    while frontier:
        link = frontier.pop(0)
        for joint in children.get(link, []):
            ordered.append(joint)
            frontier.append(joint.child)
    if len(ordered) != len(joints):
        stranded = sorted(set(parent_joint) - {j.child for j in ordered})
        raise InputError(f"{source}: the joints form a cycle through links "
                         f"{', '.join(stranded)}")
    return roots[0], ordered


def _mimic_rows(movable, independent, source):
    """``(weights (m, n), offsets (m,))``: movable values from independent ones."""
    by_name = {j.name: j for j in movable}
    column = {name: i for i, name in enumerate(independent)}
    weights = np.zeros((len(movable), len(independent)))
    offsets = np.zeros(len(movable))
    for row, joint in enumerate(movable):
        multiplier, offset, seen, current = 1.0, 0.0, [], joint
        while current.mimic:
            seen.append(current.name)
            master, m, o = current.mimic
            if master not in by_name:
                raise InputError(f"{source}: joint {current.name!r} mimics "
                                 f"{master!r}, which is not a movable joint")
            if master in seen:
                raise InputError(f"{source}: mimic joints form a cycle: "
                                 f"{' -> '.join(seen + [master])}")
            # value = multiplier * current + offset, current = m * master + o
            multiplier, offset = multiplier * m, multiplier * o + offset
            current = by_name[master]
        if not (math.isfinite(multiplier) and math.isfinite(offset)):
            raise InputError(f"{source}: joint {joint.name!r}: the mimic "
                             f"multipliers and offsets of its chain overflow")
        weights[row, column[current.name]] = multiplier
        offsets[row] = offset
    return weights, offsets


def resolve_resource(uri, search_from=()):
    """Local path of a URDF resource: ``package://``, ``file://`` or a path.

    ``package://NAME/...`` is found through ROS's package path when it is
    set, else in the folders of ``search_from`` and their parents that hold
    a package.xml naming NAME. Returns None when the package is not found.
    """
    if uri.startswith("file://"):
        return uri[len("file://"):]
    if not uri.startswith("package://"):
        return uri
    package, _, rest = uri[len("package://"):].partition("/")
    for folder in _package_candidates(package, search_from):
        return os.path.join(folder, rest)
    return None


def _package_candidates(package, search_from):
    try:
        import rospkg
        yield rospkg.RosPack().get_path(package)
        return
    except Exception:  # rospkg absent, or the package not on its path
        pass
    for start in search_from:
        folder = os.path.abspath(start)
        while True:
            manifest = os.path.join(folder, "package.xml")
            if os.path.isfile(manifest) and _package_name(manifest) == package:
                yield folder
                return
            parent = os.path.dirname(folder)
            if parent == folder:
                break
            folder = parent


def _package_name(manifest):
    import xml.etree.ElementTree as ElementTree
    try:
        return ElementTree.parse(manifest).getroot().findtext("name")
    except ElementTree.ParseError:
        return None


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
