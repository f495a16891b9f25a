"""A sphere that cuts into a link mesh collides with a positive depth.

python-fcl 0.7 reports the penetration depth of a sphere and a mesh
(BVH of triangles) negative (seen: -0.0003 for 0.3 mm), where its other
shape pairs report it positive. Read as it came, a sphere 0.3 mm into
link_6 had depth -0.0003 and a clearance of +0.3 mm: clear. The oracle
is geometry: the sphere is placed by the test so that the vertex of
link_6 farthest along a direction (its mesh read by trimesh, placed by
DH matrices) lies ``DEPTH`` inside it; FCL's plain collide (no contacts
asked) says they collide.
"""

import os

import numpy as np
import pytest

from collision_oracle import ROOT, link_frames, link_meshes, transformed

fcl = pytest.importorskip("fcl")

from dq_fk import CollisionModel  # noqa: E402
from dq_fk.algebra.dual_quaternion import dq_from_matrix  # noqa: E402
from dq_fk.collision.geometry import Part, Sphere  # noqa: E402
from dq_fk.collision.scene import Obstacle, Scene  # noqa: E402

URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
RADIUS, DEPTH = 0.003, 0.0003
# joint_6 turned so that an edge of link_6 leads along the direction
Q = np.radians([10.0, 5.0, -5.0, 0.0, 90.0, 45.0])


@pytest.mark.parametrize("direction", [(1.0, 0.0, 0.0), (0.6, 0.8, 0.0), (0.0, 0.0, -1.0)])
def test_a_sphere_into_link_6_collides_by_its_depth(direction):
    direction = np.asarray(direction) / np.linalg.norm(direction)
    vertices = transformed(link_frames(Q)[0, 6], link_meshes()["link_6"][0])
    tip = vertices[np.argmax(vertices @ direction)]
    centre = tip + direction * (RADIUS - DEPTH)
    pin = np.eye(4)
    pin[:3, 3] = centre
    scene = Scene([Obstacle("pin", Part(Sphere(RADIUS), dq_from_matrix(pin)))],
                  source="test")
    mesh = link_meshes()["link_6"]
    bvh = fcl.BVHModel()
    bvh.beginModel(len(mesh[0]), len(mesh[1]))
    bvh.addSubModel(mesh[0], mesh[1])
    bvh.endModel()
    frame = link_frames(Q)[0, 6]
    link = fcl.CollisionObject(bvh, fcl.Transform(frame[:3, :3], frame[:3, 3]))
    ball = fcl.CollisionObject(fcl.Sphere(RADIUS), fcl.Transform(np.eye(3), centre))
    assert fcl.collide(link, ball, fcl.CollisionRequest(), fcl.CollisionResult())

    model = CollisionModel.from_urdf(URDF)
    contacts = [c for c in model.collisions(Q, scene) if "pin" in (c.a, c.b)]
    assert [(c.a, c.b) for c in contacts] == [("link_6", "pin")]
    # the deepest point of the mesh in the sphere: the vertex, or a face near it
    assert 0.0 < contacts[0].depth <= DEPTH + 1e-9
    assert contacts[0].depth == pytest.approx(DEPTH, abs=1e-4)
    clearance = model.clearance(Q, scene)
    assert clearance.distance == pytest.approx(-contacts[0].depth)
    assert model.pair_distances(Q, [model.pair_names(scene).index(("link_6", "pin"))],
                                scene)[0] == pytest.approx(-contacts[0].depth)
