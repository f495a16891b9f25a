"""The collision monitor and the teleop's refusal, without ROS.

``CollisionMonitor`` checks only the newest of the joint states it was
given, and says which links collide and which come within the warning
distance, as FCL asked by the test (its own meshes, DH matrices, pairs)
finds them. ``ToolTeleop`` with a collision model refuses a reachable
target that puts the arm into the table, and holds the arm.
test/ros/collision_monitor.test runs both nodes.
"""

import math
import os

import numpy as np
import pytest

from collision_oracle import CELL, LINKS, ROOT, CellOracle, link_frames, link_meshes

from dq_fk import Scene
from dq_fk.ros.collision_monitor import CollisionMonitor

fcl = pytest.importorskip("fcl")

FIXTURE = os.path.join(ROOT, "meshes", "scene", "fixture.stl")
NAMES = [f"joint_{i}" for i in range(1, 7)]
HOME = [0.0, 0.0, 0.0, 0.0, math.pi / 2, 0.0]
THROUGH_TABLE = list(np.radians([0, 80, 30, 0, 0, 0]))


def test_the_monitor_checks_the_newest_state_once(model):
    monitor = CollisionMonitor(model, Scene.from_file(CELL))
    assert monitor.check() is None                   # nothing came yet
    for k in range(1000):                            # 1 kHz for a second, say
        monitor.take(NAMES, THROUGH_TABLE if k < 999 else HOME)
    report = monitor.check()
    assert monitor.skipped == 999
    assert not report.in_collision
    np.testing.assert_allclose(monitor.q, HOME)
    assert monitor.check() is None                   # no new state: no new check


def test_the_monitor_names_the_links_fcl_finds_colliding(model):
    oracle = CellOracle(link_meshes(), FIXTURE)
    monitor = CollisionMonitor(model, Scene.from_file(CELL), warning=0.05)
    for q in (THROUGH_TABLE, HOME, list(np.radians([30, 60, 10, 20, 70, 0]))):
        monitor.take(NAMES, q)
        report = monitor.check()
        oracle.place(link_frames(np.array(q))[0])
        colliding = {n for pair in oracle.colliding() for n in pair} & set(LINKS)
        assert report.colliding == colliding
        assert report.in_collision == bool(colliding)
        if not colliding:
            assert report.clearance.distance == pytest.approx(oracle.clearance(), abs=5e-6)


def test_the_monitor_keeps_a_joint_whose_value_is_not_finite(model):
    monitor = CollisionMonitor(model)
    monitor.take(NAMES, HOME)
    monitor.check()
    monitor.take(["joint_2", "joint_3", "not_a_joint"], [float("nan"), 0.1, 5.0])
    monitor.check()
    np.testing.assert_allclose(monitor.q, [0, 0, 0.1, 0, math.pi / 2, 0])


def test_the_teleop_refuses_a_target_in_the_table_and_holds_the_arm(model):
    teleop = pytest.importorskip("dq_fk.ros.teleop")
    arm = teleop.ToolTeleop(model.tree, "tool0", HOME,
                            collision=(model, Scene.from_file(CELL)))
    down = (0.0, 1.0, 0.0, 0.0)                      # tool pointing down
    assert not arm.move_to(((0.8, 0.0, 0.0), down), now=1.0)
    assert arm.failure.startswith("in collision: ") and "table" in arm.failure
    np.testing.assert_allclose(arm.q, HOME)
    assert arm.move_to(((0.8, 0.0, 0.5), down), now=2.0)
    assert arm.failure is None
