"""The field of the fixed obstacles (``obstacle_field``): bounds that hold.

* Where a link's root sphere lies in a cell whose bound says the link is
  clear of the cell's fixed obstacles, FCL asked directly (the test's own
  meshes and poses, the floor by the link's lowest vertex) finds the link
  at least that far from each of them. The root centres are placed by the
  test's DH matrices and the cells read as the module documents them.
* The field covers exactly the pairs of a moving link and a fixed object.
* With the field the compiled check gives the same answers as without it
  (every mode) and as numpy, which has none.
"""

import os

import numpy as np
import pytest

from collision_oracle import (CELL, LINKS, ROOT, CellOracle, link_frames, link_meshes,
                              random_configurations, transformed)

from dq_fk import CollisionModel, Scene

URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
FIXTURE = os.path.join(ROOT, "meshes", "scene", "fixture.stl")
FIXED = {"floor", "pedestal", "table", "part", "post", "fixture"}


@pytest.fixture(scope="module")
def layout():
    pytest.importorskip("numba")
    model, scene = CollisionModel.from_urdf(URDF), Scene.from_file(CELL)
    return model, scene, model._layout(scene)


def _bounds(layout, q):
    """``{link: (N,)}``: each link's field bound (less its root's radius) at
    ``q``, the root placed by the test's DH frames; NaN outside the grid."""
    field_of, _, grid, index, values = layout.field()
    frames = link_frames(q)
    names = [b.name for b in layout.placement.bodies if b.spheres is not None]
    out = {}
    for b, f in enumerate(field_of):
        if f < 0:
            continue
        root = layout.body_root[b]
        k = LINKS.index(names[b])
        centres = np.array([transformed(m, layout.node_centre[root]) for m in frames[:, k]])
        cell = np.floor((centres - grid[f, :3]) / grid[f, 3]).astype(np.int64)
        shape = index[f, 1:]
        inside = np.all((cell >= 0) & (cell < shape), axis=1)
        cell = np.clip(cell, 0, shape - 1)
        flat = (cell[:, 0] * shape[1] + cell[:, 1]) * shape[2] + cell[:, 2]
        found = values[index[f, 0] + flat] * grid[f, 4] - layout.node_radius[root]
        out[names[b]] = np.where(inside, found, np.nan)
    return out


def test_the_field_covers_the_pairs_of_a_link_and_a_fixed_object(layout):
    _, _, layout = layout
    pair_body = layout.field()[1]
    covered = {layout.pair_names[p] for p in np.flatnonzero(pair_body >= 0)}
    expected = {(a, b) for a, b in layout.pair_names if b in FIXED}
    assert covered == expected and len(covered) == 41


def test_where_the_field_says_clear_fcl_finds_the_links_that_far_apart(layout):
    pytest.importorskip("fcl")
    import fcl
    _, _, layout = layout
    q = random_configurations(4000, 1717)
    bounds = _bounds(layout, q)
    oracle = CellOracle(link_meshes(), FIXTURE)
    checked = 0
    for link, bound in bounds.items():
        assert np.isnan(bound).mean() < 0.01         # the roots mostly stay in the grid
        clear = np.flatnonzero(bound > 0)
        chosen = np.concatenate([clear[np.argsort(bound[clear])[:40]], clear[:20]])
        others = [b for a, b in oracle.pairs if a == link and b in FIXED]
        frames = link_frames(q[chosen])
        for n, row in enumerate(chosen):
            oracle.place(frames[n])
            for name in others:
                if oracle.floor and name == oracle.floor[0]:
                    k = LINKS.index(link)
                    exact = transformed(frames[n, k], oracle.vertices[link])[:, 2].min() \
                        - oracle.floor[1]
                else:
                    exact = fcl.distance(oracle.links[link], oracle.objects[name],
                                         fcl.DistanceRequest(), fcl.DistanceResult())
                assert exact >= bound[row], (link, name, q[row].tolist(), exact, bound[row])
                checked += 1
    assert checked > 1000


def test_with_the_field_the_compiled_check_answers_as_without_it(layout):
    from dq_fk.collision import compiled
    model, scene, layout = layout
    q = random_configurations(3000, 77)
    frames = layout.frames(q, "numba")
    for mode in (compiled.ANY, compiled.MINIMUM, compiled.PAIRS, compiled.BOUNDS):
        cap = np.full(len(q), 0.05) if mode == compiled.PAIRS else None
        without = compiled.check(frames, layout.arrays(), mode, cap, 0.04, 0.005, q,
                                 layout.tables())
        using = compiled.check(frames, layout.arrays(), mode, cap, 0.04, 0.005, q,
                               layout.tables(), layout.field())
        if mode == compiled.ANY:
            assert np.array_equal(without[0] <= 0, using[0] <= 0)
        else:
            assert np.array_equal(without[0], using[0])
            if without[2] is not None:
                assert np.array_equal(without[2], using[2])
    few = q[:300]
    assert np.array_equal(model.may_collide(few, scene, backend="numba"),
                          model.may_collide(few, scene, backend="numpy"))
