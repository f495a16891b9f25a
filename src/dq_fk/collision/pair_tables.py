"""Tables of bounds on the sphere distance of link pairs two joints apart.

Two links with exactly two revolute joints between them, one the other's
ancestor (LIRL15's ``link_4`` and ``link_6``: ``joint_5``, ``joint_6``;
``link_2`` and ``link_4``: ``joint_3``, ``joint_4``), are as far apart as
those two angles say: the other joints move them together. Walking the
wrist's sphere trees (304 against 72 spheres, 2-3 cm apart) to prove them
clear was two thirds of the compiled batch check; a table over the two
angles answers in one look-up.

A table cuts each joint's range into cells (a range of 2 pi or more: the
angle modulo 2 pi). A cell holds a lower and an upper bound on the pair's
least sphere distance anywhere in it: the distance at its centre (a walk
to within ``WALK_TOLERANCE``), less and plus the most any sphere centre
of the far link can move relative to the near one within the cell,
``r1 h1 + r2 h2`` for half widths ``h`` and ``r`` the largest distance of
a centre from each axis (a point at ``r`` from an axis turned by ``h``
moves at most ``r h``), and ``ROUNDING``. The spheres enclose the links:
where a lower bound is above 0, the spheres are clear and so is the exact
geometry.

The compiled walk (``compiled``) skips a pair whose lower bound is above
what it still looks for, and, asked whether anything touches, takes an
upper bound at or below 0 as a yes; for the exact clearance's bounds
(``BOUNDS``) it takes a cell's lower bound where the cell's bounds are
within the tolerance asked for. Its answers are what the walk would give
(the numpy backend, which has no tables, gives the same). The tables are
made when the compiled backend first checks a layout and kept for the same
spheres and joints; with them, the orders in which the walk takes the pairs
(``_orders``: the answers do not depend on it).
"""

import math
from collections import OrderedDict

import numpy as np

from .sphere_checks import rotations

# m: what the look-up's arithmetic may differ from the walk's (both in
# float64, ~1e-15 m at the arm's size), taken off every bound.
ROUNDING = 1e-6
# m: a joint's cells are narrow enough that its share of a cell's margin
# is at most this; ...
MARGIN = 0.001
# ... but at most this many cells a joint.
MOST_CELLS = 512
# m: how far below a pair's least sphere distance its bound for the exact
# clearance may be (``sphere_checks.BOUNDS``). The sphere walk stops refining
# a pair there; a looser bound only means an exact distance more (GJK on
# convex pieces, ~5 us). A table whose cells' two bounds are this close
# gives it without a walk, and is then made narrow everywhere.
BOUND_TOLERANCE = 0.005
# m: a cell's centre is asked to within this (a walk to the exact least
# distance would take several times longer to make the tables).
WALK_TOLERANCE = 0.0005
# The cells are first asked COARSE x COARSE at a time (``_bounds``).
COARSE = 8
CHUNK = 8192
KEPT = 8
ORDER_SAMPLES = 1024
_kept = OrderedDict()
_kept_orders = OrderedDict()


def tables(layout):
    """The kernels' table arrays of ``layout`` (``compiled.check``'s
    ``tables``): ``(table of each sphere pair or -1 (P,), [value offset,
    joint column, joint column, cells, cells] (T, 5), [start, cell width,
    start, cell width, periodic, periodic] (T, 6), values, the orders in
    which to ask the pairs (2, P): see ``_orders``, each cell's verdict
    for ``ANY`` (``_verdicts``))``."""
    of = np.full(len(layout.sphere_pairs), -1, dtype=np.int64)
    index, grid, values = [], [], []
    for p, (a, b) in enumerate(layout.pair_bodies[:len(layout.sphere_pairs)]):
        chain = _two_joint_chain(layout.placement.tree, a, b)
        if chain is None:
            continue
        made = _table(layout, p, chain)
        of[p] = len(index)
        index.append([sum(v.size for v in values), made[0][0], made[0][1],
                      made[1].shape[0], made[1].shape[1]])
        grid.append(made[2])
        values.append(made[1].ravel())
    values = np.concatenate(values) if values else np.zeros(0)
    return (of, np.array(index, dtype=np.int64).reshape(-1, 5),
            np.array(grid, dtype=float).reshape(-1, 6), values, _orders(layout),
            _verdicts(values))


def _verdicts(values):
    """Per cell, what asking whether the spheres touch needs of it: 0 clear
    (lower bound above 0), 1 touching (upper bound at most 0), 2 the walk's;
    bytes, a sixteenth of the values (random configurations read them all
    over: the values missed the cache)."""
    lower, upper = values[0::2], values[1::2]
    return np.where(lower > 0.0, 0, np.where(upper <= 0.0, 1, 2)).astype(np.int8)


def _orders(layout):
    """``(2, P)``: the pairs in the order to ask them whether they touch (those
    that touch most often first: the walk stops at the first that does), and
    for the least distance (the nearest most often first: the others are
    then cut off at their roots), at random configurations within the limits.
    Kept by the layout's arrays: a program's scenes with an object picked up
    or put down are new layouts, the same at each check of the program, and
    the orders took ~0.25 s each. (An order changes how fast an answer comes,
    never the answer.)"""
    return kept_by_layout(_kept_orders, layout, _sampled_orders)


def kept_by_layout(kept, layout, make):
    """``make(layout)``, kept in ``kept`` (the last ``KEPT``) by the
    layout's arrays and joint limits: what it depends on."""
    key = b"".join(np.ascontiguousarray(a).tobytes() for a in layout.arrays()) + \
        np.asarray(layout.placement.tree.lower_limits).tobytes() + \
        np.asarray(layout.placement.tree.upper_limits).tobytes()
    if key not in kept:
        kept[key] = make(layout)
        while len(kept) > KEPT:
            kept.popitem(last=False)
    return kept[key]


def _sampled_orders(layout):
    from . import compiled
    tree = layout.placement.tree
    low = np.where(np.isfinite(tree.lower_limits), tree.lower_limits, -math.pi)
    high = np.where(np.isfinite(tree.upper_limits), tree.upper_limits, math.pi)
    q = np.random.default_rng(0).uniform(low, high, (ORDER_SAMPLES, len(low)))
    distances = compiled.check(layout.frames(q, "numba"), layout.arrays(),
                               compiled.PAIRS)[2]
    if not distances.shape[1]:
        return np.zeros((2, 0), dtype=np.int64)
    nearest = np.bincount(np.argmin(distances, axis=1), minlength=distances.shape[1])
    return np.array([np.argsort(-(distances <= 0.0).mean(axis=0), kind="stable"),
                     np.lexsort((np.median(distances, axis=0), -nearest))])


def _two_joint_chain(tree, a, b):
    """``(near body, far body, first joint, second joint, the joints between
    them)`` when the links of bodies ``a``, ``b`` are joined through exactly
    two commanded revolute joints, one link the other's ancestor; else None."""
    if a.kind != "link" or b.kind != "link":
        return None
    parent = {j.child: j for j in tree.joints}
    for near, far in ((a, b), (b, a)):
        between, link = [], far.carrier
        while link != near.carrier and link in parent:
            between.append(parent[link])
            link = parent[link].parent
        if link != near.carrier:
            continue
        movable = [j for j in between if j.type != "fixed"]
        if len(movable) != 2 or any(j.type not in ("revolute", "continuous") or j.mimic
                                    for j in movable):
            return None
        return near, far, movable[1], movable[0], between
    return None


def _table(layout, p, chain):
    """``((column, column), bounds (n1, n2, 2), grid (6,))`` of sphere pair ``p``."""
    tree = layout.placement.tree
    near, far, first, second, between = chain
    columns = (tree.joint_names.index(first.name), tree.joint_names.index(second.name))
    radii = _radii(tree, far, first, second)
    axes = []
    for joint, radius in zip((first, second), radii):
        periodic = not joint.upper - joint.lower < 2 * math.pi
        start, extent = (-math.pi, 2 * math.pi) if periodic else (joint.lower,
                                                                   joint.upper - joint.lower)
        cells = math.ceil(extent * radius / (2 * MARGIN) / COARSE) * COARSE
        axes.append((start, extent / min(MOST_CELLS, max(COARSE, cells)),
                     min(MOST_CELLS, max(COARSE, cells)), periodic))
    # what the bounds depend on: the two links' spheres, the joints between, the cells
    key = (near.spheres[0].tobytes(), near.spheres[1].tobytes(), far.spheres[0].tobytes(),
           far.spheres[1].tobytes(), tuple((j.origin.tobytes(), tuple(j.axis), j.type)
                                           for j in between), tuple(axes))
    if key not in _kept:
        _kept[key] = _bounds(layout, p, columns, axes, radii)
        while len(_kept) > KEPT:
            _kept.popitem(last=False)
    grid = [axes[0][0], axes[0][1], axes[1][0], axes[1][1], axes[0][3], axes[1][3]]
    return columns, _kept[key], np.array(grid, dtype=float)


def _radii(tree, far, first, second):
    """``(r1, r2)``: the most a sphere centre of ``far`` lies from the first
    joint's axis whatever the second's angle (from the point of the second
    axis nearest the first joint's origin: that distance and its distance
    to any centre stay as the joints turn), and from the second's axis."""
    rotation, translation = rotations(tree.fk(np.zeros(len(tree.joint_names)),
                                              backend="numpy"))

    def axis(joint):
        k = tree.link_index(joint.child)
        direction = rotation[k] @ np.asarray(joint.axis, dtype=float)
        return translation[k], direction / np.linalg.norm(direction)
    k = tree.link_index(far.carrier)
    centres = far.spheres[0] @ rotation[k].T + translation[k]    # a link's body is the link
    o1, _ = axis(first)
    o2, u2 = axis(second)
    foot = o2 + u2 * np.dot(o1 - o2, u2)
    r1 = np.linalg.norm(centres - foot, axis=1).max() + np.linalg.norm(foot - o1)
    r2 = np.linalg.norm(np.cross(centres - o2, u2), axis=1).max()
    return float(r1), float(r2)


def _bounds(layout, p, columns, axes, radii):
    """``(n1, n2, 2)``: each cell's lower and upper bound on the pair's least
    sphere distance (see the module). Asked first of cells ``COARSE`` times
    wider; a narrow cell inside a wide one whose bounds have one sign keeps
    them (they hold in all of it), the others are asked themselves."""
    (start1, width1, cells1, _), (start2, width2, cells2, _) = axes
    coarse = _at_centres(layout, p, columns, start1, width1 * COARSE, cells1 // COARSE,
                         start2, width2 * COARSE, cells2 // COARSE, radii)
    fine = np.repeat(np.repeat(coarse, COARSE, axis=0), COARSE, axis=1)
    asked = (coarse[..., 0] <= 0) & (coarse[..., 1] > 0)
    if 2 * _margin(radii, width1, width2) + WALK_TOLERANCE <= BOUND_TOLERANCE:
        asked[:] = True      # narrow enough for the exact clearance's bounds: everywhere
    open_ = np.repeat(np.repeat(asked, COARSE, axis=0), COARSE, axis=1)
    rows, cols = np.nonzero(open_)
    if len(rows):
        fine[rows, cols] = _at_centres(layout, p, columns, start1 + rows * width1, width1,
                                       None, start2 + cols * width2, width2, None, radii)
    return fine


def _at_centres(layout, p, columns, start1, width1, cells1, start2, width2, cells2, radii):
    """Lower and upper bounds of cells of widths ``width1, width2``: a grid
    of ``cells1 x cells2`` from ``start1, start2``, or (cells None) the
    cells starting at each ``start1[k], start2[k]``."""
    from . import compiled
    if cells1 is None:
        centre1, centre2 = start1 + width1 / 2, start2 + width2 / 2
    else:
        centre1 = np.repeat(start1 + (np.arange(cells1) + 0.5) * width1, cells2)
        centre2 = np.tile(start2 + (np.arange(cells2) + 0.5) * width2, cells1)
    q = np.zeros((len(centre1), len(layout.placement.tree.joint_names)))
    q[:, columns[0]], q[:, columns[1]] = centre1, centre2
    arrays = layout.arrays()[:-2] + (layout.sphere_pairs[p:p + 1],
                                     layout.primitive_pairs[:0])
    below = np.empty(len(q))          # the walk's bound, at most WALK_TOLERANCE low
    for begin in range(0, len(q), CHUNK):
        chunk = q[begin:begin + CHUNK]
        below[begin:begin + len(chunk)] = compiled.check(
            layout.frames(chunk, "numba"), arrays, compiled.BOUNDS,
            tolerance=WALK_TOLERANCE)[2][:, 0]
    margin = _margin(radii, width1, width2)
    bounds = np.stack([below - margin, below + WALK_TOLERANCE + margin], -1)
    return bounds if cells1 is None else bounds.reshape(cells1, cells2, 2)


def _margin(radii, width1, width2):
    """The most the pair's sphere distance moves from a cell's centre, and
    the rounding."""
    return radii[0] * width1 / 2 + radii[1] * width2 / 2 + ROUNDING
