"""The tables of the link pairs two joints apart (``pair_tables``): bounds that hold.

* Each cell's lower bound is at most, and its upper bound at least, the
  pair's least sphere distance anywhere in the cell: the spheres read from
  the YAML file by the test, placed by its own DH matrices, every sphere
  against every other in numpy (random configurations, and configurations
  on the cells' edges, where the margin is used up).
* Where a table says the pair is clear, FCL asked directly (the test's own
  meshes and poses) finds the links apart by at least that much.
* With the tables (and the pairs in their orders) the compiled check gives
  the numpy backend's answers (which has neither), on configurations drawn
  where the tables decide and where they leave the pair to the walk.
"""

import os

import numpy as np
import pytest
import yaml

from collision_oracle import (CELL, LIMITS, ROOT, fcl_mesh, fcl_transform, link_frames,
                              link_meshes, random_configurations, transformed)

from dq_fk import CollisionModel, Scene

URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
SPHERES = os.path.join(ROOT, "config", "lirl15_spheres.yaml")
# The two pairs of LIRL15 in the cell with exactly two joints between them.
TABLED = {("link_2", "link_4"): (2, 3), ("link_4", "link_6"): (4, 5)}
# m: the spheres file's radii are written to 1e-6 m; the model may read
# them a little larger than the test does.
READ_TOLERANCE = 1e-5


@pytest.fixture(scope="module")
def layout():
    pytest.importorskip("numba")
    model, scene = CollisionModel.from_urdf(URDF), Scene.from_file(CELL)
    return model, scene, model._layout(scene)


def _spheres():
    with open(SPHERES, encoding="utf-8") as stream:
        document = yaml.safe_load(stream)["collision_spheres"]
    return {link: (np.array([s["center"] for s in spheres]),
                   np.array([s["radius"] for s in spheres]))
            for link, spheres in document.items()}


def _sphere_distance(q, a, b, spheres):
    """The least distance of every sphere of link ``a`` to every one of ``b``."""
    frames = link_frames(q)
    index = {"base_link": 0, **{f"link_{i}": i for i in range(1, 7)}}
    out = np.empty(len(q))
    for n in range(len(q)):
        ca = transformed(frames[n, index[a]], spheres[a][0])
        cb = transformed(frames[n, index[b]], spheres[b][0])
        gap = np.linalg.norm(ca[:, None] - cb[None], axis=-1)
        out[n] = (gap - spheres[a][1][:, None] - spheres[b][1][None]).min()
    return out


def _looked_up(tables, t, q):
    """Lower and upper bounds of table ``t`` at ``q``, read as ``pair_tables``
    documents its arrays (NaN outside the cells)."""
    _, index, grid, values = tables[:4]
    offset, first, second, cells1, cells2 = index[t]
    cell = np.zeros(len(q), dtype=np.int64)
    inside = np.ones(len(q), dtype=bool)
    for axis, (column, cells) in enumerate(((first, cells1), (second, cells2))):
        start, width, periodic = grid[t, 2 * axis], grid[t, 2 * axis + 1], grid[t, 4 + axis]
        angle = q[:, column] - start
        if periodic:
            angle = np.mod(angle, 2 * np.pi)
        inside &= (angle >= 0) & (angle <= cells * width)
        cell = cell * cells + np.clip((angle / width).astype(np.int64), 0, cells - 1)
    found = values[offset + 2 * cell[:, None] + np.arange(2)]
    return np.where(inside[:, None], found, np.nan)


def _on_cell_edges(tables, t, count, rng):
    """Configurations with both joints of table ``t`` near a corner of a cell."""
    _, index, grid = tables[:3]
    q = random_configurations(count, int(rng.integers(1 << 31)))
    for axis in range(2):
        column, cells = index[t, 1 + axis], index[t, 3 + axis]
        start, width = grid[t, 2 * axis], grid[t, 2 * axis + 1]
        edge = start + width * rng.integers(0, cells + 1, count) + rng.uniform(-1e-9, 1e-9, count)
        if grid[t, 4 + axis]:
            edge = np.mod(edge - LIMITS[column, 0], 2 * np.pi) + LIMITS[column, 0]
        q[:, column] = np.clip(edge, *LIMITS[column])
    return q


def _table_of(layout, pair):
    return int(layout.tables()[0][layout.pair_names.index(pair)])


def test_exactly_the_pairs_two_joints_apart_have_tables(layout):
    _, _, layout = layout
    of, index = layout.tables()[:2]
    tabled = {layout.pair_names[p] for p in np.flatnonzero(of >= 0)}
    assert tabled == set(TABLED)
    for pair, columns in TABLED.items():
        assert tuple(index[_table_of(layout, pair), 1:3]) == columns
    for order in layout.tables()[4]:         # the orders of the walk: every pair once
        assert sorted(order) == list(range(layout.pair_count))


@pytest.mark.parametrize("pair", sorted(TABLED))
def test_a_cell_bounds_the_spheres_distance_anywhere_in_it(layout, pair):
    _, _, layout = layout
    tables, t, spheres = layout.tables(), _table_of(layout, pair), _spheres()
    rng = np.random.default_rng(17)
    q = np.concatenate([random_configurations(1500, 1717), _on_cell_edges(tables, t, 1500, rng)])
    bounds = _looked_up(tables, t, q)
    assert not np.isnan(bounds).any()               # the joints' ranges are covered
    distance = _sphere_distance(q, *pair, spheres)
    assert np.all(bounds[:, 0] <= distance + READ_TOLERANCE)
    assert np.all(distance <= bounds[:, 1] + READ_TOLERANCE)
    decided = (bounds[:, 0] > 0) | (bounds[:, 1] <= 0)
    assert decided.mean() > 0.9                     # the tables are worth looking up


@pytest.mark.parametrize("pair", sorted(TABLED))
def test_where_a_table_says_clear_fcl_finds_the_links_that_far_apart(layout, pair):
    fcl = pytest.importorskip("fcl")
    _, _, layout = layout
    tables, t = layout.tables(), _table_of(layout, pair)
    q = random_configurations(4000, 2017)
    lower = _looked_up(tables, t, q)[:, 0]
    clear = np.flatnonzero(lower > 0)
    chosen = np.concatenate([clear[np.argsort(lower[clear])[:150]], clear[:150]])
    meshes = link_meshes()
    objects = {name: fcl.CollisionObject(fcl_mesh(*meshes[name])) for name in pair}
    index = {name: int(name[-1]) for name in pair}
    frames = link_frames(q[chosen])
    for n, row in enumerate(chosen):
        for name in pair:
            objects[name].setTransform(fcl_transform(frames[n, index[name]]))
        exact = fcl.distance(objects[pair[0]], objects[pair[1]], fcl.DistanceRequest(),
                             fcl.DistanceResult())
        assert exact >= lower[row], (q[row].tolist(), exact, lower[row])


def test_with_the_tables_the_compiled_check_answers_as_numpy(layout):
    model, scene, layout = layout
    tables = layout.tables()
    rng = np.random.default_rng(5)
    q = random_configurations(3000, 55)
    bounds = np.stack([_looked_up(tables, _table_of(layout, p), q) for p in TABLED])
    undecided = np.flatnonzero(((bounds[..., 0] <= 0) & (bounds[..., 1] > 0)).any(axis=0))
    chosen = np.concatenate([rng.choice(undecided, 100), np.arange(100)])
    q = q[chosen]
    assert np.array_equal(model.may_collide(q, scene, backend="numba"),
                          model.may_collide(q, scene, backend="numpy"))
    assert model.sphere_clearance(q, scene, backend="numba") == pytest.approx(
        model.sphere_clearance(q, scene, backend="numpy"), abs=1e-12)
