"""The pick-and-place program carries the part, and the checks carry it too.

Between its attach and detach segments the part moves with tool0: placed
by the test as tool0's DH pose now times its pose in tool0 when it was
gripped (4x4 matrices), FCL asked directly says the carried part hits the
post of the blocked cell at the times the model says so; in the cell the
program collides nowhere (50 samples a second), and the part is left
where the program puts it down.
"""

import os

import numpy as np
import pytest

from collision_oracle import CELL, ROOT, cell_objects, fcl_transform, link_frames

from dq_fk import CollisionModel, JointTrajectory, Scene
from dq_fk.algebra.dual_quaternion import matrix_from_dq

fcl = pytest.importorskip("fcl")

URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
PROGRAM = os.path.join(ROOT, "config", "trajectories", "pick_and_place_program.yaml")
BLOCKED = os.path.join(ROOT, "config", "scenes", "lirl15_cell_blocked.yaml")
RATE = 50.0


@pytest.fixture(scope="module")
def setting():
    model = CollisionModel.from_urdf(URDF)
    trajectory = JointTrajectory.from_file(PROGRAM, model.tree.commanded_joints,
                                           model=model.tree)
    times = np.arange(0.0, trajectory.duration, 1 / RATE)
    q = np.array([trajectory.sample_joints(model.tree.commanded_joints, t)[0] for t in times])
    return model, trajectory, times, q


def _check(model, scene, trajectory, times, q):
    """``[contacts]`` per sample time, each stretch with its own scene."""
    found = []
    for start, end, current in model.scenes_along(scene, trajectory):
        inside = (times >= start) & (times < end)
        if inside.any():
            found += list(zip(times[inside], model.collisions(q[inside], current)))
    return sorted(found, key=lambda item: item[0])


def test_the_program_is_clear_of_the_cell_and_leaves_the_part_where_it_puts_it(setting):
    model, trajectory, times, q = setting
    scene = Scene.from_file(CELL)
    stretches = model.scenes_along(scene, trajectory)
    assert [s[:2] for s in stretches] == [(-np.inf, pytest.approx(4.0)),
                                         (pytest.approx(4.0), pytest.approx(9.0)),
                                         (pytest.approx(9.0), np.inf)]
    assert stretches[1][2].obstacle("part").attached_to == "tool0"
    assert all(not contacts for _, contacts in _check(model, scene, trajectory, times, q))
    left = matrix_from_dq(stretches[2][2].obstacle("part").part.pose)
    assert left[:3, 3] == pytest.approx([0.3, 0.8, 0.0575], abs=1e-6)
    assert left[:3, :3] == pytest.approx(np.eye(3), abs=1e-6)


def test_the_carried_part_hits_the_post_when_the_oracle_says_it_does(setting):
    model, trajectory, times, q = setting
    found = _check(model, Scene.from_file(BLOCKED), trajectory, times, q)
    model_hits = {round(t, 6) for t, contacts in found
                  if any({c.a, c.b} == {"part", "post"} for c in contacts)}
    assert model_hits, "the blocked cell must stop the part"
    # the oracle: the part at tool0's pose times its pose in tool0 at the grip
    objects = {name: (kind, sizes, pose) for name, kind, sizes, pose, _ in
               cell_objects(BLOCKED)}
    _, part_size, part_at_start = objects["part"]
    _, post_size, post_pose = objects["post"]
    grip = trajectory.attachments[0][0]
    release = trajectory.attachments[1][0]
    tool_at_grip = link_frames(trajectory.sample_joints(model.tree.commanded_joints, grip)[0])[0, 6]
    part_in_tool = np.linalg.inv(tool_at_grip) @ part_at_start
    part = fcl.CollisionObject(fcl.Box(*part_size["size"]))
    post = fcl.CollisionObject(fcl.Cylinder(post_size["radius"], post_size["length"]),
                               fcl_transform(post_pose))
    frames = link_frames(q)
    oracle_hits = set()
    for t, frame in zip(times, frames):
        if not grip <= t < release:
            continue
        part.setTransform(fcl_transform(frame[6] @ part_in_tool))
        if fcl.collide(part, post, fcl.CollisionRequest(), fcl.CollisionResult()):
            oracle_hits.add(round(t, 6))
    assert model_hits == oracle_hits
