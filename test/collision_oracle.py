"""Independent oracles for the collision tests: nothing here imports dq_fk.

Brute-force distances written out in numpy (point-triangle by projection
onto the plane, else the nearest edge; segment-segment by the interior
critical point, else the four point-segment distances of the boundary;
triangle-triangle as 0 where an edge pierces the other triangle, else the
least of the six corner-triangle and nine edge-edge distances), batched
LIRL15 forward kinematics from 4x4 DH matrices, the meshes read by trimesh
directly, the SRDF and the scene file read with the standard library and
PyYAML, and FCL objects made here (``CellOracle``: the cell, pair by pair).
"""

import math
import os
import xml.etree.ElementTree as ElementTree

import numpy as np
import yaml

from oracle import LIRL15_ROWS

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LINKS = ["base_link"] + [f"link_{i}" for i in range(1, 7)]
CELL = os.path.join(ROOT, "config", "scenes", "lirl15_cell.yaml")
SRDF = os.path.join(ROOT, "urdf", "lirl15.srdf")
LIMITS = np.array([(-2.967, 2.967), (-1.745, 2.705), (-2.618, 1.484),
                   (-3.316, 3.316), (-2.182, 2.182), (-6.283, 6.283)])


def random_configurations(count, seed):
    return np.random.default_rng(seed).uniform(LIMITS[:, 0], LIMITS[:, 1], (count, 6))


def link_frames(q):
    """``(N, 7, 4, 4)``: base_link (the identity) and DH frames 1..6 of LIRL15."""
    q = np.atleast_2d(q)
    frames = np.zeros((len(q), 7, 4, 4))
    frames[:, 0] = np.eye(4)
    m = np.broadcast_to(np.eye(4), (len(q), 4, 4))
    for i, (_, offset, d, a, alpha) in enumerate(LIRL15_ROWS):
        theta = q[:, i] + offset
        ct, st, ca, sa = np.cos(theta), np.sin(theta), math.cos(alpha), math.sin(alpha)
        row = np.zeros((len(q), 4, 4))
        row[:, 0] = np.stack([ct, -st * ca, st * sa, a * ct], -1)
        row[:, 1] = np.stack([st, ct * ca, -ct * sa, a * st], -1)
        row[:, 2, 1], row[:, 2, 2], row[:, 2, 3] = sa, ca, d
        row[:, 3, 3] = 1.0
        m = m @ row
        frames[:, i + 1] = m
    return frames


def link_meshes():
    """``{link: (vertices, faces)}`` of meshes/collision/<link>.dae, by trimesh."""
    import trimesh
    meshes = {}
    for link in LINKS:
        mesh = trimesh.load(os.path.join(ROOT, "meshes", "collision", f"{link}.dae"),
                            force="mesh")
        meshes[link] = (np.array(mesh.vertices), np.array(mesh.faces))
    return meshes


def transformed(matrix, points):
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def srdf_disabled(path=SRDF):
    root = ElementTree.parse(path).getroot()
    return {frozenset((e.get("link1"), e.get("link2")))
            for e in root.iter("disable_collisions")}


def rpy_matrix(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch),
                              math.sin(pitch), math.cos(yaw), math.sin(yaw))
    return (np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
            @ np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
            @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]]))


def cell_objects(path=CELL):
    """``[(name, kind, sizes, 4x4 pose, touch_links)]`` of the scene file, as
    written (metres and degrees; every object in base_link)."""
    with open(path, encoding="utf-8") as stream:
        document = yaml.safe_load(stream)
    objects = []
    for raw in document["objects"]:
        kind = next(k for k in ("box", "cylinder", "sphere", "half_space", "mesh") if k in raw)
        pose = np.eye(4)
        pose[:3, :3] = rpy_matrix(*np.radians(raw.get("rpy", [0, 0, 0])))
        pose[:3, 3] = raw.get("position", [0, 0, 0])
        objects.append((raw["name"], kind, raw[kind], pose, set(raw.get("touch_links", []))))
    return objects


def box_triangles(size, pose):
    """The 12 triangles ``(12, 3, 3)`` of a box of full sizes ``size`` at ``pose``."""
    h = np.asarray(size) / 2
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    faces = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
             (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    return transformed(pose, corners)[np.array(faces)]


def point_segment_distance(p, a, b):
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, -1) / np.maximum(np.sum(ab * ab, -1), 1e-300), 0, 1)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def point_triangle_distance(p, tri):
    """Distance of points ``p (..., 3)`` to triangles ``tri (..., 3, 3)`` (broadcast)."""
    a, b, c = tri[..., 0, :], tri[..., 1, :], tri[..., 2, :]
    normal = np.cross(b - a, c - a)
    normal = normal / np.linalg.norm(normal, axis=-1, keepdims=True)
    height = np.sum((p - a) * normal, -1)
    foot = p - height[..., None] * normal
    inside = np.ones(np.broadcast(height, a[..., 0]).shape, dtype=bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.sum(np.cross(v - u, foot - u) * normal, -1) >= 0
    edges = np.minimum(np.minimum(point_segment_distance(p, a, b),
                                  point_segment_distance(p, b, c)),
                       point_segment_distance(p, c, a))
    return np.where(inside, np.abs(height), edges)


def segment_segment_distance(p1, q1, p2, q2):
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = np.sum(d1 * d1, -1), np.sum(d2 * d2, -1), np.sum(d2 * r, -1)
    b, c = np.sum(d1 * d2, -1), np.sum(d1 * r, -1)
    denominator = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (b * f - c * e) / denominator
        t = (a * f - b * c) / denominator
    interior = (denominator > 1e-14 * a * e) & (s >= 0) & (s <= 1) & (t >= 0) & (t <= 1)
    s, t = np.where(interior, s, 0.0), np.where(interior, t, 0.0)
    middle = np.linalg.norm(p1 + s[..., None] * d1 - p2 - t[..., None] * d2, axis=-1)
    boundary = np.minimum(
        np.minimum(point_segment_distance(p1, p2, q2), point_segment_distance(q1, p2, q2)),
        np.minimum(point_segment_distance(p2, p1, q1), point_segment_distance(q2, p1, q1)))
    return np.where(interior, np.minimum(middle, boundary), boundary)


def _pierces(p, q, tri):
    """Does the segment ``p q`` meet triangle ``tri``?"""
    a, b, c = tri[..., 0, :], tri[..., 1, :], tri[..., 2, :]
    normal = np.cross(b - a, c - a)
    sp, sq = np.sum((p - a) * normal, -1), np.sum((q - a) * normal, -1)
    crossing = (sp * sq <= 0) & (sp != sq)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = sp / (sp - sq)
    x = p + np.where(crossing, t, 0.0)[..., None] * (q - p)
    inside = crossing
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.sum(np.cross(v - u, x - u) * normal, -1) >= 0
    return inside


def triangle_distances(A, B):
    """Distance of each triangle of ``A (n, 3, 3)`` to each of ``B (m, 3, 3)``: ``(n, m)``."""
    A, B = A[:, None], B[None, :]
    out = np.full(np.broadcast_shapes(A.shape[:2], B.shape[:2]), np.inf)
    for k in range(3):
        out = np.minimum(out, point_triangle_distance(A[..., k, :], B))
        out = np.minimum(out, point_triangle_distance(B[..., k, :], A))
        for j in range(3):
            out = np.minimum(out, segment_segment_distance(
                A[..., k, :], A[..., (k + 1) % 3, :], B[..., j, :], B[..., (j + 1) % 3, :]))
    touching = np.zeros(out.shape, dtype=bool)
    for k in range(3):
        touching |= _pierces(A[..., k, :], A[..., (k + 1) % 3, :], B)
        touching |= _pierces(B[..., k, :], B[..., (k + 1) % 3, :], A)
    return np.where(touching, 0.0, out)


def mesh_distance(A, B, chunk=64):
    """The least distance between two triangle sets (0 where they meet)."""
    return min(triangle_distances(A[i:i + chunk], B).min() for i in range(0, len(A), chunk))


def fcl_mesh(vertices, faces):
    import fcl
    model = fcl.BVHModel()
    model.beginModel(len(vertices), len(faces))
    model.addSubModel(vertices, faces)
    model.endModel()
    return model


def fcl_transform(matrix):
    import fcl
    return fcl.Transform(matrix[:3, :3], matrix[:3, 3])


class CellOracle:
    """The cell as the test makes it in FCL: objects, pairs, queries."""

    def __init__(self, meshes, fixture, path=CELL):
        import fcl
        self.links = {name: fcl.CollisionObject(fcl_mesh(*meshes[name])) for name in LINKS}
        self.vertices = {name: meshes[name][0] for name in LINKS}
        disabled = srdf_disabled()
        self.pairs = [(a, b) for i, a in enumerate(LINKS) for b in LINKS[i + 1:]
                      if frozenset((a, b)) not in disabled]
        self.objects, self.floor = {}, None
        for name, kind, sizes, pose, touch in cell_objects(path):
            if kind == "half_space":
                self.floor = (name, pose[2, 3], fcl.CollisionObject(
                    fcl.Halfspace(np.array([0.0, 0.0, 1.0]), pose[2, 3])))
                geometry = None
            elif kind == "box":
                geometry = fcl.Box(*sizes["size"])
            elif kind == "cylinder":
                geometry = fcl.Cylinder(sizes["radius"], sizes["length"])
            elif kind == "sphere":
                geometry = fcl.Sphere(sizes["radius"])
            else:
                import trimesh
                mesh = trimesh.load(fixture)
                geometry = fcl_mesh(np.array(mesh.vertices), np.array(mesh.faces))
            if geometry is not None:
                self.objects[name] = fcl.CollisionObject(geometry, fcl_transform(pose))
            self.pairs += [(link, name) for link in LINKS if link not in touch]

    def place(self, frames):
        for k, name in enumerate(LINKS):
            self.links[name].setTransform(fcl_transform(frames[k]))
        self.frames = frames

    def _object(self, name):
        return self.links.get(name) or self.objects.get(name) or self.floor[2]

    def colliding(self):
        import fcl
        found = set()
        for a, b in self.pairs:
            result = fcl.CollisionResult()
            if fcl.collide(self._object(a), self._object(b), fcl.CollisionRequest(), result):
                found.add((a, b))
        return found

    def clearance(self):
        import fcl
        best = math.inf
        for a, b in self.pairs:
            if self.floor and b == self.floor[0]:
                k = LINKS.index(a)
                d = transformed(self.frames[k], self.vertices[a])[:, 2].min() - self.floor[1]
            else:
                d = fcl.distance(self._object(a), self._object(b), fcl.DistanceRequest(),
                                 fcl.DistanceResult())
            best = min(best, d)
        return best
