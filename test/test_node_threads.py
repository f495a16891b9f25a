"""What the transform publisher's threads share, and what they do with a bug.

* The printed pose and the marker run in timer threads while the
  subscriber thread updates the joint values: the core's
  ``latest_positions`` is a read-only snapshot replaced whole, so a
  reader that took it once keeps one consistent set of values, and the
  pose computed from it is that set's (matrix oracle, 1e-9).
* An exception in the JointState callback or in a timer callback (a bug)
  is logged with its full traceback the first time, then as rate-limited
  one-liners; the callback never raises, so no timer thread ends.
* The timers are made with ``reset=True``, so a clock that jumps back does
  not end them (test/ros/clock_jumps.test shows it on a running graph).
* The stale note says the age of the last joint state.

rospy is imported, but no node is started.
"""

import os
import threading

import numpy as np
import pytest

rospy = pytest.importorskip("rospy", reason="needs Debian's python3-rospy (the venv)")
from sensor_msgs.msg import JointState  # noqa: E402

from dq_fk.algebra.dual_quaternion import position  # noqa: E402
from dq_fk.kinematics.kinematic_tree import KinematicTree  # noqa: E402
from dq_fk.ros import nodes  # noqa: E402
from dq_fk.ros.transform_publisher import TransformPublisher, stale_note  # noqa: E402
from oracle import LIRL15_ROWS, chain_matrices  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
JOINTS = [f"joint_{i}" for i in range(1, 7)]


@pytest.fixture(scope="module")
def tree():
    return KinematicTree.from_file(os.path.join(ROOT, "urdf", "lirl15.urdf"))


def test_a_snapshot_of_the_positions_never_changes_under_its_reader(tree):
    core = TransformPublisher(tree)
    first = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6]
    core.update(JOINTS, first, 1.0, 1.0)
    snapshot = core.latest_positions
    with pytest.raises(TypeError):
        snapshot["joint_1"] = 9.0            # read-only: nobody updates it in place
    core.update(JOINTS, [0.7] * 6, 2.0, 2.0)
    core.update(["joint_3"], [-1.1], 3.0, 3.0)
    assert [snapshot[j] for j in JOINTS] == first
    assert [core.latest_positions[j] for j in JOINTS] == [0.7, 0.7, -1.1, 0.7, 0.7, 0.7]
    # the pose of a snapshot is that snapshot's, whatever came after
    expected = chain_matrices(LIRL15_ROWS, first)[5][:3, 3]
    assert np.abs(position(core.pose_of("link_6", snapshot)) - expected).max() < 1e-9


def test_the_stale_note_says_the_age():
    assert stale_note(3.26) == "   stale: last joint state 3.3 s ago"


class Logged:
    def __init__(self, monkeypatch):
        self.errors, self.warnings = [], []
        monkeypatch.setattr(nodes.rospy, "logerr", self.errors.append)
        monkeypatch.setattr(nodes.rospy, "logwarn", self.warnings.append)


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def bare_node(core):
    """A TransformPublisherNode with no ROS behind it: only what the
    callbacks use."""
    node = object.__new__(nodes.TransformPublisherNode)
    node.core = core
    node.clock = Clock()
    node.warn = nodes.RateLimitedWarnings(clock=node.clock)
    node._core_lock = threading.Lock()     # (the trailing edge's)
    return node


class BrokenCore:
    def update(self, *args):
        return {}["a bug"]


def test_an_exception_in_the_joint_state_callback_is_logged_with_its_traceback(monkeypatch):
    logged = Logged(monkeypatch)
    monkeypatch.setattr(nodes.rospy.Time, "now", staticmethod(lambda: rospy.Time(5)))
    node = bare_node(BrokenCore())
    message = JointState(name=JOINTS, position=[0.0] * 6)
    for _ in range(3):
        node.on_joint_state(message)          # never raises
    assert len(logged.errors) == 1
    assert "Traceback (most recent call last)" in logged.errors[0]
    assert "KeyError: 'a bug'" in logged.errors[0] and ", in update" in logged.errors[0]
    assert logged.warnings == []              # the next two: within the period
    node.clock.now += nodes.WARNING_PERIOD
    node.on_joint_state(message)
    assert len(logged.warnings) == 1 and "Traceback" not in logged.warnings[0]
    assert "KeyError" in logged.warnings[0] and "(2 more like it since)" in logged.warnings[0]


def test_an_exception_in_a_timer_callback_is_logged_and_the_timer_goes_on(monkeypatch):
    logged = Logged(monkeypatch)
    node = bare_node(None)
    calls = []

    def broken():
        calls.append(1)
        raise ZeroDivisionError("a bug in printing")
    tick = node._guarded(broken, "printing the pose")
    tick(None)
    tick(None)                                # a timer thread calls it again: no raise
    assert len(calls) == 2 and len(logged.errors) == 1
    assert "printing the pose" in logged.errors[0] and "Traceback" in logged.errors[0]
    assert "ZeroDivisionError: a bug in printing" in logged.errors[0]


def test_the_timers_go_on_when_the_clock_jumps_back(monkeypatch):
    made = []
    monkeypatch.setattr(nodes.rospy, "Timer", lambda *args, **kwargs: made.append(kwargs))
    bare_node(None)._every(5.0, lambda: None, "the marker")
    assert made == [{"reset": True}]
