"""The fast model's queries over a batch: which configurations the spheres clear.

``run(layout, q, mode, backend)`` takes configurations ``q (N, n)`` and a
``placement.Layout``; the FK kernels give the carriers' poses (dual
quaternions) in chunks of ``CHUNK`` (compiled: a batch of several chunks
on every core, each chunk on one), and the spheres are moved by them:

* ``ANY``: ``best <= 0`` where some spheres touch, else the spheres are
  clear, and so is the exact geometry;
* ``MINIMUM``: the least sphere distance (a lower bound on the exact
  clearance) and the pair it is of;
* ``PAIRS``: also each pair's least sphere distance ``(N, P)`` (with a
  ``cap``, ``inf`` for the pairs farther apart than it: the exact clearance
  needs no more);
* ``BOUNDS``: for the exact clearance, cheaper than ``PAIRS``: each pair's
  lower bound, at most ``tolerance`` below its least sphere distance, or
  ``inf`` where the pair cannot be the nearest (above ``cap``, or farther
  than ``max(d, 0) + reach`` for another pair's ``d``: ``reach`` is the
  most two bodies' spheres reach beyond them, so the exact distance of that
  pair is at most that). The compiled walk stops refining a pair once no
  sphere pair can beat the best by more than the tolerance; numpy computes
  every pair's least distance (tolerance 0).

The numba backend runs ``compiled.check``; the numpy backend computes the
same distances here on arrays (every pair's, then the least), so both give
the same answers to rounding. Distances are signed: negative where spheres
overlap (a box, cylinder, sphere or half-space obstacle is exact: its
signed distance to each sphere's centre, less the radius).
"""

import numpy as np

from ..algebra.backend import check_backend

ANY, MINIMUM, PAIRS, BOUNDS = 0, 1, 2, 3
CHUNK = 8192          # configurations per FK call and kernel run
NUMPY_CHUNK = 64      # configurations per numpy pass (memory)
# A batch of this many configurations makes the layout's obstacle field
# (``obstacle_field``: ~0.15 s, about what it saves the compiled walk over
# half a million configurations); once made, every check of the layout uses it.
FIELD_MIN = 65536


def run(layout, q, mode, backend=None, cap=None, frames=None, reach=np.inf,
        tolerance=0.0):
    """``(best (N,), best pair (N,), pairs (N, P) or None)``; see the module.
    With ``cap (N,)``, ``PAIRS`` reports ``inf`` for the pairs farther apart;
    ``frames``: the carriers' poses of ``q``, if already computed."""
    backend = check_backend(backend)
    q = np.asarray(q, dtype=float)
    count = q.shape[0]
    listed = mode in (PAIRS, BOUNDS)
    step = CHUNK if backend == "numba" else NUMPY_CHUNK
    field = layout.field(make=count >= FIELD_MIN) if backend == "numba" else None
    if 0 < count <= step:      # (one chunk, as a clearance's: its arrays as they come)
        b, p, d = _chunk(layout, q, mode, backend, cap, frames, reach, tolerance, field)
        return b, p, (d if listed else None)
    best = np.empty(count)
    best_pair = np.empty(count, dtype=np.int64)
    pairs = np.empty((count, layout.pair_count)) if listed else None

    def chunks(first, last):
        for start in range(first * step, min(last * step, count), step):
            stop = min(start + step, count)
            b, p, d = _chunk(layout, q[start:stop], mode, backend,
                             None if cap is None else cap[start:stop],
                             None if frames is None else frames[start:stop], reach,
                             tolerance, field, threads=False)
            best[start:stop], best_pair[start:stop] = b, p
            if listed:
                pairs[start:stop] = d
    if backend == "numba":
        # each chunk (FK and check) on one thread of a pool, the cores taking
        # them as they come free: a loop over chunks with the check's threads
        # in each waited at every chunk for the slower core (a shared core's).
        # The pool is not the FK kernels': a chunk's FK may use theirs
        from ..kinematics.kernels.numba_backend import in_parallel
        layout.tables()       # (made once, and the FK kernels, before the threads)
        layout.frames(q[:2], backend)
        chunk_count = -(-count // step)
        in_parallel(chunks, chunk_count, 2, chunk_count, "dq_fk_spheres")
    else:
        chunks(0, -(-count // step))
    return best, best_pair, pairs


def _chunk(layout, q, mode, backend, cap, frames, reach, tolerance, field, threads=True):
    """``run`` of one chunk of configurations (``field``: the layout's, or
    None; ``threads``: the compiled check may use all cores)."""
    chunk = layout.frames(q, backend) if frames is None else frames
    if backend == "numba":
        from .compiled import check
        return check(chunk, layout.arrays(), mode, cap, reach, tolerance, q, layout.tables(),
                     field, threads)
    d = pair_distances(layout, chunk)
    if cap is not None:
        d = np.where(d <= cap[:, None], d, np.inf)
    if mode == BOUNDS and d.shape[1]:
        upper = (np.maximum(d, 0.0) + reach).min(axis=1, keepdims=True)
        d = np.where(d <= upper, d, np.inf)
    p = np.argmin(d, axis=1) if d.shape[1] else np.full(len(q), -1)
    b = d[np.arange(len(q)), p] if d.shape[1] else np.full(len(q), np.inf)
    return b, p, d


def rotations(frames):
    """Rotation matrices ``(..., 3, 3)`` and translations ``(..., 3)`` of dual
    quaternions ``(..., 8)`` (eq. 19 for the translation)."""
    w, x, y, z, dw, dx, dy, dz = np.moveaxis(frames, -1, 0)
    rotation = np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)
    translation = 2 * np.stack([w * dx - dw * x + y * dz - z * dy,
                                w * dy - dw * y + z * dx - x * dz,
                                w * dz - dw * z + x * dy - y * dx], -1)
    return rotation, translation


def world_nodes(layout, frames):
    """Every tree node's centre in the world ``(N, nodes, 3)``."""
    rotation, translation = rotations(frames)
    count = frames.shape[0]
    eye = np.broadcast_to(np.eye(3), (count, 1, 3, 3))
    rotation = np.concatenate([rotation, eye], axis=1)        # the root's slot last
    translation = np.concatenate([translation, np.zeros((count, 1, 3))], axis=1)
    carrier = layout.node_carrier
    return np.einsum("nsab,sb->nsa", rotation[:, carrier], layout.node_centre) \
        + translation[:, carrier]


def signed_distances(layout, k, points):
    """Signed distance of ``points (..., 3)`` to primitive ``k``."""
    local = (points - layout.primitive_translation[k]) @ layout.primitive_rotation[k]
    kind, size = layout.primitive_type[k], layout.primitive_size[k]
    if kind == 3:
        return local[..., 2]
    if kind == 2:
        return np.sqrt(np.sum(local * local, axis=-1)) - size[0]
    if kind == 0:
        q = np.abs(local) - size
    else:
        q = np.stack([np.sqrt(local[..., 0] ** 2 + local[..., 1] ** 2) - size[0],
                      np.abs(local[..., 2]) - size[1]], axis=-1)
    outside = np.sqrt(np.sum(np.maximum(q, 0.0) ** 2, axis=-1))
    return outside + np.minimum(q.max(axis=-1), 0.0)


def pair_distances(layout, frames):
    """Each pair's least sphere distance ``(N, P)``: sphere pairs, then
    primitive pairs, as ``Layout.pair_names``; every sphere of a pair with
    every other (the leaves of the trees)."""
    world = world_nodes(layout, frames)
    radius = layout.node_radius
    leaves = layout.body_leaves
    out = np.empty((frames.shape[0], layout.pair_count))
    for p, (a, b) in enumerate(layout.sphere_pairs):
        sa, sb = leaves[a], leaves[b]
        difference = world[:, sa, None, :] - world[:, None, sb, :]
        d = np.sqrt(np.sum(difference * difference, axis=-1)) \
            - radius[sa][:, None] - radius[sb][None, :]
        out[:, p] = d.reshape(d.shape[0], -1).min(axis=1)
    first = len(layout.sphere_pairs)
    for p, (a, k) in enumerate(layout.primitive_pairs):
        sa = leaves[a]
        out[:, first + p] = (signed_distances(layout, k, world[:, sa]) - radius[sa]).min(axis=1)
    return out
