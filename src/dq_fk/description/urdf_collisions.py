"""A URDF's ``<collision>`` elements read into the collision room's geometry.

Each ``<link>``'s ``<collision>`` elements become ``collision.geometry.Part``s
in the link's frame: the ``<origin>`` (rotation ``Rz Ry Rx`` of its rpy, as
for joints) and the ``<geometry>``: ``<box size>``, ``<cylinder radius
length>``, ``<sphere radius>`` or ``<mesh filename scale>`` (DAE, STL or
OBJ, found through ``package://`` as the other files are). The reader of the
kinematics (``urdf_reader``) skips these elements, as urdfdom does; here
they matter, so a problem in one is an ``InputError`` that names the link,
the element and the field: an unknown shape, a size that is not a positive
number, a mesh file that does not exist or cannot be read.

``collision_links`` names the links that have collision geometry without
reading a mesh; ``read_geometry`` reads it all (the meshes through
``mesh_files``, which needs trimesh).
"""

import os

from ..algebra.errors import InputError, shown
from ..collision.geometry import Box, Cylinder, Part, Sphere
from .mesh_files import read_mesh
from .resources import ResourceResolver
from .urdf_reader import origin_pose
from .urdf_xml import urdf_number, urdf_vector

SHAPES = ("box", "cylinder", "sphere", "mesh")


def collision_elements(root, source):
    """``{link: [(where, <collision> element)]}`` of the links that have any."""
    found = {}
    for link in root.findall("link"):
        name = link.get("name")
        elements = link.findall("collision")
        if elements:
            found[name] = [(f"{source}: link {name!r}: <collision> {k + 1}", element)
                           for k, element in enumerate(elements)]
    return found


def collision_links(root, source):
    """The names of the links with ``<collision>`` elements, in file order."""
    return list(collision_elements(root, source))


def read_geometry(root, source, search_from=()):
    """``{link: [Part]}`` of every link's collision elements."""
    resolver = ResourceResolver(search_from)
    return {link: [_part(element, where, resolver) for where, element in elements]
            for link, elements in collision_elements(root, source).items()}


def _part(element, where, resolver):
    pose = origin_pose(element.find("origin"), where)
    geometry = element.find("geometry")
    shapes = [] if geometry is None else [c for c in geometry if isinstance(c.tag, str)]
    if not shapes:
        raise InputError(f"{where}: no <geometry> shape (expected one of "
                         f"{', '.join(SHAPES)})")
    shape = shapes[0]
    if shape.tag not in SHAPES:
        raise InputError(f"{where}: <geometry>: unknown shape <{shown(shape.tag)[1:-1]}> "
                         f"(expected one of {', '.join(SHAPES)})")
    at = f"{where}: <{shape.tag}>"
    if shape.tag == "box":
        made = Box(_numbers(shape, "size", 3, at), where=at)
    elif shape.tag == "cylinder":
        made = Cylinder(_numbers(shape, "radius", 1, at)[0],
                        _numbers(shape, "length", 1, at)[0], where=at)
    elif shape.tag == "sphere":
        made = Sphere(_numbers(shape, "radius", 1, at)[0], where=at)
    else:
        made = _mesh(shape, at, resolver)
    return Part(made, pose)


def _numbers(element, key, count, where):
    text = element.get(key)
    values = urdf_vector(text, count) if count > 1 else [urdf_number(text)]
    if values is None or None in values:
        raise InputError(f"{where} {key}: expected {count} number(s), got {shown(text)}")
    return values


def _mesh(element, where, resolver):
    uri = element.get("filename")
    if not uri:
        raise InputError(f"{where}: no filename")
    scale = _numbers(element, "scale", 3, where) if element.get("scale") else [1.0] * 3
    if any(not v > 0 for v in scale):
        raise InputError(f"{where} scale: expected 3 positive numbers, got "
                         f"{shown(element.get('scale'))}")
    path = resolver.resolve(uri)
    if path is None or not os.path.isfile(path):
        looked = f" (looked for {path})" if path else " (package not found)"
        raise InputError(f"{where}: mesh file {uri} does not exist{looked}")
    return read_mesh(path, scale, where=f"{where} {uri}",
                     uri=uri if uri.startswith("package://") else None)
