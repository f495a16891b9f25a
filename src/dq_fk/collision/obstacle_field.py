"""A distance field of the fixed obstacles: one look-up proves a body clear of all of them.

Most of the compiled batch check's pairs are a moving body against an
obstacle that no joint moves (in LIRL15's cell 41 of 51), and most are
apart at their roots: testing each root against each obstacle was most of
the check's time. For each group of moving bodies checked against the
same fixed obstacles, a grid over where their roots go holds, per cell, a
lower bound on the signed distance from any point of the cell to the
nearest of those obstacles: the distance at the cell's centre (to each
primitive exactly, as the walk measures it; to a fixed body's spheres)
less half the cell's diagonal (a distance is 1-Lipschitz) and
``ROUNDING``, stored rounded down to a whole ``UNIT`` (int16: LIRL15's
grids are ~0.5 MB, and random configurations read them all over). A body
whose root sphere's centre lies in a cell whose bound, less the root's
radius, is above what the walk still looks for has every pair with those
obstacles beyond it: the walk would find nothing there either, so the
answers do not change (the numpy backend, which has no field, gives the
same). (``base_link``, which no joint moves, taken as an obstacle of the
wrist's field too: no gain measured.)

The grid spans the box of the roots' centres at ``SAMPLES`` random
configurations, a cell wider; a centre outside it gets no bound (its pairs
are walked). Made with the tables (``pair_tables``), kept the same way.
"""

import math
from collections import OrderedDict

import numpy as np

from .pair_tables import kept_by_layout
from .sphere_checks import rotations, signed_distances

CELLS = 64          # cells along the grid's longest side
SAMPLES = 2048
ROUNDING = 1e-6     # m: the look-up's arithmetic against the walk's
UNIT = 1e-4         # m: what a stored value counts (int16: +-3.2 m)
_kept = OrderedDict()


def field(layout):
    """The kernels' field arrays of ``layout``: ``(field of each sphere body
    or -1 (B,), the moving sphere body of each pair with a fixed obstacle
    or -1 (P,), [x0, y0, z0, cell, UNIT] (F, 5), [value offset, nx, ny, nz]
    (F, 4), values (int16, in UNIT))``."""
    return kept_by_layout(_kept, layout, _made)


def _made(layout):
    fixed_slot = len(layout.carriers)
    root_carrier = layout.node_carrier[layout.body_root]
    bodies = len(layout.body_root)
    partners = [([], []) for _ in range(bodies)]       # (fixed sphere bodies, primitives)
    pair_body = np.full(layout.pair_count, -1, dtype=np.int64)
    for p, (a, b) in enumerate(layout.sphere_pairs):
        moving = [x for x in (a, b) if root_carrier[x] != fixed_slot]
        if len(moving) == 1:
            other = b if moving[0] == a else a
            partners[moving[0]][0].append(int(other))
            pair_body[p] = moving[0]
    first = len(layout.sphere_pairs)
    for p, (a, k) in enumerate(layout.primitive_pairs):
        if root_carrier[a] != fixed_slot:
            partners[a][1].append(int(k))
            pair_body[first + p] = a
    groups, field_of = {}, np.full(bodies, -1, dtype=np.int64)
    for b in range(bodies):
        if partners[b][0] or partners[b][1]:
            key = (tuple(sorted(partners[b][0])), tuple(sorted(partners[b][1])))
            field_of[b] = groups.setdefault(key, len(groups))
    grids, index, values = [], [], []
    for (spheres, primitives), f in sorted(groups.items(), key=lambda item: item[1]):
        members = np.flatnonzero(field_of == f)
        origin, cell, shape = _grid(layout, members)
        grids.append([*origin, cell, UNIT])
        index.append([sum(v.size for v in values), *shape])
        values.append(_values(layout, spheres, primitives, origin, cell, shape))
    return (field_of, pair_body, np.array(grids, dtype=float).reshape(-1, 5),
            np.array(index, dtype=np.int64).reshape(-1, 4),
            np.concatenate(values) if values else np.zeros(0, dtype=np.int16))


def _grid(layout, members):
    """``(origin (3,), cell, (nx, ny, nz))``: the box of the roots of bodies
    ``members`` at random configurations, a cell wider on every side."""
    tree = layout.placement.tree
    low = np.where(np.isfinite(tree.lower_limits), tree.lower_limits, -math.pi)
    high = np.where(np.isfinite(tree.upper_limits), tree.upper_limits, math.pi)
    q = np.random.default_rng(1).uniform(low, high, (SAMPLES, len(low)))
    rotation, translation = rotations(layout.frames(q, "numba"))
    roots = layout.body_root[members]
    carrier = layout.node_carrier[roots]
    centres = np.einsum("nrab,rb->nra", rotation[:, carrier], layout.node_centre[roots]) \
        + translation[:, carrier]
    low, high = centres.reshape(-1, 3).min(axis=0), centres.reshape(-1, 3).max(axis=0)
    cell = max(float(np.max(high - low)) / (CELLS - 2), 1e-3)
    shape = tuple(int(n) for n in np.ceil((high - low) / cell).astype(int) + 2)
    return low - cell, cell, shape


def _values(layout, spheres, primitives, origin, cell, shape):
    """Each cell's lower bound on the distance to the obstacles, in whole
    ``UNIT``s rounded down (the product ``value * UNIT`` in floats is within
    1e-15 m of it, inside ``ROUNDING``: it was taken off before)."""
    axes = [origin[k] + (np.arange(shape[k]) + 0.5) * cell for k in range(3)]
    centres = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    nearest = np.full(len(centres), np.inf)
    for k in primitives:
        nearest = np.minimum(nearest, signed_distances(layout, k, centres))
    for b in spheres:
        for n in layout.body_leaves[b]:
            gap = np.linalg.norm(centres - layout.node_centre[n], axis=1) - \
                layout.node_radius[n]
            nearest = np.minimum(nearest, gap)
    bound = nearest - cell * math.sqrt(3) / 2 - ROUNDING
    # (clipped below: still a lower bound; above 3.2 m, smaller than it is)
    return np.clip(np.floor(bound / UNIT), -32768, 32767).astype(np.int16)
