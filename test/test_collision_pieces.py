"""The exact clearance's shortcuts keep it exact: convex pieces and sphere bounds.

* A mesh cut into pieces (``collision.convex_pieces``) holds each triangle
  once; LIRL15's wrist has convex pieces and pieces that are not.
* Mesh-mesh distances by pieces (GJK, branch and bound) against FCL's own
  mesh distance called by the test (its meshes read by trimesh, placed by
  4x4 DH matrices): every self-collision pair of LIRL15 and the fixture, on
  seeded random configurations, to ``PIECES_TOLERANCE``; the nearest points
  lie on the test's triangles.
* The compiled clearance (``BOUNDS``: sphere bounds refined only to a
  tolerance, then exact distances in their order) against FCL asked pair by
  pair by the test on 300 seeded configurations of the cell, and the
  compiled bounds against the numpy sphere distances: never above them,
  never more than the tolerance below, ``inf`` only for pairs that cannot be
  the nearest.
"""

import os

import numpy as np
import pytest

from collision_oracle import (CELL, LINKS, ROOT, CellOracle, fcl_mesh, fcl_transform,
                              link_frames, point_triangle_distance, random_configurations,
                              srdf_disabled, transformed)

fcl = pytest.importorskip("fcl")
pytest.importorskip("trimesh")
pytest.importorskip("scipy")

from dq_fk import Scene  # noqa: E402
from dq_fk.collision import convex_pieces  # noqa: E402
from dq_fk.description.mesh_files import read_mesh  # noqa: E402

FIXTURE = os.path.join(ROOT, "meshes", "scene", "fixture.stl")
# GJK between convex pieces stops a little above the true distance (seen:
# 1.7e-6 m at 9 cm, link_2 - link_4), as FCL's mesh-primitive distances (GJK
# too) do; a convex piece is its hull to within PLANE_SLACK (5e-7 m).
PIECES_TOLERANCE = 5e-6
POINT_TOLERANCE = 1e-6        # a nearest point off the test's triangles
SAME_QUERY_TOLERANCE = 5e-6   # as test_collision_exact: two FCL calls, rounding apart


def test_pieces_hold_each_triangle_once_and_the_wrist_has_both_kinds():
    for link in LINKS:
        mesh = read_mesh(os.path.join(ROOT, "meshes", "collision", f"{link}.dae"))
        pieces = convex_pieces.pieces(mesh.vertices, mesh.triangles)
        corners = np.concatenate([p.vertices[p.triangles] for p in pieces])
        expected = mesh.vertices[mesh.triangles]
        assert len(corners) == len(expected)
        key = lambda c: sorted(map(tuple, np.round(c.reshape(-1, 9), 12)))  # noqa: E731
        assert key(corners) == key(expected), link
        if link in ("link_2", "link_5", "link_6"):
            assert [p.convex for p in pieces] == [True], link
    wrist = read_mesh(os.path.join(ROOT, "meshes", "collision", "link_4.dae"))
    kinds = {p.convex for p in convex_pieces.pieces(wrist.vertices, wrist.triangles)}
    assert kinds == {True, False}


def test_a_cube_is_convex_and_an_l_is_not():
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    faces = np.array([[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
                      [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]])
    assert [p.convex for p in convex_pieces.pieces(cube, faces)] == [True]
    dented = cube.copy()
    dented[7] = [0.6, 0.6, 0.6]               # a corner pushed in
    assert [p.convex for p in convex_pieces.pieces(dented, faces)] == [False]
    assert [p.convex for p in convex_pieces.pieces(cube, faces[:-1])] == [False]   # open


def _oracle_pairs():
    disabled = srdf_disabled()
    return [(a, b) for i, a in enumerate(LINKS) for b in LINKS[i + 1:]
            if frozenset((a, b)) not in disabled]


@pytest.mark.parametrize("a, b", _oracle_pairs())
def test_self_collision_distances_by_pieces_are_fcls_mesh_distances(model, meshes, a, b):
    alone = model.with_disabled(frozenset(frozenset((x, y)) for i, x in enumerate(LINKS)
                                          for y in LINKS[i + 1:] if {x, y} != {a, b}))
    objects = {n: fcl.CollisionObject(fcl_mesh(*meshes[n])) for n in (a, b)}
    q = random_configurations(60, sum(map(ord, a + b)))
    frames = link_frames(q)
    checked = 0
    for row, frame in zip(q, frames):
        for n in (a, b):
            objects[n].setTransform(fcl_transform(frame[LINKS.index(n)]))
        if fcl.collide(objects[a], objects[b], fcl.CollisionRequest(), fcl.CollisionResult()):
            continue
        expected = fcl.distance(objects[a], objects[b], fcl.DistanceRequest(),
                                fcl.DistanceResult())
        for backend in ("numpy", "numba"):
            found = alone.clearance(row, backend=backend)
            assert found.pair == (a, b)
            assert found.distance == pytest.approx(expected, abs=PIECES_TOLERANCE), row
            for point, n in zip(found.points, (a, b)):
                vertices, faces = meshes[n]
                triangles = transformed(frame[LINKS.index(n)], vertices)[faces]
                assert point_triangle_distance(point, triangles).min() < POINT_TOLERANCE
        checked += 1
    assert checked >= 20


def test_the_fixture_against_the_links_by_pieces(model, meshes):
    """A scene mesh that is not convex, against every link, as FCL says."""
    import trimesh
    scene = Scene.from_file(CELL)
    oracle = CellOracle(meshes, FIXTURE)
    fixture = oracle.objects["fixture"]
    layout, exact = model._exact(scene)
    index = {body.name: exact.body_index(body) for body in layout.placement.bodies}
    q = random_configurations(40, 23)
    frames = link_frames(q)
    compared = 0
    for row, frame in zip(q, frames):
        oracle.place(frame)
        exact.place(layout.frames(row[None])[0])
        for link in LINKS:
            link_object = oracle.links[link]
            if fcl.collide(link_object, fixture, fcl.CollisionRequest(), fcl.CollisionResult()):
                continue
            expected = fcl.distance(link_object, fixture, fcl.DistanceRequest(),
                                    fcl.DistanceResult())
            d, _, _ = exact.distance(index[link], index["fixture"])
            assert d == pytest.approx(expected, abs=PIECES_TOLERANCE)
            compared += 1
    assert compared > 200
    assert len(trimesh.load(FIXTURE).faces) > 12


def test_the_compiled_clearance_is_fcls_pair_by_pair(model, meshes):
    pytest.importorskip("numba")
    oracle = CellOracle(meshes, FIXTURE)
    scene = Scene.from_file(CELL)
    q = random_configurations(300, 2017)
    frames = link_frames(q)
    found = model.clearance(q, scene, backend="numba")
    clear = 0
    for i in range(len(q)):
        oracle.place(frames[i])
        if oracle.colliding():
            assert found[i].distance < 0
            continue
        assert found[i].distance == pytest.approx(oracle.clearance(),
                                                  abs=SAME_QUERY_TOLERANCE), i
        clear += 1
    assert clear > 150


def test_the_compiled_bounds_bound_the_sphere_distances(model):
    pytest.importorskip("numba")
    from dq_fk.collision import sphere_checks
    from dq_fk.collision.model import BOUND_TOLERANCE
    scene = Scene.from_file(CELL)
    layout = model._layout(scene)
    q = random_configurations(300, 29)
    reach = 2 * layout.largest_excess
    spheres = sphere_checks.run(layout, q, sphere_checks.PAIRS, "numpy")[2]
    bounds = sphere_checks.run(layout, q, sphere_checks.BOUNDS, "numba", reach=reach,
                               tolerance=BOUND_TOLERANCE)[2]
    finite = np.isfinite(bounds)
    assert np.all(bounds[finite] <= spheres[finite] + 1e-12)
    assert np.all(bounds[finite] >= spheres[finite] - BOUND_TOLERANCE - 1e-12)
    # a pair left out is farther than some pair's spheres plus the reach
    upper = (np.maximum(spheres, 0.0) + reach).min(axis=1, keepdims=True)
    assert np.all(spheres[~finite] > np.broadcast_to(upper, spheres.shape)[~finite] - 1e-12)
    assert finite.sum() < 0.5 * finite.size      # most pairs are left out
