"""The fast model: spheres that enclose the geometry, and the promise they keep.

* The conservative promise on 100,000 random configurations of LIRL15 in
  the cell: every configuration where the exact geometry collides (FCL
  asked directly by the test, with its own meshes, poses and pairs) is one
  the spheres flag. The false-positive rate is printed and bounded.
* The shipped spheres hold every point of the meshes (50,000 random
  points on the triangles per link, drawn by the test, and the vertices) and reach no
  further beyond a link's surface than its stated excess (points on the
  spheres, measured against the meshes by brute force).
* Spheres fitted to a box, a cylinder, a sphere and a mesh enclose them
  (volume and surface samples) within the excess asked for.
* Both backends give the same distances; the YAML file reads back what
  was written, still enclosing.
"""

import os

import numpy as np
import pytest

from collision_oracle import (CELL, LINKS, ROOT, cell_objects, fcl_mesh, fcl_transform,
                              link_frames, link_meshes, point_triangle_distance,
                              random_configurations, srdf_disabled, transformed)

from dq_fk import Scene
from dq_fk.algebra.dual_quaternion import IDENTITY, dq_from_rotation_translation
from dq_fk.algebra.quaternion import quat_from_rpy
from dq_fk.collision.geometry import Box, Cylinder, Mesh, Part, Sphere
from dq_fk.collision.spheres import SphereModel
from dq_fk.description.sphere_files import read_spheres, write_spheres

SPHERES = os.path.join(ROOT, "config", "lirl15_spheres.yaml")
PROMISE_SAMPLES = 100_000
# Of the configurations the exact model clears, the spheres flag at most
# this share (measured: 5.93% in the cell, seed 2024).
FALSE_POSITIVE_MAX = 0.15


def _points_on(triangles, count, rng):
    """``count`` points uniform on the triangles (area-weighted)."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    k = rng.choice(len(triangles), count, p=area / area.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1
    u, v = np.where(flip, 1 - u, u), np.where(flip, 1 - v, v)
    return a[k] + u[:, None] * (b[k] - a[k]) + v[:, None] * (c[k] - a[k])


def _enclosed(points, centres, radii, chunk=20000):
    inside = np.zeros(len(points), dtype=bool)
    for start in range(0, len(points), chunk):
        p = points[start:start + chunk]
        d = np.linalg.norm(p[:, None] - centres[None], axis=-1) - radii[None]
        inside[start:start + chunk] = (d <= 0).any(axis=1)
    return inside


def test_the_shipped_spheres_hold_every_point_of_the_meshes():
    spheres = read_spheres(SPHERES)
    rng = np.random.default_rng(3)
    for link, (vertices, faces) in link_meshes().items():
        centres, radii = spheres.links[link]
        points = np.concatenate([_points_on(vertices[faces], 50_000, rng), vertices])
        inside = _enclosed(points, centres, radii)
        assert inside.all(), (link, points[~inside][:3])


def _outside_solid(points, triangles):
    """Points outside the closed surfaces ``triangles``: a ray along +x
    crosses as many faces out as in (signed crossings, so that the parts a
    link is made of may overlap; a point on a defect counts as outside,
    where the excess is then measured)."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    hits = np.zeros(len(points), dtype=int)
    for start in range(0, len(points), 2000):
        p = points[start:start + 2000, None, :]
        # the ray p + t (1, 0, 0) against each triangle (Moller-Trumbore)
        e1, e2 = b - a, c - a
        direction = np.array([1.0, 0.0, 0.0])
        h = np.cross(direction, e2)
        det = np.sum(e1 * h, -1)
        s = p - a
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.sum(s * h, -1) / det
            qv = np.cross(s, e1)
            v = np.sum(direction * qv, -1) / det
            t = np.sum(e2 * qv, -1) / det
            hit = (np.abs(det) > 1e-12) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
        hits[start:start + 2000] = (hit * np.sign(det)).sum(axis=1)
    return hits == 0


def test_the_shipped_spheres_reach_no_further_than_their_stated_excess():
    spheres = read_spheres(SPHERES)
    rng = np.random.default_rng(4)
    for link, (vertices, faces) in link_meshes().items():
        centres, radii = spheres.links[link]
        stated = spheres.excess[link]
        assert stated <= 0.02 + 1e-9
        triangles = vertices[faces]
        directions = rng.normal(size=(len(radii), 24, 3))
        directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
        points = (centres[:, None] + radii[:, None, None] * directions).reshape(-1, 3)
        outside = _outside_solid(points, triangles)
        reach = point_triangle_distance(points[outside][:, None], triangles[None]).min(axis=1)
        assert reach.max() <= stated + 2e-6, link


def _solid(model, link):
    return model.geometry()[link]


@pytest.mark.parametrize("shape, samples", [
    (Box((0.3, 0.12, 0.05)), "volume"),
    (Cylinder(0.04, 0.2), "volume"),
    (Sphere(0.07), "volume"),
])
def test_fitted_spheres_enclose_primitives_within_the_excess(shape, samples):
    excess = 0.02
    pose = dq_from_rotation_translation(quat_from_rpy([0.3, -0.2, 1.1]), [0.1, -0.2, 0.3])
    fitted = SphereModel.fit({"body": [Part(shape, pose)]}, excess)
    centres, radii = fitted.links["body"]
    assert fitted.excess["body"] <= excess
    rng = np.random.default_rng(8)
    # points of the solid, in the shape's frame, then where the part puts them
    local = rng.uniform(-1, 1, (100_000, 3))
    if isinstance(shape, Box):
        local = local * np.array(shape.size) / 2
        depth = np.min(np.array(shape.size) / 2 - np.abs(local), axis=1)
    elif isinstance(shape, Cylinder):
        local = local * [shape.radius, shape.radius, shape.length / 2]
        keep = np.hypot(local[:, 0], local[:, 1]) <= shape.radius
        local = local[keep]
        depth = np.minimum(shape.radius - np.hypot(local[:, 0], local[:, 1]),
                           shape.length / 2 - np.abs(local[:, 2]))
    else:
        local = local * shape.radius
        local = local[np.linalg.norm(local, axis=1) <= shape.radius]
        depth = shape.radius - np.linalg.norm(local, axis=1)
    from oracle import matrix_of_dq
    m = matrix_of_dq(pose)
    points = local @ m[:3, :3].T + m[:3, 3]
    assert _enclosed(points, centres, radii).all()
    assert depth.min() >= 0
    # every sphere's farthest point is within the excess of the solid
    directions = rng.normal(size=(len(radii), 64, 3))
    directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
    far = ((centres[:, None] + radii[:, None, None] * directions) - m[:3, 3]) @ m[:3, :3]
    if isinstance(shape, Box):
        outside = np.linalg.norm(np.maximum(np.abs(far) - np.array(shape.size) / 2, 0), axis=-1)
    elif isinstance(shape, Cylinder):
        radial = np.maximum(np.hypot(far[..., 0], far[..., 1]) - shape.radius, 0)
        axial = np.maximum(np.abs(far[..., 2]) - shape.length / 2, 0)
        outside = np.hypot(radial, axial)
    else:
        outside = np.maximum(np.linalg.norm(far, axis=-1) - shape.radius, 0)
    assert outside.max() <= excess + 1e-6


def test_fitted_spheres_enclose_a_mesh_within_the_excess():
    meshes = link_meshes()
    vertices, faces = meshes["link_6"]
    mesh = Mesh(vertices, faces)
    fitted = SphereModel.fit({"link_6": [Part(mesh, IDENTITY)]}, 0.01)
    centres, radii = fitted.links["link_6"]
    rng = np.random.default_rng(9)
    points = _points_on(vertices[faces], 100_000, rng)
    assert _enclosed(points, centres, radii).all()
    assert fitted.excess["link_6"] <= 0.01
    assert fitted.encloses("link_6", [Part(mesh, IDENTITY)]) is None
    # a sphere taken away leaves points uncovered, and the check says so
    smaller = SphereModel({"link_6": (centres[1:], radii[1:])})
    assert "is in no sphere" in smaller.encloses("link_6", [Part(mesh, IDENTITY)])


def test_the_sphere_file_reads_back_what_was_written_and_still_encloses(tmp_path):
    meshes = link_meshes()
    vertices, faces = meshes["link_5"]
    part = Part(Mesh(vertices, faces), IDENTITY)
    fitted = SphereModel.fit({"link_5": [part]}, 0.02)
    path = tmp_path / "spheres.yaml"
    write_spheres(str(path), fitted, "lirl15", "a test")
    back = read_spheres(str(path))
    centres, radii = fitted.links["link_5"]
    read_centres, read_radii = back.links["link_5"]
    assert np.abs(read_centres - centres).max() <= 0.5e-6
    assert np.all(read_radii >= radii) and np.all(read_radii - radii <= 3e-6)
    assert back.excess["link_5"] == pytest.approx(fitted.excess["link_5"], abs=1e-4)
    assert back.encloses("link_5", [part]) is None


def test_both_backends_give_the_same_sphere_distances(model):
    pytest.importorskip("numba")
    from dq_fk.collision import sphere_checks
    scene = Scene.from_file(CELL)
    layout = model._layout(scene)
    q = random_configurations(200, 11)
    numpy_run = sphere_checks.run(layout, q, sphere_checks.PAIRS, "numpy")
    numba_run = sphere_checks.run(layout, q, sphere_checks.PAIRS, "numba")
    assert np.abs(numpy_run[2] - numba_run[2]).max() < 1e-12
    assert np.array_equal(
        model.may_collide(q, scene, backend="numpy"), model.may_collide(q, scene, backend="numba"))
    assert model.sphere_clearance(q, scene, backend="numpy") == pytest.approx(
        model.sphere_clearance(q, scene, backend="numba"), abs=1e-12)


def test_a_batch_of_several_chunks_answers_row_for_row_as_numpy(model):
    """The compiled batch runs its chunks on the pool's threads: every row,
    the chunks' edges and the short last chunk among them, where numpy's
    brute force over every sphere pair puts it."""
    pytest.importorskip("numba")
    from dq_fk.collision import sphere_checks
    layout = model._layout(Scene.from_file(CELL))
    step = sphere_checks.CHUNK
    q = random_configurations(2 * step + 301, 29)
    rows = np.unique(np.concatenate([[0, step - 1, step, 2 * step - 1, 2 * step, len(q) - 1],
                                     np.random.default_rng(3).integers(0, len(q), 60)]))
    expected = sphere_checks.run(layout, q[rows], sphere_checks.PAIRS, "numpy")
    for mode in (sphere_checks.MINIMUM, sphere_checks.PAIRS):
        best, pair, pairs = sphere_checks.run(layout, q, mode, "numba")
        assert np.abs(best[rows] - expected[0]).max() < 1e-12
        assert np.array_equal(pair[rows], expected[1])
        if pairs is not None:
            assert pairs.shape == (len(q), layout.pair_count)
            assert np.abs(pairs[rows] - expected[2]).max() < 1e-12
    touching = sphere_checks.run(layout, q, sphere_checks.ANY, "numba")[0] <= 0
    assert np.array_equal(touching[rows], expected[0] <= 0)


def _oracle_collides(q, objects, pairs, meshes, fcl):
    """Per configuration: does any checked pair collide (FCL, prefiltered by
    axis-aligned boxes computed here)?"""
    import fcl as _fcl
    links = {name: _fcl.CollisionObject(fcl_mesh(*meshes[name])) for name in LINKS}
    colliding = np.zeros(len(q), dtype=bool)
    for start in range(0, len(q), 2000):
        frames = link_frames(q[start:start + 2000])
        low, high = {}, {}
        for k, name in enumerate(LINKS):
            vertices = meshes[name][0]
            world = np.einsum("nab,vb->nva", frames[:, k, :3, :3], vertices) \
                + frames[:, k, None, :3, 3]
            low[name], high[name] = world.min(axis=1), world.max(axis=1)
        overlapping = []
        for a, b in pairs:
            low_b, high_b = objects[b][1] if b in objects else (low[b], high[b])
            overlapping.append(np.all((low[a] <= high_b) & (high[a] >= low_b), axis=-1))
        overlapping = np.array(overlapping).T          # (configurations, pairs)
        for i in np.flatnonzero(overlapping.any(axis=1)):
            n = start + i
            placed = set()
            for p in np.flatnonzero(overlapping[i]):
                a, b = pairs[p]
                for name in (a, b):
                    if name in links and name not in placed:
                        links[name].setTransform(fcl_transform(frames[i, LINKS.index(name)]))
                        placed.add(name)
                other = objects[b][0] if b in objects else links[b]
                if _fcl.collide(links[a], other, _fcl.CollisionRequest(), _fcl.CollisionResult()):
                    colliding[n] = True
                    break
    return colliding


def test_where_the_exact_geometry_collides_the_spheres_do_on_100000_configurations(model):
    pytest.importorskip("numba")
    fcl = pytest.importorskip("fcl")
    meshes = link_meshes()
    objects = {}
    infinite = 1e9
    for name, kind, sizes, pose, touch in cell_objects():
        import trimesh
        if kind == "half_space":
            geometry = fcl.Halfspace(np.array([0.0, 0.0, 1.0]), pose[2, 3])
            box = (np.array([-infinite, -infinite, -infinite]),
                   np.array([infinite, infinite, pose[2, 3]]))
            pose = np.eye(4)
        else:
            if kind == "box":
                geometry, half = fcl.Box(*sizes["size"]), np.array(sizes["size"]) / 2
                corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1)
                                    for z in (-1, 1)]) * half
            elif kind == "cylinder":
                geometry = fcl.Cylinder(sizes["radius"], sizes["length"])
                r, h = sizes["radius"], sizes["length"] / 2
                corners = np.array([[x, y, z] for x in (-r, r) for y in (-r, r) for z in (-h, h)])
            else:
                mesh = trimesh.load(os.path.join(ROOT, "meshes", "scene", "fixture.stl"))
                geometry = fcl_mesh(np.array(mesh.vertices), np.array(mesh.faces))
                corners = np.array(mesh.vertices)
            world = transformed(pose, corners)
            box = (world.min(axis=0), world.max(axis=0))
        objects[name] = (fcl.CollisionObject(geometry, fcl_transform(pose)), box, touch)
    disabled = srdf_disabled()
    pairs = [(a, b) for i, a in enumerate(LINKS) for b in LINKS[i + 1:]
             if frozenset((a, b)) not in disabled]
    pairs += [(link, name) for name, (_, _, touch) in objects.items()
              for link in LINKS if link not in touch]
    q = random_configurations(PROMISE_SAMPLES, 2024)
    flagged = model.may_collide(q, Scene.from_file(CELL), backend="numba")
    colliding = _oracle_collides(q, {k: v[:2] for k, v in objects.items()}, pairs, meshes, fcl)
    missed = np.flatnonzero(colliding & ~flagged)
    assert not missed.size, f"the spheres miss collisions at {q[missed[:3]].tolist()}"
    clear = ~colliding
    false_positive = float((flagged & clear).sum() / clear.sum())
    print(f"\n{PROMISE_SAMPLES} configurations: {colliding.sum()} collide (exact), "
          f"{flagged.sum()} flagged by the spheres; false-positive rate "
          f"{100 * false_positive:.2f}% of the {clear.sum()} clear ones")
    assert colliding.sum() > 1000          # the check has collisions to catch
    assert false_positive <= FALSE_POSITIVE_MAX
