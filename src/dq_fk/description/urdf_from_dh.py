"""A kinematically exact URDF from a DH table, with a mesh per link.

In standard DH, frame i sits on the axis of joint i+1, while a URDF joint
rotates about an axis through its own child frame; one URDF joint per DH
row cannot make every link a DH frame when ``a`` is not zero. So each row
becomes the paper's two factors (eqs. 10-17):

* standard DH: joint ``<name>`` (revolute or prismatic, axis z) from
  ``link_{i-1}`` to ``link_i_hz`` with origin ``Rz(theta_offset) Tz(d)``,
  which with its motion is ``h_z(theta, d)``; then the fixed joint
  ``<name>_hx`` from ``link_i_hz`` to ``link_i`` with origin
  ``Tx(a) Rx(alpha)``, which is ``h_x(a, alpha)``;
* modified DH: the fixed joint ``<name>_hx`` (``h_x(a, alpha)``) from
  ``link_{i-1}`` to ``link_i_hx``, then joint ``<name>`` (``h_z``) to ``link_i``.

Either way ``link_i`` is exactly DH frame i and carries its mesh at identity;
DH frame 0 is ``base_link`` and the tool is ``tool0``. Every origin holds a
single rotation about one axis, so the numbers in the file are exact.
"""

import math
import os
import re
import xml.etree.ElementTree as ElementTree

import numpy as np

from ..algebra.dual_quaternion import IDENTITY, dq_equal, matrix_from_dq, position
from ..algebra.errors import InputError
from ..algebra.quaternion import rpy_from_quat
from ..kinematics.dh_convention import MODIFIED, PRISMATIC
from .dh_urdf_names import BASE_LINK, FIXED_SUFFIX, ROOT_LINK, TOOL_LINK, link_name
from .resources import ResourceResolver

# URDF needs an effort and a velocity limit; a DH table has neither.
DEFAULT_LIMITS = {"revolute": (150.0, 2.5), "prismatic": (1000.0, 0.5)}
# Inertials are estimates: a cylinder of this radius along each link, with
# a mass that grows with its length.
LINK_RADIUS = 0.08
BASE_MASS = 20.0
MASS_PER_METRE = 15.0
MIN_LINK_MASS = 1.0

_COLLADA = "{http://www.collada.org/2005/11/COLLADASchema}"

# The generated URDF must reproduce its DH table to rounding: within
# ROUNDING_FACTOR times what rounding can make of the table's magnitudes
# (angles up to 3e4 rad put 1e-12 between two exact evaluations), and
# never tighter than MIN_TOLERANCE.
MIN_TOLERANCE = 1e-12
ROUNDING_FACTOR = 16
# Beyond this the URDF is of no use: dq-fk check (by default) and the
# transform publisher in DH mode refuse a URDF that disagrees by more.
USABLE_TOLERANCE = 1e-9


def urdf_from_dh(chain, source, mesh_uri=None, search_from=()):
    """URDF text for ``chain``; meshes ``<mesh_uri>/{visual,collision}/<link>.dae``.

    Without ``mesh_uri`` the links carry inertials but no geometry. A mesh
    that cannot be found locally is an ``InputError`` naming the file.
    """
    modified = chain.convention == MODIFIED
    robot = ElementTree.Element("robot", name=chain.name)
    robot.append(ElementTree.Comment(_tree_comment(chain, source, modified)))
    frames = _frames_at_zero(chain)
    placed = not dq_equal(chain.base, IDENTITY, atol=0.0)
    if placed:
        _add_link(robot, ROOT_LINK)
        _add_fixed_joint(robot, f"{BASE_LINK}_joint", ROOT_LINK, BASE_LINK,
                         chain.base)
    resolver = ResourceResolver(search_from)   # (a package looked up once)
    for index in range(chain.dof + 1):
        name = link_name(index)
        visual = _mesh_paths(mesh_uri, name, resolver)
        # KDL (robot_state_publisher) refuses an inertia on the root link.
        inertial = _inertial(frames, index, modified) if index or placed else None
        _add_link(robot, name, visual, inertial)
    for index, joint in enumerate(chain.joints, start=1):
        parent, child = link_name(index - 1), link_name(index)
        middle = f"{child}_{'hx' if modified else 'hz'}"
        _add_link(robot, middle)
        hx = _origin_pose(xyz=(joint.a, 0.0, 0.0), rpy=(joint.alpha, 0.0, 0.0))
        if modified:
            _add_fixed_joint(robot, f"{joint.name}{FIXED_SUFFIX}", parent, middle, hx)
            _add_moving_joint(robot, joint, middle, child)
        else:
            _add_moving_joint(robot, joint, parent, middle)
            _add_fixed_joint(robot, f"{joint.name}{FIXED_SUFFIX}", middle, child, hx)
    _add_link(robot, TOOL_LINK)
    _add_fixed_joint(robot, f"{TOOL_LINK}_joint", link_name(chain.dof),
                     TOOL_LINK, chain.tool)
    ElementTree.indent(robot, space="  ")
    return _yaml_safe_markup('<?xml version="1.0"?>\n'
                             + ElementTree.tostring(robot, encoding="unicode") + "\n")


def generator_tolerance(chain, source):
    """How closely the generated URDF must reproduce ``chain`` (m and rad).

    Rounding grows with the magnitudes: an angle of size A is held to
    ``eps * A``, which moves a frame ``R`` metres out by ``eps * A * R``. So
    the tolerance is ``ROUNDING_FACTOR * eps * (1 + A) * (1 + R)`` for the
    table's largest angle A (offsets, twists, revolute limits) and its reach
    R (lengths, base and tool offsets, prismatic travel). A table whose
    magnitudes put that above ``USABLE_TOLERANCE`` is an ``InputError``
    naming the joint and what to change: its URDF could not be checked, nor
    be used by the node in DH mode.
    """
    angles = [(0.0, None)]
    travels = [(0.0, None)]
    reach = float(np.linalg.norm(position(chain.base)) + np.linalg.norm(position(chain.tool)))
    for joint in chain.joints:
        limits = [abs(v) for v in (joint.lower, joint.upper) if math.isfinite(v)]
        angles += [(abs(joint.theta_offset), joint.name), (abs(joint.alpha), joint.name)]
        if joint.type == PRISMATIC:
            travels.append((max(limits, default=0.0), joint.name))
        else:
            angles.append((max(limits, default=0.0), joint.name))
        reach += abs(joint.a) + abs(joint.d)
    reach += sum(travel for travel, _ in travels)
    angle, angle_joint = max(angles, key=lambda pair: pair[0])
    rounding = ROUNDING_FACTOR * float(np.finfo(float).eps)   # (floats: inf, no warning)
    tolerance = rounding * (1.0 + angle) * (1.0 + reach)
    if tolerance <= USABLE_TOLERANCE:
        return max(MIN_TOLERANCE, tolerance)
    travel, travel_joint = max(travels, key=lambda pair: pair[0])
    largest = USABLE_TOLERANCE / (rounding * (1.0 + reach)) - 1.0
    # the angle weighs more, unless the reach alone is too much
    if largest > 0.0 and angle * (1.0 + reach) >= travel * (1.0 + angle):
        what = (f"joint {angle_joint!r}: an angle of {angle:.3g} rad (limit, "
                f"offset or twist) is too large")
        advice = (f"keep angles within {largest:.2g} rad (a joint that turns "
                  f"without end needs limits of a few turns)")
    else:
        largest = USABLE_TOLERANCE / (rounding * (1.0 + angle)) - 1.0 - (reach - travel)
        what = f"joint {travel_joint!r}: a travel of {travel:.3g} m is too large"
        advice = f"keep it within {max(largest, 0.0):.2g} m"
    raise InputError(
        f"{source}: {what} for an exact URDF: at that size double precision "
        f"rounds the frames by up to {tolerance:.1e} (m, rad), more than the "
        f"{USABLE_TOLERANCE:g} that dq-fk check and the transform publisher "
        f"accept; {advice}")


def _tree_comment(chain, source, modified):
    """The URDF's one comment, which must survive ``rosparam set
    robot_description "$(cat FILE)"``: rosparam reads the value as YAML, so
    a colon before a space or a line end would make the file a mapping and a
    space before ``#`` would cut it short. The wording has neither, nor
    ``--`` (not allowed in an XML comment); the table's file name and
    joint names pass through ``_comment_safe``."""
    rows = ("fixed <name>_hx from link_{i-1} to link_i_hx, origin Tx(a) Rx(alpha) = h_x(a, alpha)\n"
            "      <name> (axis z) from link_i_hx to link_i, origin Rz(theta_offset) Tz(d) = h_z(theta, d)"
            if modified else
            "      <name> (axis z) from link_{i-1} to link_i_hz, origin Rz(theta_offset) Tz(d) = h_z(theta, d)\n"
            "fixed <name>_hx from link_i_hz to link_i, origin Tx(a) Rx(alpha) = h_x(a, alpha)")
    names = ", ".join(j.name for j in chain.joints)
    base = ("" if dq_equal(chain.base, IDENTITY, atol=0.0) else
            f"\n{ROOT_LINK} is the robot's base; the fixed joint {BASE_LINK}_joint places DH frame 0 in it.")
    return (f"\nGenerated by `dq-fk urdf` from {_comment_safe(str(source))} "
            f"({chain.convention} DH); regenerate rather than edit.\n\n"
            f"Kinematic tree. DH frame 0 is {BASE_LINK}; DH frame i is link_i "
            f"(i = 1..{chain.dof}); the tool frame is {TOOL_LINK} (fixed to "
            f"link_{chain.dof}).{base}\n"
            f"Each DH row i with joint <name> ({_comment_safe(names)}) gives two "
            f"URDF joints, the factors of eq. 17,\n{rows}\n"
            f"so link_i is exactly DH frame i and carries its meshes at identity. "
            f"Lengths in metres, angles in radians.\n")


# What the comment must not hold (see _tree_comment), and what the rest of
# the file must not: there a name's ": " or " #" becomes a character reference.
_COMMENT_UNSAFE = re.compile(r":(?=\s|$)|(?<=\s)#|-(?=-)")
_MARKUP_UNSAFE = re.compile(r":(?=\s)|(?<=\s)#")


def _comment_safe(text):
    """``text`` with each character that rosparam or XML would misread in the
    comment replaced by ``?``."""
    return _COMMENT_UNSAFE.sub("?", text)


def _yaml_safe_markup(xml_text):
    """The markup around the comment with ``:`` before a space and ``#`` after
    one written as character references (the same XML, and plain YAML text)."""
    head, start, rest = xml_text.partition("<!--")
    comment, end, tail = rest.partition("-->")

    def escaped(markup):
        return _MARKUP_UNSAFE.sub(lambda m: f"&#{ord(m.group())};", markup)
    return escaped(head) + start + comment + end + escaped(tail)


def _frames_at_zero(chain):
    """4x4 poses of DH frames 0..n and the tool, in DH frame 0, at q = 0."""
    frames = [np.eye(4)]
    accumulated = np.eye(4)
    for link in chain.links(np.zeros(chain.dof)):
        accumulated = accumulated @ matrix_from_dq(link)
        frames.append(accumulated)
    frames.append(accumulated @ matrix_from_dq(chain.tool))
    return frames


def _inertial(frames, index, modified):
    """Mass, centre and inertia of link ``index``: a cylinder between its joints."""
    if index == 0:
        start, end = np.zeros(3), np.array([0.0, 0.0, 0.2])
        mass = BASE_MASS
    else:
        own = np.linalg.inv(frames[index])
        ends = (frames[index], frames[index + 1]) if modified else \
            (frames[index - 1], frames[index])
        start, end = ((own @ m)[:3, 3] for m in ends)
        mass = max(MIN_LINK_MASS, MASS_PER_METRE * np.linalg.norm(end - start))
    span = end - start
    length = float(np.linalg.norm(span))
    u = span / length if length > 1e-9 else np.array([0.0, 0.0, 1.0])
    axial = 0.5 * mass * LINK_RADIUS ** 2
    across = mass * (3 * LINK_RADIUS ** 2 + length ** 2) / 12.0
    inertia = across * (np.eye(3) - np.outer(u, u)) + axial * np.outer(u, u)
    return mass, 0.5 * (start + end), inertia


def _mesh_paths(mesh_uri, link, resolver):
    if mesh_uri is None:
        return None
    paths = {}
    for kind in ("visual", "collision"):
        uri = f"{mesh_uri.rstrip('/')}/{kind}/{link}.dae"
        local = resolver.resolve(uri)
        if local is None or not os.path.isfile(local):
            where = f" (looked for {local})" if local else " (package not found)"
            raise InputError(f"{uri}: {kind} mesh of {link} does not exist{where}")
        paths[kind] = (uri, local)
    return paths


def _mesh_colour(path):
    """The first diffuse colour of a COLLADA file, for the URDF material."""
    try:
        root = ElementTree.parse(path).getroot()
    except (ElementTree.ParseError, OSError) as error:
        raise InputError(f"{path}: not a readable COLLADA file: {error}") from None
    colour = root.find(f".//{_COLLADA}diffuse/{_COLLADA}color")
    if colour is None or not colour.text:
        return None
    return " ".join(f"{float(v):g}" for v in colour.text.split()[:3]) + " 1"


def _add_link(robot, name, meshes=None, inertial=None):
    link = ElementTree.SubElement(robot, "link", name=name)
    if inertial is not None:
        mass, centre, inertia = inertial
        element = ElementTree.SubElement(link, "inertial")
        ElementTree.SubElement(element, "origin", rpy="0 0 0", xyz=" ".join(
            _estimate(v) for v in centre))
        ElementTree.SubElement(element, "mass", value=_estimate(mass))
        ElementTree.SubElement(element, "inertia", **{
            f"i{a}{b}": _estimate(inertia[i, j]) for (i, a), (j, b) in
            [((0, "x"), (0, "x")), ((0, "x"), (1, "y")), ((0, "x"), (2, "z")),
             ((1, "y"), (1, "y")), ((1, "y"), (2, "z")), ((2, "z"), (2, "z"))]})
    if meshes:
        for kind in ("visual", "collision"):
            uri, local = meshes[kind]
            element = ElementTree.SubElement(link, kind)
            ElementTree.SubElement(element, "origin", xyz="0 0 0", rpy="0 0 0")
            geometry = ElementTree.SubElement(element, "geometry")
            ElementTree.SubElement(geometry, "mesh", filename=uri)
            colour = _mesh_colour(local) if kind == "visual" else None
            if colour:
                material = ElementTree.SubElement(element, "material",
                                                  name=f"{name}_colour")
                ElementTree.SubElement(material, "color", rgba=colour)


def _origin_pose(xyz, rpy):
    return {"xyz": _numbers(xyz), "rpy": _numbers(rpy)}


def _add_fixed_joint(robot, name, parent, child, pose):
    joint = ElementTree.SubElement(robot, "joint", name=name, type="fixed")
    ElementTree.SubElement(joint, "parent", link=parent)
    ElementTree.SubElement(joint, "child", link=child)
    if not isinstance(pose, dict):
        pose = _origin_pose(position(pose), rpy_from_quat(pose[:4]))
    ElementTree.SubElement(joint, "origin", **pose)


def _add_moving_joint(robot, joint, parent, child):
    kind = "prismatic" if joint.type == PRISMATIC else "revolute"
    element = ElementTree.SubElement(robot, "joint", name=joint.name, type=kind)
    ElementTree.SubElement(element, "parent", link=parent)
    ElementTree.SubElement(element, "child", link=child)
    ElementTree.SubElement(element, "origin", **_origin_pose(
        (0.0, 0.0, joint.d), (0.0, 0.0, joint.theta_offset)))
    ElementTree.SubElement(element, "axis", xyz="0 0 1")
    effort, velocity = DEFAULT_LIMITS[kind]
    lower, upper = joint.lower, joint.upper
    if not (math.isfinite(lower) and math.isfinite(upper)):
        raise InputError(f"joint {joint.name!r}: a URDF {kind} joint needs "
                         f"finite limits")
    ElementTree.SubElement(element, "limit", lower=_number(lower),
                           upper=_number(upper), effort=_number(effort),
                           velocity=_number(velocity))


def _number(value):
    value = float(value)
    return "0" if value == 0.0 else repr(value)


def _estimate(value):
    """An estimate to 4 significant digits, rounding noise to zero."""
    return "0" if abs(value) < 1e-12 else f"{value:.4g}"


def _numbers(values):
    return " ".join(_number(v) for v in values)
