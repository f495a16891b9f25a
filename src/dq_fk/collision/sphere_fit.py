"""Spheres that enclose a body's collision geometry, made with a stated excess.

The promise is exact, not sampled. Each part is cut into small convex
pieces whose corners are known: a mesh into sub-triangles (every point of
every triangle lies in one), a box or a cylinder into cells of its volume
(a cylinder's cells circumscribe its curved faces). A ball holds a convex
piece when it holds the piece's corners, so a piece is covered when all its
corners are within one sphere, and the set covers the geometry when every
piece is covered. A sphere primitive is its own sphere.

The excess is bounded by construction: a sphere of centre ``c`` and radius
``r`` reaches at most ``r - depth(c)`` beyond the solid, where ``depth`` is
the distance from ``c`` to the surface, positive inside (the ball of radius
``depth`` about ``c`` lies within the solid, and every point of the sphere is
within ``r - depth`` of that ball). Candidate centres inside the solid, on
a grid, get radius ``depth + excess`` at most; a greedy set cover picks the
candidate that covers most of the pieces still uncovered until none is
left, and each chosen sphere then shrinks to the farthest corner of the
pieces given to it. Where no grid point reaches a piece (a thin wall, an
open mesh), the piece's centroid is a candidate too: a piece is smaller
than the excess, so that always covers it.

The solid of a closed mesh is what it encloses (a generalized winding
number says what is inside); an open mesh is only its surface, and the
bound is then ``r`` plus the centre's distance to it. Radii grow by
``PAD`` so that the rounding of the poses never puts a surface point
outside.
"""

import math

import numpy as np

from ..algebra.errors import InputError
from .geometry import Box, HalfSpace, Mesh, Sphere

DEFAULT_EXCESS = 0.02     # m: the aim for LIRL15
PAD = 1e-6                # m, on every radius
# Pieces are at most this fraction of the excess across; candidates lie on
# a grid of this fraction of it.
PIECE_FRACTION = 0.5
GRID_FRACTION = 0.5
_CHUNK = 2 ** 22          # distances computed at once (memory)
# A point is inside a closed mesh when its winding number is at least this:
# 1 (or 2 where parts overlap) inside, 0 outside, between the two only near
# a defect of the surface, where the point counts as outside.
INSIDE_WINDING = 0.95


def fit_spheres(parts, excess=DEFAULT_EXCESS, where="link"):
    """``(centres (S, 3), radii (S,), bound)`` of spheres that enclose
    ``parts`` (in the body frame), each reaching at most ``bound <= excess``
    (m) beyond the solid (``bound`` is what the spheres reach, measured)."""
    if not (math.isfinite(excess) and excess > 0):
        raise InputError(f"{where}: excess must be positive, got {excess!r}")
    if not parts:
        return np.zeros((0, 3)), np.zeros(0), 0.0
    for part in parts:
        if isinstance(part.shape, HalfSpace):
            raise InputError(f"{where}: a half-space has no bounds: it cannot "
                             f"be enclosed by spheres (only a fixed obstacle may be one)")
    solids = [Solid(part) for part in parts]
    exact = [(s.centre, s.shape.radius) for s in solids if isinstance(s.shape, Sphere)]
    pieces = [p for s in solids if not isinstance(s.shape, Sphere)
              for p in s.pieces(PIECE_FRACTION * excess)]
    centres = [c for c, _ in exact]
    radii = [r + PAD for _, r in exact]
    if pieces:
        chosen, depths = _cover(solids, pieces, excess)
        centres += [c for c, _ in chosen]
        radii += [r + PAD for _, r in chosen]
    else:
        depths = []
    centres = np.array(centres).reshape(-1, 3)
    radii = np.array(radii)
    reach = [0.0] + [r - d for r, d in zip(radii[len(exact):], depths)]
    return centres, radii, float(max(reach))


def _cover(solids, pieces, excess):
    """The chosen ``[(centre, radius)]`` and each one's depth."""
    groups = [(np.unique(p.reshape(-1, 3), axis=0, return_inverse=True), p.shape[1])
              for p in pieces]
    vertices = np.concatenate([v for (v, _), _ in groups])
    offsets = np.cumsum([0] + [len(v) for (v, _), _ in groups])
    indices = [inverse.reshape(-1, k) + offset
               for ((_, inverse), k), offset in zip(groups, offsets)]
    low, high = vertices.min(axis=0), vertices.max(axis=0)
    step = GRID_FRACTION * excess
    axes = [np.arange(lo + step / 2, hi, step) if hi - lo > step else
            np.array([(lo + hi) / 2]) for lo, hi in zip(low, high)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    depth = _depth(solids, grid)
    corners = [vertices[i] for i in indices]
    centroids = np.concatenate([c.mean(axis=1) for c in corners])
    uncovered = np.ones(len(centroids), dtype=bool)
    chosen = []
    for phase in range(2):
        if phase == 0:
            candidates, candidate_depth = grid[depth > 0.0], depth[depth > 0.0]
        else:   # the pieces no grid point reaches: their centroids
            candidates = centroids[uncovered]
            candidate_depth = _depth(solids, candidates)
        if not uncovered.any() or not len(candidates):
            continue
        caps = np.maximum(candidate_depth, 0.0) + excess
        owner, piece = _coverage(candidates, caps, vertices, indices)
        keep = uncovered[piece]
        for j, given in _greedy(owner[keep], piece[keep], len(candidates), uncovered):
            chosen.append((candidates[j], candidate_depth[j], given))
    if uncovered.any():   # cannot happen: every piece is smaller than the excess
        raise AssertionError("a piece could not be covered")
    return _tightened(corners, [c for c, _, _ in chosen], [d for _, d, _ in chosen],
                      excess)


def _tightened(corners, centres, depths, excess):
    """``([(centre, radius)], depths)``: each piece given to the chosen sphere
    it sticks out of least (``farthest corner - depth``, within the cap
    ``depth + excess``), each sphere shrunk to its pieces; a sphere left
    without pieces is dropped."""
    centres, depths = np.array(centres), np.array(depths)
    caps = np.maximum(depths, 0.0) + excess
    radius = np.zeros(len(centres))
    for group in corners:
        rows = max(1, _CHUNK // (len(centres) * group.shape[1]))
        for start in range(0, len(group), rows):
            piece = group[start:start + rows]
            far = np.linalg.norm(piece[:, None] - centres[None, :, None], axis=-1).max(axis=-1)
            reach = np.where(far <= caps[None], far - depths[None], np.inf)
            best = np.argmin(reach, axis=1)
            np.maximum.at(radius, best, far[np.arange(len(piece)), best])
    kept = radius > 0
    return [(c, float(r)) for c, r in zip(centres[kept], radius[kept])], \
        [float(d) for d in depths[kept]]


def _greedy(owner, piece, candidates, uncovered):
    """Greedy set cover over the pairs ``(owner[i], piece[i])`` (candidate
    ``owner`` covers ``piece``): yields ``(candidate, pieces given to it)``,
    clearing those in ``uncovered``."""
    counts = np.bincount(owner, minlength=candidates)
    by_owner = np.argsort(owner, kind="stable")
    owner_start = np.searchsorted(owner[by_owner], np.arange(candidates + 1))
    by_piece = np.argsort(piece, kind="stable")
    piece_sorted = piece[by_piece]
    while counts.size and counts.max() > 0:
        j = int(np.argmax(counts))
        mine = piece[by_owner[owner_start[j]:owner_start[j + 1]]]
        newly = np.unique(mine[uncovered[mine]])
        uncovered[newly] = False
        lo = np.searchsorted(piece_sorted, newly, side="left")
        hi = np.searchsorted(piece_sorted, newly, side="right")
        pairs = np.concatenate([by_piece[a:b] for a, b in zip(lo, hi)])
        np.subtract.at(counts, owner[pairs], 1)
        yield j, newly


def _coverage(centres, caps, vertices, indices):
    """``(owner, piece)`` pairs: every corner of piece ``piece`` (numbered
    across the groups of ``indices``) within ``caps[owner]`` of centre ``owner``.

    Candidates come in grid order, so a chunk of them is a slab: only the
    vertices within reach of the slab are measured.
    """
    owners, pieces = [], []
    rows = 256
    local = np.full(len(vertices), -1)
    for start in range(0, len(centres), rows):
        c, cap = centres[start:start + rows], caps[start:start + rows]
        reach = cap.max()
        selected = np.all((vertices >= c.min(axis=0) - reach) &
                          (vertices <= c.max(axis=0) + reach), axis=1)
        local[:] = -1
        local[selected] = np.arange(selected.sum())
        near = np.linalg.norm(vertices[selected][None] - c[:, None], axis=-1) <= cap[:, None]
        first = 0
        for index in indices:
            inside = np.flatnonzero(selected[index].all(axis=1))
            o, p = np.nonzero(near[:, local[index[inside]]].all(axis=-1))
            owners.append(o + start)
            pieces.append(inside[p] + first)
            first += len(index)
    return np.concatenate(owners), np.concatenate(pieces)


def _depth(solids, points):
    """Depth of ``points`` in the union of the solids: the greatest of the
    signed depths (positive inside) in each, which the union's is at least."""
    return np.max([s.depth(points) for s in solids], axis=0)


class Solid:
    """A part in the body frame: its pieces and its signed depth."""

    def __init__(self, part):
        self.shape = part.shape
        m = part.matrix()
        self.rotation, self.centre = m[:3, :3], m[:3, 3]
        if isinstance(self.shape, Mesh):
            self.corners = self.shape.corners() @ self.rotation.T + self.centre

    def _local(self, points):
        return (points - self.centre) @ self.rotation

    def depth(self, points):
        shape = self.shape
        if isinstance(shape, Mesh):
            distance = point_triangle_distances(points, self.corners)
            inside = winding_numbers(points, self.corners) > INSIDE_WINDING
            return np.where(inside, distance, -distance)
        p = self._local(points)
        if isinstance(shape, Sphere):
            return shape.radius - np.linalg.norm(p, axis=1)
        if isinstance(shape, Box):
            q = np.abs(p) - shape.half
        else:
            q = np.stack([np.hypot(p[:, 0], p[:, 1]) - shape.radius,
                          np.abs(p[:, 2]) - shape.length / 2], axis=1)
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        return -(outside + np.minimum(q.max(axis=1), 0.0))

    def pieces(self, size):
        """Convex pieces of at most ``size`` across, as corner arrays ``(P, K, 3)``."""
        shape = self.shape
        if isinstance(shape, Mesh):
            return [subdivided(self.corners, size)]
        if isinstance(shape, Box):
            counts = [max(1, math.ceil(s / (size / math.sqrt(3)))) for s in shape.size]
            edges = [np.linspace(-h, h, n + 1) for h, n in zip(shape.half, counts)]
            cells = _cells(*edges)
        else:
            cells = _cylinder_cells(shape, size)
        return [cells @ self.rotation.T + self.centre]


def _cells(xs, ys, zs):
    """Corners ``(P, 8, 3)`` of the boxes between consecutive edges."""
    lo = np.stack(np.meshgrid(xs[:-1], ys[:-1], zs[:-1], indexing="ij"), -1).reshape(-1, 3)
    hi = np.stack(np.meshgrid(xs[1:], ys[1:], zs[1:], indexing="ij"), -1).reshape(-1, 3)
    pick = np.array([[(k >> a) & 1 for a in range(3)] for k in range(8)], dtype=bool)
    return np.where(pick[None], hi[:, None], lo[:, None])


def _cylinder_cells(shape, size):
    """Cells of a cylinder's volume in (r, angle, z), each the convex hull of
    8 corners that holds its piece: the outer corners at ``r / cos(half the
    cell's angle)``, so that the chord between them is tangent to the arc."""
    step = size / math.sqrt(3)
    rings = max(1, math.ceil(shape.radius / step))
    sectors = max(8, math.ceil(2 * math.pi * shape.radius / step))
    layers = max(1, math.ceil(shape.length / step))
    half_angle = math.pi / sectors
    r = np.linspace(0.0, shape.radius, rings + 1)
    angle = np.linspace(0.0, 2 * math.pi, sectors + 1)
    z = np.linspace(-shape.length / 2, shape.length / 2, layers + 1)
    corners = []
    for i in range(rings):
        inner, outer = r[i], r[i + 1] / math.cos(half_angle)
        for j in range(sectors):
            for k in range(layers):
                corners.append([(radius * math.cos(a), radius * math.sin(a), h)
                                for radius in (inner, outer)
                                for a in (angle[j], angle[j + 1])
                                for h in (z[k], z[k + 1])])
    return np.array(corners)


def subdivided(triangles, size):
    """Sub-triangles ``(P, 3, 3)`` of ``triangles (T, 3, 3)``, none with an
    edge longer than ``size``: each split at the middle of its longest edge
    until it is small enough."""
    done, todo = [], np.asarray(triangles, dtype=float)
    while len(todo):
        edges = np.linalg.norm(todo - np.roll(todo, -1, axis=1), axis=-1)  # ab, bc, ca
        small = edges.max(axis=1) <= size
        done.append(todo[small])
        todo, edges = todo[~small], edges[~small]
        # each triangle turned so that its longest edge is (a, b), then halved
        turn = (np.argmax(edges, axis=1)[:, None] + np.arange(3)[None]) % 3
        a, b, c = np.moveaxis(np.take_along_axis(todo, turn[..., None], axis=1), 1, 0)
        middle = (a + b) / 2
        todo = np.concatenate([np.stack([a, middle, c], 1), np.stack([middle, b, c], 1)])
    return np.concatenate(done)


def winding_numbers(points, triangles):
    """The generalized winding number of a closed triangle surface about
    each point: 1 inside, 0 outside (van Oosterom and Strackee's solid angle)."""
    total = np.zeros(len(points))
    rows = max(1, _CHUNK // (3 * len(triangles)))
    for start in range(0, len(points), rows):
        a, b, c = (triangles[None, :, k] - points[start:start + rows, None]
                   for k in range(3))
        la, lb, lc = (np.linalg.norm(v, axis=-1) for v in (a, b, c))
        numerator = np.einsum("ijk,ijk->ij", a, np.cross(b, c))
        denominator = (la * lb * lc + np.einsum("ijk,ijk->ij", a, b) * lc
                       + np.einsum("ijk,ijk->ij", b, c) * la
                       + np.einsum("ijk,ijk->ij", c, a) * lb)
        total[start:start + rows] = np.abs(
            np.arctan2(numerator, denominator).sum(axis=1)) / (2 * math.pi)
    return total


def point_triangle_distances(points, triangles):
    """The distance from each point ``(M, 3)`` to the nearest of
    ``triangles (T, 3, 3)``: ``(M,)``."""
    out = np.empty(len(points))
    rows = max(1, _CHUNK // (3 * len(triangles)))
    for start in range(0, len(points), rows):
        p = points[start:start + rows, None, :]
        closest = closest_points_on_triangles(p, triangles[None])
        out[start:start + rows] = np.linalg.norm(closest - p, axis=-1).min(axis=1)
    return out


def closest_points_on_triangles(p, triangles):
    """The point of each triangle ``(..., 3, 3)`` nearest ``p (..., 3)``,
    by the Voronoi regions of its corners, edges and face (Ericson, 5.1.5)."""
    a, b, c = triangles[..., 0, :], triangles[..., 1, :], triangles[..., 2, :]
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = _dot(ab, ap), _dot(ac, ap)
    bp, cp = p - b, p - c
    d3, d4 = _dot(ab, bp), _dot(ac, bp)
    d5, d6 = _dot(ab, cp), _dot(ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        denominator = va + vb + vc
        v, w = vb / denominator, vc / denominator
        face = a + ab * v[..., None] + ac * w[..., None]
        t_ab = d1 / (d1 - d3)
        t_ac = d2 / (d2 - d6)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
    result = face
    regions = [  # (condition, point): Ericson's tests in reverse, the first wins
        ((va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0), b + (c - b) * _safe(t_bc)[..., None]),
        ((vb <= 0) & (d2 >= 0) & (d6 <= 0), a + ac * _safe(t_ac)[..., None]),
        ((d6 >= 0) & (d5 <= d6), c),
        ((vc <= 0) & (d1 >= 0) & (d3 <= 0), a + ab * _safe(t_ab)[..., None]),
        ((d3 >= 0) & (d4 <= d3), b),
        ((d1 <= 0) & (d2 <= 0), a),
    ]
    for condition, point in regions:
        result = np.where(condition[..., None], point, result)
    bad = ~np.isfinite(result).all(axis=-1)
    if bad.any():   # a degenerate triangle: its nearest corner
        near = np.argmin(np.linalg.norm(triangles - p[..., None, :], axis=-1), axis=-1)
        result = np.where(bad[..., None], np.take_along_axis(
            triangles, near[..., None, None], axis=-2)[..., 0, :], result)
    return result


def _dot(u, v):
    return np.einsum("...k,...k->...", u, v)


def _safe(t):
    return np.where(np.isfinite(t), np.clip(t, 0.0, 1.0), 0.0)
