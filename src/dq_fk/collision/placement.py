"""Placement: where each body is, from the kinematics, and which pairs are checked.

A robot and a scene become ``Body``s: each link with collision geometry,
each obstacle, each attached object. A body is *carried* by a link of the
kinematic tree (its pose is the link's pose, from the FK kernels, times a
fixed pose in it) or *fixed* (an obstacle in a frame that no joint moves:
its pose is computed once). The pairs checked are every two bodies of
which at least one moves, except the link pairs the self-collision rules
disable (``disabled``: the SRDF's, and always the links that no joint
separates), and a body and the links it may touch (an obstacle's
``touch_links``; an attached object's carrier and the links fixed to it).

``Layout`` holds the same for the fast model as flat arrays: for each body
that moves (and each fixed mesh) its spheres as the leaves of a binary
tree of bounding spheres, in its carrier's frame (``carrier ==
len(carriers)``: fixed, in the root); for each fixed primitive its type,
pose and sizes. Pairs are body-body (``sphere_pairs``)
or body-primitive (``primitive_pairs``). ``frames(q)`` gives the carriers'
poses, ``(N, K, 8)`` dual quaternions, from one kernel call.
"""

import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from ..algebra.dual_quaternion import IDENTITY, dq_multiply, matrix_from_dq
from ..algebra.errors import InputError
from . import obstacle_field, pair_tables
from .geometry import Box, Cylinder, HalfSpace, Mesh, Part, Sphere
from .sphere_fit import fit_spheres
from .spheres import bounding_sphere

BOX, CYLINDER, SPHERE, HALF_SPACE = range(4)
_PRIMITIVE = {Box: BOX, Cylinder: CYLINDER, Sphere: SPHERE, HalfSpace: HALF_SPACE}


@dataclass(eq=False)
class Body:
    name: str
    kind: str               # "link", "obstacle" or "attached"
    carrier: str            # the link that carries it, or None: fixed
    pose: np.ndarray        # in the carrier's frame (fixed: in the root)
    parts: list             # geometry.Part in the body's frame
    touch: frozenset = frozenset()
    spheres: tuple = None   # (centres, radii) in the body's frame
    excess: float = 0.0     # how far the spheres reach beyond it (None: not known)

    @property
    def moving(self):
        return self.carrier is not None


class Placement:
    """The bodies of ``model`` (a ``CollisionModel``) in ``scene``, and the pairs."""

    def __init__(self, model, scene):
        tree = model.tree
        self.tree = tree
        rigid = _rigid_groups(tree)
        self.bodies = []
        geometry = model.geometry_if_loaded()
        for link in model.links:
            centres_radii = model.spheres.links.get(link)
            if centres_radii is None:
                raise InputError(f"{model.spheres.source}: no spheres for link "
                                 f"{link!r}, which has collision geometry")
            self.bodies.append(Body(
                link, "link", link, IDENTITY.copy(),
                geometry.get(link, []) if geometry else [], spheres=centres_radii,
                excess=model.spheres.excess.get(link)))
        objects = {o.name for o in scene}
        for obstacle in scene:
            self.bodies.append(self._obstacle(obstacle, rigid, objects, model.excess))
        names = [b.name for b in self.bodies]
        for body in self.bodies[len(model.links):]:
            if names.count(body.name) > 1:
                raise InputError(f"{scene.source}: object {body.name!r}: a link of "
                                 f"the robot has that name")
        self.pairs = []
        for i, a in enumerate(self.bodies):
            for b in self.bodies[i + 1:]:
                if not (a.moving or b.moving):
                    continue
                if a.kind == b.kind == "link":
                    if frozenset((a.name, b.name)) in model.disabled or \
                            rigid[a.name] is rigid[b.name]:
                        continue
                elif b.name in a.touch or a.name in b.touch:
                    continue
                self.pairs.append((a, b))
        self.carriers = sorted({b.carrier for b in self.bodies if b.moving},
                               key=tree.link_index)

    def _obstacle(self, obstacle, rigid, objects, excess):
        frame = obstacle.frame or self.tree.root
        try:
            self.tree.link_index(frame)
        except InputError:
            what = "attached to" if obstacle.attached_to else "in the frame of"
            raise InputError(f"{obstacle.source}: object {obstacle.name!r}: "
                             f"{what} link {frame!r}, which the robot "
                             f"{self.tree.name!r} does not have") from None
        for link in obstacle.touch_links:
            if link not in rigid and link not in objects:
                raise InputError(f"{obstacle.source}: object {obstacle.name!r}: "
                                 f"touch_links: {link!r} is neither a link of the "
                                 f"robot nor an object of the scene")
        touch = set(obstacle.touch_links)
        moving = not _fixed_to_root(self.tree, frame)
        if obstacle.attached_to:
            touch |= rigid[frame]
        part = obstacle.part
        if moving:
            body = Body(obstacle.name, "attached" if obstacle.attached_to else "obstacle",
                        frame, part.pose, [Part(part.shape, IDENTITY)], frozenset(touch))
        else:
            pose = dq_multiply(self.tree.fk(np.zeros(len(self.tree.joint_names)))[
                self.tree.link_index(frame)], part.pose)
            body = Body(obstacle.name, "obstacle", None, pose,
                        [Part(part.shape, IDENTITY)], frozenset(touch))
        if moving or isinstance(part.shape, Mesh):
            body.spheres, body.excess = shape_spheres(part.shape, excess,
                                                      f"{obstacle.source}: object "
                                                      f"{obstacle.name!r}")
        return body


_shape_spheres = {}
# the sphere trees of the last few bodies made (``_sphere_tree``)
_trees = OrderedDict()
KEPT_TREES = 64


def shape_spheres(shape, excess, where):
    """``((centres, radii), excess)`` of one shape in its own frame, kept."""
    key = (id(shape) if isinstance(shape, Mesh) else shape, excess)
    if key not in _shape_spheres:
        centres, radii, bound = fit_spheres([Part(shape, IDENTITY)], excess, where)
        _shape_spheres[key] = ((centres, radii), bound, shape)
    spheres, bound, _ = _shape_spheres[key]
    return spheres, bound


def _fixed_to_root(tree, link):
    """Does no movable joint lie between ``link`` and the root?"""
    parent_joint = {j.child: j for j in tree.joints}
    while link in parent_joint:
        joint = parent_joint[link]
        if joint.type != "fixed":
            return False
        link = joint.parent
    return True


def _rigid_groups(tree):
    """``{link: set of links}``: each link's group of links joined by fixed joints."""
    group = {name: {name} for name in tree.link_names}
    for joint in tree.joints:
        if joint.type == "fixed":
            merged = group[joint.parent] | group[joint.child]
            for name in merged:
                group[name] = merged
    return {name: frozenset(g) for name, g in group.items()}


class Layout:
    """The fast model's arrays for a ``Placement`` (see the module docstring)."""

    def __init__(self, placement):
        self.placement = placement
        self.carriers = placement.carriers
        slot = {name: k for k, name in enumerate(self.carriers)}
        fixed_slot = len(self.carriers)
        sphere_bodies = [b for b in placement.bodies if b.spheres is not None]
        primitives = [b for b in placement.bodies
                      if b.spheres is None and not b.moving]
        index = {id(b): i for i, b in enumerate(sphere_bodies)}
        prim_index = {id(b): i for i, b in enumerate(primitives)}
        nodes, roots, carriers, first = [], [], [], [0]
        for body in sphere_bodies:
            m = matrix_from_dq(body.pose)
            centres = body.spheres[0] @ m[:3, :3].T + m[:3, 3]
            roots.append(len(nodes))
            nodes += _sphere_tree(centres, body.spheres[1], len(nodes))
            carriers.append(slot[body.carrier] if body.moving else fixed_slot)
            first.append(len(nodes))
        self.node_centre = np.array([n[0] for n in nodes]).reshape(-1, 3)
        self.node_radius = np.array([n[1] for n in nodes])
        self.node_children = np.array([n[2] for n in nodes], dtype=np.int64).reshape(-1, 2)
        self.node_carrier = np.repeat(np.array(carriers, dtype=np.int64), np.diff(first))
        self.body_root = np.array(roots, dtype=np.int64)
        leaves = self.node_children[:, 0] < 0
        self.sphere_count = int(leaves.sum())
        self.primitive_type = np.array([_PRIMITIVE[type(b.parts[0].shape)]
                                        for b in primitives], dtype=np.int64)
        matrices = [matrix_from_dq(b.pose) for b in primitives]
        self.primitive_rotation = np.array([m[:3, :3] for m in matrices]).reshape(-1, 3, 3)
        self.primitive_translation = np.array([m[:3, 3] for m in matrices]).reshape(-1, 3)
        self.primitive_size = np.array([_sizes(b.parts[0].shape)
                                        for b in primitives]).reshape(-1, 3)
        # the pairs in the order of the kernels' results: spheres, then primitives
        with_spheres = [(a, b) for a, b in placement.pairs
                        if a.spheres is not None and b.spheres is not None]
        with_primitive = [(a, b) if a.spheres is not None else (b, a)
                          for a, b in placement.pairs
                          if a.spheres is None or b.spheres is None]
        self.sphere_pairs = np.array([(index[id(a)], index[id(b)]) for a, b in with_spheres],
                                     dtype=np.int64).reshape(-1, 2)
        self.primitive_pairs = np.array([(index[id(a)], prim_index[id(b)])
                                         for a, b in with_primitive],
                                        dtype=np.int64).reshape(-1, 2)
        self.pair_bodies = with_spheres + with_primitive
        # the most a body's spheres reach beyond it (a primitive is exact;
        # spheres of no stated excess might reach anywhere)
        excesses = [b.excess for b in sphere_bodies]
        self.largest_excess = math.inf if None in excesses else max(excesses + [0.0])
        self.pair_names = [(a.name, b.name) for a, b in self.pair_bodies]
        # each body's leaves (its spheres) in order, for the numpy backend
        self.body_leaves = [np.flatnonzero(leaves[a:b]) + a for a, b in zip(first[:-1], first[1:])]
        for name in ("node_centre", "node_radius", "primitive_rotation",
                     "primitive_translation", "primitive_size"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name), dtype=float))

    @property
    def pair_count(self):
        return len(self.sphere_pairs) + len(self.primitive_pairs)

    def frames(self, q, backend=None):
        """The carriers' poses ``(N, K, 8)`` for configurations ``q (N, n)``."""
        tree = self.placement.tree
        if not self.carriers:
            return np.zeros(np.shape(q)[:-1] + (0, 8))
        if np.ndim(q) == 2 and len(q) == 1:
            # (one configuration by the kernels' own path for one: as a
            # batch of one it costs ~15 us more, a tenth of a clearance)
            return tree.fk(q[0], backend=backend, links=self.carriers)[None]
        return tree.fk(q, backend=backend, links=self.carriers)

    def tables(self):
        """``pair_tables.tables`` of this layout, made on first use (by the
        compiled walk: only its backend looks them up)."""
        if getattr(self, "_tables", None) is None:
            self._tables = pair_tables.tables(self)
        return self._tables

    def field(self, make=True):
        """``obstacle_field.field`` of this layout, made on first use if
        ``make`` (else None until then)."""
        if getattr(self, "_field", None) is None and make:
            self._field = obstacle_field.field(self)
        return getattr(self, "_field", None)

    def arrays(self):
        """The arrays, in the order the kernels take them."""
        return (self.node_centre, self.node_radius, self.node_children,
                self.node_carrier, self.body_root, self.primitive_type,
                self.primitive_rotation, self.primitive_translation,
                self.primitive_size, self.sphere_pairs, self.primitive_pairs)


def _sizes(shape):
    """Box: half sizes; cylinder: radius and half length; sphere: radius."""
    if isinstance(shape, Box):
        return shape.half
    if isinstance(shape, Cylinder):
        return [shape.radius, shape.length / 2, 0.0]
    if isinstance(shape, Sphere):
        return [shape.radius, 0.0, 0.0]
    return [0.0, 0.0, 0.0]


def _sphere_tree(centres, radii, offset):
    """The nodes ``[(centre, radius, (left, right))]`` of a binary tree of
    bounding spheres over the spheres ``centres, radii``, root first, its
    node indices from ``offset``; a leaf is a sphere itself, its children
    ``(-1, -1)``. Each node holds all the spheres below it; the set is
    halved across its longest extent. Kept: a scene with an object picked
    up or put down (``CollisionModel.scenes_along``) is a new layout of
    the same links, whose trees took ~0.1 s to make again."""
    key = (np.asarray(centres, dtype=float).tobytes(), np.asarray(radii, dtype=float).tobytes())
    if key not in _trees:
        _trees[key] = _tree_from(np.asarray(centres, dtype=float), radii)
        while len(_trees) > KEPT_TREES:
            _trees.popitem(last=False)
    return [(c, r, (left + offset, right + offset) if left >= 0 else (left, right))
            for c, r, (left, right) in _trees[key]]


def _tree_from(centres, radii):
    nodes = []

    def build(members):
        here = len(nodes)
        if len(members) == 1:
            nodes.append((centres[members[0]], float(radii[members[0]]), (-1, -1)))
            return here
        centre, radius = bounding_sphere(centres[members], radii[members])
        nodes.append(None)
        points = centres[members]
        axis = int(np.argmax(points.max(axis=0) - points.min(axis=0)))
        order = members[np.argsort(points[:, axis], kind="stable")]
        half = len(order) // 2
        left, right = build(order[:half]), build(order[half:])
        nodes[here] = (centre, radius, (left, right))
        return here

    if len(radii):
        build(np.arange(len(radii)))
    return nodes
