"""A robot's collision model from its files: URDF, sphere YAML, SRDF.

``load_collision_model(urdf)`` reads the URDF's kinematics and the links
that have ``<collision>`` elements (their meshes are read when the exact
model first needs them), the spheres (``<robot>_spheres.yaml``) and the
self-collision rules (``<robot>.srdf``), each looked for beside the URDF
and in ``../config`` of its folder unless given. Without a sphere file the
spheres are fitted to the geometry when first needed (seconds per link:
``dq-fk spheres`` writes the file once); without an SRDF only the links no
joint separates, and adjacent links, are skipped (``dq-fk srdf`` writes
one). ``CollisionModel.from_urdf`` calls ``load_collision_model``
(registered with ``kinematics.file_readers``).
"""

import os

from ..collision.model import CollisionModel
from ..collision.self_collision import adjacent_pairs
from ..kinematics import file_readers
from .files import read_limited
from .sphere_files import read_spheres
from .srdf import read_srdf, srdf_rules
from .urdf_collisions import collision_links, read_geometry
from .urdf_reader import MAX_URDF_BYTES, read_urdf
from .urdf_xml import parse_xml


def beside(urdf, name):
    """``name`` beside the URDF, or in ``../config`` of its folder; None if neither."""
    folder = os.path.dirname(os.path.abspath(urdf))
    for candidate in (os.path.join(folder, name),
                      os.path.join(os.path.dirname(folder), "config", name)):
        if os.path.isfile(candidate):
            return candidate
    return None


def load_collision_model(urdf, spheres=None, srdf=None):
    """The ``CollisionModel`` of the URDF file ``urdf``."""
    data = read_limited(urdf, MAX_URDF_BYTES, "URDF")
    document = read_urdf(data, str(urdf), os.path.dirname(os.path.abspath(urdf)))
    name = document.tree.name
    spheres = spheres if spheres is not None else beside(urdf, f"{name}_spheres.yaml")
    srdf = srdf if srdf is not None else beside(urdf, f"{name}.srdf")
    return collision_model(document, data, str(urdf), [document.folder], spheres, srdf)


def collision_model_from_text(xml, source, search_from=(), spheres=None, srdf=None,
                              srdf_text=None, srdf_source="SRDF"):
    """The ``CollisionModel`` of a URDF given as text (``robot_description``);
    the SRDF as a file ``srdf`` or as text (``robot_description_semantic``)."""
    document = read_urdf(xml, source)
    return collision_model(document, xml, source, search_from, spheres, srdf,
                           srdf_text, srdf_source)


def collision_model(document, data, source, search_from, spheres=None, srdf=None,
                    srdf_text=None, srdf_source="SRDF"):
    """The ``CollisionModel`` of a read URDF (``document``, its text ``data``)."""
    tree = document.tree
    root = parse_xml(data, source, MAX_URDF_BYTES)
    links = collision_links(root, source)
    sphere_model = read_spheres(spheres) if spheres else None
    if srdf or srdf_text:
        rules = read_srdf(srdf, set(tree.link_names)) if srdf else \
            srdf_rules(srdf_text, srdf_source, set(tree.link_names))
        disabled = {frozenset((a, b)) for a, b, _ in rules}
    else:
        disabled = adjacent_pairs(tree, links)
    return CollisionModel(tree, links,
                          load_geometry=lambda: read_geometry(root, source, search_from),
                          spheres=sphere_model, disabled=disabled, source=source,
                          spheres_file=spheres)


file_readers.register("collision model", load_collision_model)
