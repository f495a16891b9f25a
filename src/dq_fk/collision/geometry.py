"""Collision geometry: shapes, each in a frame of its own, and parts placed in a body.

The shapes are FCL's, without placement (``placement`` puts them in the
world, ``exact`` hands them to FCL):

* ``Box(size)``: full lengths along x, y, z, centred on the frame (URDF's box);
* ``Cylinder(radius, length)``: about z, centred (URDF's cylinder);
* ``Sphere(radius)``;
* ``HalfSpace()``: the solid ``z <= 0`` of its frame, a floor or a wall;
* ``Mesh(vertices, triangles)``: a triangle surface, metres (its scale
  applied; ``uri`` and ``scale`` say which file and scale, for a display).
  FCL checks a mesh as its triangles: a shape wholly inside a closed mesh
  touches none of them.

A ``Part`` is a shape with its pose in a body's frame (``dq_body_shape``,
e.g. a URDF ``<collision>``'s ``<origin>``). Sizes must be positive and
finite, poses unit dual quaternions; every problem is one ``InputError``
that names ``where`` the shape came from.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from ..algebra.dual_quaternion import matrix_from_dq
from ..algebra.errors import InputError

# A pose's real part may be this far from unit length (rounding of a file's
# numbers); it is normalised, never refused for less.
UNIT_SLACK = 1e-6


def _positive(value, what, where):
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise InputError(f"{where}: {what} must be positive and finite, got {value:g}")
    return value


@dataclass(frozen=True)
class Box:
    size: tuple
    where: str = field(default="box", compare=False)

    def __post_init__(self):
        if len(self.size) != 3:
            raise InputError(f"{self.where}: box size: expected 3 lengths, got "
                             f"{len(self.size)}")
        object.__setattr__(self, "size", tuple(
            _positive(v, f"size[{i}]", self.where) for i, v in enumerate(self.size)))

    @property
    def half(self):
        return np.array(self.size) / 2.0


@dataclass(frozen=True)
class Cylinder:
    radius: float
    length: float
    where: str = field(default="cylinder", compare=False)

    def __post_init__(self):
        object.__setattr__(self, "radius", _positive(self.radius, "radius", self.where))
        object.__setattr__(self, "length", _positive(self.length, "length", self.where))


@dataclass(frozen=True)
class Sphere:
    radius: float
    where: str = field(default="sphere", compare=False)

    def __post_init__(self):
        object.__setattr__(self, "radius", _positive(self.radius, "radius", self.where))


@dataclass(frozen=True)
class HalfSpace:
    where: str = field(default="half-space", compare=False)


@dataclass(frozen=True, eq=False)
class Mesh:
    vertices: np.ndarray      # (V, 3) m, read-only
    triangles: np.ndarray     # (T, 3) vertex indices, read-only
    where: str = "mesh"
    uri: str = ""             # the file it was read from, as given (for RViz)
    scale: tuple = (1.0, 1.0, 1.0)   # applied to the file's vertices

    def __post_init__(self):
        vertices = np.array(self.vertices, dtype=float)
        triangles = np.array(self.triangles)
        if vertices.ndim != 2 or vertices.shape[1] != 3 or not len(vertices):
            raise InputError(f"{self.where}: expected vertices of shape (V, 3), got "
                             f"{vertices.shape}")
        if not np.all(np.isfinite(vertices)):
            raise InputError(f"{self.where}: a vertex is NaN or Inf")
        if triangles.ndim != 2 or triangles.shape[1] != 3 or not len(triangles):
            raise InputError(f"{self.where}: no triangles")
        if not np.issubdtype(triangles.dtype, np.integer) or \
                triangles.min() < 0 or triangles.max() >= len(vertices):
            raise InputError(f"{self.where}: triangle indices outside the "
                             f"{len(vertices)} vertices")
        for name, array in (("vertices", vertices), ("triangles", triangles.astype(np.int64))):
            array.flags.writeable = False
            object.__setattr__(self, name, array)

    def corners(self):
        """The triangles' corners ``(T, 3, 3)``."""
        return self.vertices[self.triangles]


SHAPES = (Box, Cylinder, Sphere, HalfSpace, Mesh)


@dataclass(frozen=True, eq=False)
class Part:
    """``shape`` at ``pose`` (``dq_body_shape``, a unit dual quaternion) in a body."""
    shape: object
    pose: np.ndarray

    def __post_init__(self):
        pose = np.array(self.pose, dtype=float)
        where = getattr(self.shape, "where", "shape")
        if not isinstance(self.shape, SHAPES):
            raise InputError(f"{where}: not a shape: {type(self.shape).__name__}")
        if pose.shape != (8,) or not np.all(np.isfinite(pose)):
            raise InputError(f"{where}: pose: expected 8 finite numbers, got "
                             f"{pose.shape if pose.shape != (8,) else 'NaN or Inf'}")
        norm = float(np.linalg.norm(pose[:4]))
        if abs(norm - 1.0) > UNIT_SLACK or abs(float(np.dot(pose[:4], pose[4:]))) > UNIT_SLACK:
            raise InputError(f"{where}: pose: not a unit dual quaternion")
        pose = pose / norm
        pose.flags.writeable = False
        object.__setattr__(self, "pose", pose)

    def matrix(self):
        """The 4x4 pose of the shape in the body."""
        return matrix_from_dq(self.pose)


def lowest(part, matrix_frame_body):
    """``(height, point)``: the least ``z`` of ``part`` in a frame where its
    body is at ``matrix_frame_body`` (4x4), and a point of the part there
    (in that frame); what a half-space's distance is made of.

    Exact: a mesh's lowest point is one of its vertices, a box's a corner,
    a cylinder's on the rim of an end, a sphere's below its centre.
    """
    m = matrix_frame_body @ part.matrix()
    shape, rotation, centre = part.shape, m[:3, :3], m[:3, 3]
    up = rotation[2]               # the frame's z axis in the shape's frame
    if isinstance(shape, Mesh):
        k = int(np.argmin(shape.vertices @ up))
        local = shape.vertices[k]
    elif isinstance(shape, Box):
        local = -np.sign(up) * shape.half
    elif isinstance(shape, Cylinder):
        across = up[:2] / max(math.hypot(up[0], up[1]), 1e-300)
        rim = -shape.radius * across if math.hypot(up[0], up[1]) > 0 else np.zeros(2)
        local = np.array([rim[0], rim[1], -math.copysign(shape.length / 2, up[2])])
    elif isinstance(shape, Sphere):
        local = -shape.radius * up
    else:
        raise ValueError("a half-space has no lowest point")
    point = rotation @ local + centre
    return float(point[2]), point


def bounding_radius(part):
    """The radius of a sphere about the part's origin that holds it (inf
    for a half-space)."""
    shape = part.shape
    if isinstance(shape, Mesh):
        return float(np.max(np.linalg.norm(shape.vertices, axis=1)))
    if isinstance(shape, Box):
        return float(np.linalg.norm(shape.half))
    if isinstance(shape, Cylinder):
        return math.hypot(shape.radius, shape.length / 2)
    if isinstance(shape, Sphere):
        return shape.radius
    return math.inf
