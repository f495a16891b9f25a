"""The elements of a URDF that do not affect kinematics: warnings, and meshes.

``urdf_reader`` reads the kinematics and skips the rest: links' visuals,
collisions, inertials and materials, materials at the top level,
``<transmission>``, ``<gazebo>`` and anything else. urdfdom skips what it
cannot read in these (robot_state_publisher logs an error and goes on);
urdf_parser_py refuses some of it (a ``<texture>`` without ``filename``, a
``<transmission>`` without a type). ``warnings`` lists those problems, one
line each, at most ``MAX_WARNINGS``; elements that are well-formed are
skipped in silence, whatever they are (``<gazebo>`` is no problem).

The one problem here that urdfdom refuses, two top-level materials of one
name, is refused (``check_unique_materials``), so that a URDF
robot_state_publisher refuses is refused here too.
"""

import os

from ..algebra.errors import InputError, shown
from .resources import ResourceResolver
from .urdf_xml import urdf_number, urdf_vector

# Beyond this many warnings, the rest are counted in one line.
MAX_WARNINGS = 10
SKIPPED = "(skipped: it does not affect kinematics)"
# urdfdom's geometries: (attributes each needs, and how many numbers each holds).
_GEOMETRIES = {"box": {"size": 3}, "cylinder": {"radius": 1, "length": 1},
               "sphere": {"radius": 1}, "mesh": {"filename": None}}
_INERTIA = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def check_unique_materials(root, source):
    """Refuse two top-level materials of one name, as urdfdom does."""
    seen = set()
    for material in root.findall("material"):
        name = material.get("name")
        if name is not None and name in seen:
            raise InputError(f"{source}: material {name!r} is defined twice at "
                             f"the top level")
        seen.add(name)


def warnings(root, source):
    """One line for each problem in what the reader skips, at most ``MAX_WARNINGS``."""
    found = []
    defined = _defined_materials(root)
    for material in root.findall("material"):
        found += _material(material, "", defined, top_level=True)
    for link in root.findall("link"):
        where = f"link {link.get('name')!r}: "
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                found += _visual_or_collision(element, where + f"<{tag}>", defined)
        for inertial in link.findall("inertial"):
            found += _inertial(inertial, where + "<inertial>")
    for transmission in root.findall("transmission"):
        found += _transmission(transmission)
    lines = [f"{source}: {problem} {SKIPPED}" for problem in found]
    if len(lines) > MAX_WARNINGS:
        more = len(lines) - (MAX_WARNINGS - 1)
        lines = lines[:MAX_WARNINGS - 1] + [
            f"{source}: and {more} more problems in elements that do not "
            f"affect kinematics (skipped)"]
    return lines


def meshes(root):
    """``[(link, uri)]`` of the mesh files the links' visuals and collisions name."""
    found = []
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for mesh in link.findall(f"{tag}/geometry/mesh"):
                if mesh.get("filename"):
                    found.append((link.get("name"), mesh.get("filename")))
    return found


def missing_meshes(mesh_files, search_from=()):
    """The ``(link, uri)`` of ``mesh_files`` whose file does not exist."""
    resolver = ResourceResolver(search_from)
    missing = []
    for link, uri in mesh_files:
        path = resolver.resolve(uri)
        if path is None or not os.path.isfile(path):
            missing.append((link, uri))
    return missing


def _defined_materials(root):
    """Names of the materials given a colour or a texture, anywhere."""
    names = set()
    for material in root.iter("material"):
        if material.find("color") is not None or material.find("texture") is not None:
            names.add(material.get("name"))
    return names


def _material(material, where, defined, top_level=False):
    name = material.get("name")
    if name is None:
        return [f"{where}a <material> has no name"]
    where = f"{where}material {name!r}: "
    found = []
    color, texture = material.find("color"), material.find("texture")
    if color is not None:
        values = urdf_vector(color.get("rgba"), 4)
        if values is None or not all(0.0 <= v <= 1.0 for v in values):
            found.append(f"{where}<color> rgba: expected 4 numbers from 0 to 1, "
                         f"{_got(color.get('rgba'))}")
    if texture is not None and texture.get("filename") is None:
        found.append(f"{where}<texture> has no filename")
    if color is None and texture is None and (top_level or name not in defined):
        found.append(f"{where}neither a colour nor a texture"
                     + ("" if top_level else ", and not defined elsewhere"))
    return found


def _visual_or_collision(element, where, defined):
    found = _origin(element.find("origin"), where)
    geometry = element.find("geometry")
    shapes = [] if geometry is None else [c for c in geometry if isinstance(c.tag, str)]
    if geometry is None:
        found.append(f"{where} has no <geometry>")
    elif not shapes:
        found.append(f"{where} <geometry> is empty")
    elif shapes[0].tag not in _GEOMETRIES:
        found.append(f"{where} <geometry>: unknown shape <{shown(shapes[0].tag)[1:-1]}>")
    else:
        shape = shapes[0]
        for key, size in _GEOMETRIES[shape.tag].items():
            text = shape.get(key)
            if text is None or size is not None and urdf_vector(text, size) is None:
                found.append(f"{where} <{shape.tag}> {key}: expected "
                             f"{_expected(size)}, {_got(text)}")
        scale = shape.get("scale")
        if shape.tag == "mesh" and scale is not None and urdf_vector(scale, 3) is None:
            found.append(f"{where} <mesh> scale: expected 3 numbers, {_got(scale)}")
    material = element.find("material") if element.tag == "visual" else None
    if material is not None:
        found += _material(material, f"{where}: ", defined)
    return found


def _inertial(inertial, where):
    found = _origin(inertial.find("origin"), where)
    mass, inertia = inertial.find("mass"), inertial.find("inertia")
    if mass is None or urdf_number(mass.get("value")) is None:
        got = None if mass is None else mass.get("value")
        found.append(f"{where} <mass> value: expected a number, {_got(got)}")
    if inertia is None:
        found.append(f"{where} has no <inertia>")
    else:
        for key in _INERTIA:
            if urdf_number(inertia.get(key)) is None:
                found.append(f"{where} <inertia> {key}: expected a number, "
                             f"{_got(inertia.get(key))}")
    return found


def _transmission(transmission):
    name = transmission.get("name")
    where = "a <transmission>" if name is None else f"transmission {name!r}"
    found = [] if name is not None else [f"{where} has no name"]
    typed = transmission.get("type") or (transmission.findtext("type") or "").strip()
    if not typed:
        found.append(f"{where} has no type")
    return found


def _origin(origin, where):
    if origin is None:
        return []
    return [f"{where} <origin> {key}: expected 3 numbers, {_got(origin.get(key))}"
            for key in ("xyz", "rpy")
            if origin.get(key) is not None and urdf_vector(origin.get(key), 3) is None]


def _expected(size):
    return "a file name" if size is None else ("a number" if size == 1 else
                                               f"{size} numbers")


def _got(text):
    return "but it is missing" if text is None else f"got {shown(text)}"
