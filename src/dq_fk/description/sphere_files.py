"""The fast model's spheres as YAML a person can edit (``config/lirl15_spheres.yaml``).

::

    robot: lirl15
    units: {length: m}              # m | mm
    excess: {link_1: 0.02}          # optional: how far each link's spheres
                                    # reach beyond its surface, as made (m)
    collision_spheres:              # keyed by link; centres in the link's frame
      link_1:
        - {center: [0.0, 0.05, 0.0], radius: 0.08}

Centres are written to a micrometre and radii rounded up by what that
rounding can move a centre, so that the spheres read back still enclose
the geometry. Every problem is an ``InputError`` naming the file and the
field (``collision_spheres.link_1[3].radius``).
"""

import math

from ..algebra.errors import InputError
from ..collision.spheres import SphereModel
from .files import LENGTH_UNITS, MIB, FieldReader, read_yaml, write_atomically

MAX_SPHERE_BYTES = 8 * MIB
DECIMALS = 6
_FIELDS = {"robot", "units", "excess", "collision_spheres"}


def read_spheres(path):
    """The ``SphereModel`` of a sphere file."""
    reader = FieldReader(path)
    document = reader.mapping(read_yaml(reader.path, MAX_SPHERE_BYTES, "sphere file"),
                              "top level", _FIELDS, required=("collision_spheres",))
    metres = 1.0
    if "units" in document:
        units = reader.mapping(document["units"], "units", {"length"}, ("length",))
        metres = LENGTH_UNITS[reader.text(units["length"], "units.length",
                                          tuple(LENGTH_UNITS))]
    given = document["collision_spheres"]
    links = reader.mapping(given, "collision_spheres",
                           set(given) if isinstance(given, dict) else set())
    spheres = {}
    for name, rows in links.items():
        field = f"collision_spheres.{reader.text(name, 'collision_spheres (a link name)')}"
        if not isinstance(rows, list):
            reader.fail(field, "expected a list of {center: [x, y, z], radius: r}")
        centres, radii = [], []
        for k, row in enumerate(rows):
            at = f"{field}[{k}]"
            reader.mapping(row, at, {"center", "radius"}, ("center", "radius"))
            centres.append([reader.length(v, f"{at}.center[{i}]", metres) for i, v in
                            enumerate(reader.numbers(row["center"], f"{at}.center", 3))])
            radius = reader.length(row["radius"], f"{at}.radius", metres)
            if not radius > 0:
                reader.fail(f"{at}.radius", f"{row['radius']!r} is not positive")
            radii.append(radius)
        spheres[name] = (centres, radii)
    excess = {}
    if document.get("excess") is not None:
        stated = reader.mapping(document["excess"], "excess", set(spheres))
        excess = {name: reader.length(v, f"excess.{name}", 1.0) for name, v in stated.items()}
    try:
        return SphereModel(spheres, excess, source=reader.path)
    except InputError as error:
        raise InputError(str(error)) from None


def spheres_text(model, robot, note=""):
    """The YAML of a ``SphereModel`` (``note``: comment lines at the top)."""
    scale = 10.0 ** DECIMALS
    slack = math.sqrt(3) / 2 / scale     # the most the rounding moves a centre
    lines = [f"# {line}".rstrip() for line in note.splitlines()]
    lines += [f"robot: {robot}", "units: {length: m}"]
    if model.excess:
        lines.append("excess: {" + ", ".join(f"{name}: {value:.4f}" for name, value
                                              in model.excess.items()) + "}")
    lines.append("collision_spheres:")
    for name, (centres, radii) in model.links.items():
        lines.append(f"  {name}:")
        for centre, radius in zip(centres, radii):
            rounded = math.ceil((radius + slack) * scale) / scale
            xyz = ", ".join(f"{round(v, DECIMALS) + 0.0:.{DECIMALS}f}" for v in centre)
            lines.append(f"    - {{center: [{xyz}], radius: {rounded:.{DECIMALS}f}}}")
    return "\n".join(lines) + "\n"


def write_spheres(path, model, robot, note=""):
    write_atomically(path, spheres_text(model, robot, note))
