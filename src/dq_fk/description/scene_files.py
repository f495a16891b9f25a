"""Scene files: the named obstacles around the robot, in YAML a person edits.

::

    units: {length: m, angle: deg}     # as in the program files
    frame: base_link                   # optional: the objects' default frame
    objects:
      - name: table
        box: {size: [1.6, 0.5, 0.04]}  # full lengths along x, y, z
        position: [0.5, 0.3, -0.02]
        rpy: [0, 0, 30]                # or quaternion_wxyz: [w, x, y, z]
      - name: floor
        half_space: {}                 # the solid below the xy-plane of its pose
        position: [0, 0, -0.8]
      - name: post
        cylinder: {radius: 0.04, length: 0.6}   # about z, centred
      - name: ball
        sphere: {radius: 0.05}
      - name: fixture
        mesh: {file: package://lirl15/meshes/scene/fixture.stl, scale: [1, 1, 1]}
        frame: base_link               # a link of the robot
        touch_links: [base_link]       # links that may touch it

Each object has a unique ``name``, exactly one shape, and a pose (position
and rotation, default the frame's origin) in its ``frame`` (default the
file's ``frame``, else the robot's root link; a frame that is not a link of
the robot is refused when the scene meets the robot). A mesh file is found
relative to the scene file, or through ``package://``. Every problem is one
``InputError`` naming the file and the field (``objects[2] (post).cylinder.radius``).
"""

import os

import numpy as np

from ..algebra.dual_quaternion import dq_from_rotation_translation
from ..algebra.errors import InputError
from ..collision.geometry import Box, Cylinder, HalfSpace, Part, Sphere
from ..collision.scene import Obstacle, Scene
from ..kinematics import file_readers
from .files import ANGLE_UNITS, LENGTH_UNITS, MIB, FieldReader, read_yaml
from .mesh_files import read_mesh
from .resources import ResourceResolver
from .pose_fields import read_pose

MAX_SCENE_BYTES = 2 * MIB
SHAPES = {"box": {"size"}, "cylinder": {"radius", "length"}, "sphere": {"radius"},
          "half_space": set(), "mesh": {"file", "scale"}}
_OBJECT_FIELDS = {"name", "position", "rpy", "quaternion_wxyz", "frame",
                  "touch_links"} | set(SHAPES)


def read_scene(path):
    """The ``collision.scene.Scene`` of a scene file."""
    reader = FieldReader(path)
    document = reader.mapping(read_yaml(reader.path, MAX_SCENE_BYTES, "scene file"),
                              "top level", {"units", "frame", "objects"},
                              required=("units", "objects"))
    units = reader.mapping(document["units"], "units", {"angle", "length"},
                           required=("angle", "length"))
    units = (reader.text(units["angle"], "units.angle", tuple(ANGLE_UNITS)),
             reader.text(units["length"], "units.length", tuple(LENGTH_UNITS)))
    frame = reader.text(document["frame"], "frame") if "frame" in document else None
    objects = document["objects"]
    if not isinstance(objects, list):
        reader.fail("objects", "expected a list of objects, each with a name and a shape")
    resolver = ResourceResolver([os.path.dirname(os.path.abspath(reader.path))])
    folder = os.path.dirname(os.path.abspath(reader.path))
    obstacles = [_object(reader, raw, k, units, frame, resolver, folder)
                 for k, raw in enumerate(objects)]
    return Scene(obstacles, source=reader.path)


def _object(reader, raw, k, units, frame, resolver, folder):
    field = f"objects[{k}]"
    reader.mapping(raw, field, _OBJECT_FIELDS, required=("name",))
    name = reader.text(raw["name"], f"{field}.name")
    field = f"{field} ({name})"
    shapes = [key for key in SHAPES if key in raw]
    if len(shapes) != 1:
        reader.fail(field, f"expected exactly one shape ({', '.join(SHAPES)}), got "
                           f"{', '.join(shapes) or 'none'}")
    kind = shapes[0]
    where = f"{reader.path}: {field}.{kind}"
    body = reader.mapping(raw[kind] if raw[kind] is not None else {}, f"{field}.{kind}",
                          SHAPES[kind], required=sorted(SHAPES[kind] - {"scale"}))
    metres = LENGTH_UNITS[units[1]]

    def lengths(key, count):
        values = reader.numbers(body[key], f"{field}.{kind}.{key}", count) \
            if count > 1 else [reader.number(body[key], f"{field}.{kind}.{key}")]
        return [v * metres for v in values]

    try:
        if kind == "box":
            shape = Box(lengths("size", 3), where=where)
        elif kind == "cylinder":
            shape = Cylinder(lengths("radius", 1)[0], lengths("length", 1)[0], where=where)
        elif kind == "sphere":
            shape = Sphere(lengths("radius", 1)[0], where=where)
        elif kind == "half_space":
            shape = HalfSpace(where=where)
        else:
            shape = _mesh(reader, body, field, resolver, folder)
    except InputError as error:
        raise InputError(str(error)) from None
    position, rotation = np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0])
    if any(key in raw for key in ("position", "rpy", "quaternion_wxyz")):
        pose = dict(raw)
        pose.setdefault("position", [0, 0, 0])
        position, given = read_pose(reader, pose, field, units)
        rotation = rotation if given is None else given
    touch = raw.get("touch_links", [])
    if not isinstance(touch, list):
        reader.fail(f"{field}.touch_links", "expected a list of link names")
    touch = tuple(reader.text(t, f"{field}.touch_links[{i}]") for i, t in enumerate(touch))
    own_frame = reader.text(raw["frame"], f"{field}.frame") if "frame" in raw else frame
    return Obstacle(name, Part(shape, dq_from_rotation_translation(rotation, position)),
                    own_frame, touch, source=f"{reader.path}: {field}")


def _mesh(reader, body, field, resolver, folder):
    uri = reader.text(body["file"], f"{field}.mesh.file")
    scale = reader.numbers(body["scale"], f"{field}.mesh.scale", 3) if "scale" in body \
        else [1.0, 1.0, 1.0]
    if any(not s > 0 for s in scale):
        reader.fail(f"{field}.mesh.scale", f"expected 3 positive numbers, got {scale}")
    path = resolver.resolve(uri)
    if path is not None and not os.path.isabs(path):
        path = os.path.join(folder, path)
    if path is None or not os.path.isfile(path):
        looked = f"looked for {path}" if path else "package not found"
        reader.fail(f"{field}.mesh.file", f"{uri}: no such file ({looked})")
    return read_mesh(path, scale, where=f"{reader.path}: {field}.mesh",
                     uri=uri if uri.startswith("package://") else None)


file_readers.register("scene", read_scene)
