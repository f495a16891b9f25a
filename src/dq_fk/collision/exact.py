"""The exact model: every body's geometry as it is, asked of FCL (python-fcl 0.7).

``ExactModel`` makes one FCL ``CollisionObject`` per part of each body of
a ``placement.Placement`` (meshes as ``BVHModel``s of their triangles;
boxes, cylinders, spheres and half-spaces as FCL's primitives), moves the
objects of the bodies that move to the poses of the FK kernels
(``place``), and answers per pair: ``collide`` (contact and the deepest
penetration FCL reports) and ``distance`` (the distance and the nearest
points, in the root frame).

Two holes of FCL 0.7 are stepped around, both known upstream: a distance
query with a half-space crashes the process (flexible-collision-library/
fcl#623, #468), so a half-space's distance to a part is the part's lowest
point in the half-space's frame (``geometry.lowest``: exact, a mesh's
lowest point is a vertex); and between a sphere and a mesh FCL's distance
is right but its nearest points are in the objects' own frames (and, for a
sphere asked first, in the other order), so they are moved into the world
and matched to the objects by the one reading that is consistent: the
points the distance apart, the sphere's point on the sphere. FCL's
collision test with a half-space works and is used. A sphere's penetration
of a mesh FCL reports negative (its other pairs positive): depths are
taken as their size.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..algebra.dual_quaternion import matrix_from_dq, matrix_rows
from .convex_pieces import Asked, FclPieces, mesh_distance
from .geometry import Box, Cylinder, HalfSpace, Mesh, Sphere, lowest

INSTALL = ("the exact collision model needs python-fcl 0.7 (and trimesh, pycollada "
           "for mesh files): pip install -r tools/requirements.txt "
           "(python-fcl==0.7.0.11; ./run setup does it in .ws/venv)")
MAX_CONTACTS = 100000


def fcl_missing():
    """Why the exact model cannot run here, or None."""
    try:
        import fcl  # noqa: F401
    except ImportError:
        return INSTALL
    return None


@dataclass
class Contact:
    """A colliding pair: ``a`` and ``b`` (link or object names), the deepest
    penetration (m) FCL reports, where (``point``, root frame) and the
    contact normal."""
    a: str
    b: str
    depth: float
    point: np.ndarray = None
    normal: np.ndarray = None


class ExactModel:
    """FCL objects of the bodies of ``placement``."""

    def __init__(self, placement):
        import fcl
        self._fcl, self._asked = fcl, Asked(fcl)
        self.placement = placement
        self._geometry = {}
        self.objects = []          # per body: [(part, FCL object)]
        self._pieces = []          # per body: {part: FclPieces} of its meshes
        self._part_matrices = []   # per body: each part's pose in it, 4x4
        for body in placement.bodies:
            self.objects.append([(part, fcl.CollisionObject(self._fcl_geometry(part.shape)))
                                 for part in body.parts])
            self._pieces.append({id(part): FclPieces(fcl, part.shape)
                                 for part in body.parts if isinstance(part.shape, Mesh)})
            self._part_matrices.append([part.matrix() for part in body.parts])
        self._index = {id(b): i for i, b in enumerate(placement.bodies)}
        # the poses in the carrier and in the body; None: the identity (a
        # link's and its mesh's), not multiplied by (~1.5 us each)
        self._local = [_unless_identity(matrix_from_dq(b.pose)) for b in placement.bodies]
        self._part_moves = [[_unless_identity(m) for m in matrices]
                            for matrices in self._part_matrices]
        self._slot = {name: k for k, name in enumerate(placement.carriers)}
        self._world = [None] * len(placement.bodies)
        self._transforms = [fcl.Transform() for _ in placement.bodies]
        for i, body in enumerate(placement.bodies):
            if not body.moving:
                self._set(i, matrix_from_dq(body.pose))
        self._frames, self._carrier_matrices, self._placed = None, {}, set()

    def _fcl_geometry(self, shape):
        key = id(shape)
        if key not in self._geometry:
            fcl = self._fcl
            if isinstance(shape, Mesh):
                made = fcl.BVHModel()
                made.beginModel(len(shape.vertices), len(shape.triangles))
                made.addSubModel(shape.vertices, shape.triangles)
                made.endModel()
            elif isinstance(shape, Box):
                made = fcl.Box(*shape.size)
            elif isinstance(shape, Cylinder):
                made = fcl.Cylinder(shape.radius, shape.length)
            elif isinstance(shape, Sphere):
                made = fcl.Sphere(shape.radius)
            else:
                made = fcl.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)
            self._geometry[key] = (made, shape)   # (the shape kept alive with its key)
        return self._geometry[key][0]

    def _set(self, i, matrix_world_body, rotation_translation=None):
        """Body ``i`` at ``matrix_world_body``; ``rotation_translation``: the
        same as a quaternion ``(w, x, y, z)`` and a translation (lists), if
        known (FCL makes its transform from them quicker than from a matrix's
        slices)."""
        self._world[i] = matrix_world_body
        for (part, made), local in zip(self.objects[i], self._part_moves[i]):
            m = matrix_world_body if local is None else matrix_world_body @ local
            if local is None and rotation_translation:
                # (one kept transform set again: ~1 us less than one made)
                transform = self._transforms[i]
                transform.setQuatRotation(rotation_translation[0])
                transform.setTranslation(np.array(rotation_translation[1]))
            else:
                transform = self._fcl.Transform(m[:3, :3], m[:3, 3])
            made.setTransform(transform)
            if id(part) in self._pieces[i]:
                self._pieces[i][id(part)].set_transform(transform, m)

    def place(self, frames, matrices=None):
        """Put the moving bodies where ``frames`` say: the carriers' poses
        ``(K, 8)`` in ``placement.carriers`` order (``matrices (K, 4, 4)``:
        theirs, if known). Each body's FCL objects are moved when a query
        first asks about it."""
        self._frames, self._matrices = frames, matrices
        self._carrier_matrices, self._placed = {}, set()

    def _ensure(self, i):
        body = self.placement.bodies[i]
        if not body.moving or i in self._placed:
            return
        k = self._slot[body.carrier]
        if k not in self._carrier_matrices:
            m = self._matrices
            self._carrier_matrices[k] = _matrix(self._frames[k]) if m is None else \
                (m[k], (self._frames[k, :4].tolist(), m[k, :3, 3].tolist()))
        (carrier, rotation_translation), local = self._carrier_matrices[k], self._local[i]
        if local is None:
            self._set(i, carrier, rotation_translation)
        else:
            self._set(i, carrier @ local)
        self._placed.add(i)

    def body_index(self, body):
        return self._index[id(body)]

    def collide(self, a, b):
        """A ``Contact`` of bodies ``a`` and ``b`` (indices), or None."""
        self._ensure(a)
        self._ensure(b)
        fcl = self._fcl
        deepest = None
        for _, object_a in self.objects[a]:
            for _, object_b in self.objects[b]:
                request = fcl.CollisionRequest(num_max_contacts=MAX_CONTACTS,
                                               enable_contact=True)
                result = fcl.CollisionResult()
                if not fcl.collide(object_a, object_b, request, result):
                    continue
                for contact in result.contacts:
                    # (a sphere and a mesh: FCL 0.7 gives the depth negative)
                    depth = abs(float(contact.penetration_depth))
                    if deepest is None or depth > deepest[0]:
                        deepest = (depth, np.array(contact.pos), np.array(contact.normal))
        if deepest is None:
            return None
        bodies = self.placement.bodies
        return Contact(bodies[a].name, bodies[b].name, *deepest)

    def distance(self, a, b):
        """``(distance, point on a, point on b)`` of bodies ``a`` and ``b``
        (indices) that do not collide; points in the root frame."""
        self._ensure(a)
        self._ensure(b)
        best = (math.inf, None, None)
        for part_a, object_a in self.objects[a]:
            for part_b, object_b in self.objects[b]:
                found = self._parts_distance(a, part_a, object_a, b, part_b, object_b)
                if found[0] < best[0]:
                    best = found
        return best

    def _parts_distance(self, a, part_a, object_a, b, part_b, object_b):
        if isinstance(part_b.shape, HalfSpace):
            return self._half_space_distance(a, part_a, b, part_b)
        if isinstance(part_a.shape, HalfSpace):
            d, on_b, on_a = self._half_space_distance(b, part_b, a, part_a)
            return d, on_a, on_b
        if isinstance(part_a.shape, Mesh) and isinstance(part_b.shape, Mesh):
            # by convex pieces (GJK) where they are exact, else by triangles
            return mesh_distance(self._asked, self._pieces[a][id(part_a)],
                                 self._pieces[b][id(part_b)])
        d, (on_a, on_b) = self._asked.distance(object_a, object_b)
        kinds = {type(part_a.shape), type(part_b.shape)}
        if kinds == {Sphere, Mesh}:
            on_a, on_b = self._sphere_mesh_points(d, a, part_a, b, part_b, on_a, on_b)
        return d, on_a, on_b

    def _sphere_mesh_points(self, d, a, part_a, b, part_b, first, second):
        """The nearest points of a sphere and a mesh in the world, from FCL's
        (see the module's docstring): of the readings (as given; each in its
        own object's frame, in either order), the one that fits best."""
        world_a = self._world[a] @ self._part_matrix(a, part_a)
        world_b = self._world[b] @ self._part_matrix(b, part_b)

        def moved(m, p):
            return m[:3, :3] @ p + m[:3, 3]
        readings = [(first, second), (moved(world_a, first), moved(world_b, second)),
                    (moved(world_a, second), moved(world_b, first))]
        sphere, centre = (part_a, world_a[:3, 3]) if isinstance(part_a.shape, Sphere) \
            else (part_b, world_b[:3, 3])

        def misfit(reading):
            on_sphere = reading[0] if sphere is part_a else reading[1]
            return abs(np.linalg.norm(reading[0] - reading[1]) - d) + \
                abs(np.linalg.norm(on_sphere - centre) - sphere.shape.radius)
        return min(readings, key=misfit)

    def _half_space_distance(self, a, part_a, h, part_h):
        """Part ``part_a`` of body ``a`` above the half-space ``part_h`` of body ``h``."""
        world_h = self._world[h] @ self._part_matrix(h, part_h)
        inverse = np.linalg.inv(world_h)
        height, point = lowest(part_a, inverse @ self._world[a])
        on_a = world_h[:3, :3] @ point + world_h[:3, 3]
        on_plane = world_h[:3, :3] @ (point * [1.0, 1.0, 0.0]) + world_h[:3, 3]
        return height, on_a, on_plane

    def _part_matrix(self, i, part):
        return next(m for (p, _), m in zip(self.objects[i], self._part_matrices[i])
                    if p is part)


def _matrix(dq):
    """The 4x4 matrix of one unit dual quaternion, and its rotation
    quaternion and translation as lists, on floats (a query moves a handful
    of bodies; numpy's calls on 8 numbers would cost more)."""
    values = dq.tolist()
    rows = matrix_rows(*values)
    return np.array(rows + (0.0, 0.0, 0.0, 1.0)).reshape(4, 4), \
        (values[:4], [rows[3], rows[7], rows[11]])


def _unless_identity(matrix):
    return None if np.array_equal(matrix, np.eye(4)) else matrix
