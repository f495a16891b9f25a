"""Which joint states the transform publisher publishes: the throttle and ``ignore_timestamp``.

robot_state_publisher 1.15 (``joint_state_listener.cpp``, the ROS 1 node
Debian ships) publishes a JointState when its stamp is at least
``1 / publish_frequency`` after the stamp it last published for the
message's least recently published joint, comparing ``ros::Time`` (integer
nanoseconds); with ``ignore_timestamp`` it publishes every message,
whatever its stamp. Ours (``TransformPublisher``) decides per joint:

* a joint is published when its stamp is at least ``1 / publish_frequency``
  after the stamp it was last published with; one inside that interval is
  dropped, whatever the other joints of the message do;
* joint states exactly ``1 / publish_frequency`` apart are all published,
  as robot_state_publisher publishes them, although the node hands the core
  float seconds (``rospy.Time.to_sec``), which at today's epoch hold a stamp
  to about 0.24 us only (so stamps within half a microsecond of the interval
  count as on it, and stamps less than that apart as one);
* ``ignore_timestamp``: no interval, every later stamp is published; unlike
  robot_state_publisher, an equal or older stamp still is not (it would be
  TF_REPEATED_DATA for tf2, or a step back in time for every listener).

Stamps are built as ROS builds them: integer seconds and nanoseconds from
the epoch of 2023-11-14, turned into float seconds the way ``to_sec`` does.
"""

import os

import numpy as np
import pytest

from dq_fk import KinematicTree
from dq_fk.ros.transform_publisher import TransformPublisher

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TREE = KinematicTree.from_file(os.path.join(ROOT, "urdf", "lirl15.urdf"))
NAMES = TREE.joint_names
EPOCH_NS = 1_700_000_000 * 10 ** 9
MS = 10 ** 6     # ns
US = 10 ** 3


def to_sec(ns):
    """genpy's ``Time.to_sec``: float(secs) + float(nsecs) / 1e9."""
    return float(ns // 10 ** 9) + float(ns % 10 ** 9) / 1e9


class Feed:
    """A TransformPublisher fed joint states as the node feeds it.

    Its clock runs on (a millisecond a message, from an hour after the
    epoch), whatever the stamps do: an older stamp is not a clock jump.
    """

    def __init__(self, **options):
        self.publisher = TransformPublisher(TREE, **options)
        self.now = to_sec(EPOCH_NS) + 3600.0

    def send(self, offsets_ns, names=NAMES):
        """For each stamp (ns after the epoch), the joints published."""
        result = []
        for offset in offsets_ns:
            stamp = to_sec(EPOCH_NS + offset)
            self.now += 0.001
            update = self.publisher.update(names, [0.1] * len(names), stamp, self.now)
            joints = {j.child: j.name for j in TREE.movable_joints}
            result.append({joints[child] for _, child, _ in update.transforms})
        return result


def test_a_joint_state_inside_the_interval_is_dropped():
    feed = Feed(publish_frequency=50.0)      # 20 ms
    offsets = [0, 1 * MS, 10 * MS, 20 * MS - US, 20 * MS, 39 * MS, 40 * MS + 1, 45 * MS]
    got = [bool(joints) for joints in feed.send(offsets)]
    assert got == [True, False, False, False, True, False, True, False]


@pytest.mark.parametrize("frequency", [50.0, 100.0, 30.0, 1000.0])
def test_joint_states_at_the_publish_frequency_are_all_published(frequency):
    """As robot_state_publisher: stamp >= last + interval, to the nanosecond."""
    interval_ns = round(1e9 / frequency)
    feed = Feed(publish_frequency=frequency)
    got = feed.send([k * interval_ns for k in range(1000)])
    assert all(joints == set(NAMES) for joints in got), \
        f"{sum(1 for j in got if not j)} of 1000 dropped"


def test_twice_the_publish_frequency_publishes_every_other():
    feed = Feed(publish_frequency=50.0)
    got = feed.send([k * 10 * MS for k in range(200)])
    assert [bool(joints) for joints in got] == [k % 2 == 0 for k in range(200)]


def test_each_joint_is_throttled_on_its_own_stamps():
    """Per joint. robot_state_publisher decides per message, all or none, by
    the message's least recently published joint: at 20 ms it publishes all
    six (joint 1's last is 20 ms old) and at 25 ms none."""
    feed = Feed(publish_frequency=50.0)
    first, second = NAMES[:3], NAMES[3:]
    assert feed.send([0], first) == [set(first)]
    assert feed.send([5 * MS], second) == [set(second)]      # not held back by the first
    assert feed.send([12 * MS], first) == [set()]
    assert feed.send([20 * MS], NAMES) == [set(first)]       # the others 15 ms after theirs
    assert feed.send([25 * MS], NAMES) == [set(second)]


def test_ignore_timestamp_publishes_every_later_stamp_but_no_repeat():
    feed = Feed(publish_frequency=50.0, ignore_timestamp=True)
    offsets = [0, US, MS, 2 * MS, 2 * MS, MS, 3 * MS]     # ns after the epoch
    got = [bool(joints) for joints in feed.send(offsets)]
    # the repeated stamp and the older one: robot_state_publisher publishes them
    assert got == [True, True, True, True, False, False, True]


def test_the_clock_going_back_forgets_the_stamps():
    """A bag played again: the same stamps come back and are published again."""
    feed = Feed(publish_frequency=50.0)
    first = feed.send([0, 20 * MS, 40 * MS])
    stamp = to_sec(EPOCH_NS)
    update = feed.publisher.update(NAMES, [0.2] * len(NAMES), stamp, feed.now - 100.0)
    assert len(update.transforms) == len(NAMES)
    assert all(joints == set(NAMES) for joints in first)


def test_messages_just_over_the_interval_at_epoch_stamps():
    """Random stamps 20 ms plus or minus a few microseconds apart: the decision
    is robot_state_publisher's (stamp >= last published + interval, in ns)
    but for the half microsecond the float seconds cannot tell."""
    rng = np.random.default_rng(3)
    feed = Feed(publish_frequency=50.0)
    last, stamp = None, 0
    for _ in range(2000):
        stamp += int(rng.integers(20 * MS - 3000, 20 * MS + 3000))
        [joints] = feed.send([stamp])
        gap = None if last is None else stamp - last
        if gap is None or gap >= 20 * MS:
            assert joints == set(NAMES), gap
            last = stamp
        elif gap < 20 * MS - 1000:
            assert joints == set(), gap
        elif joints:          # within a microsecond below: either way
            last = stamp


# -- the trailing edge (issue 21, point 18) ------------------------------------
#
# The throttle dropped a joint state within the interval of the last one
# published, and never published it later: played once, the circle's last
# state (joint_1 = 0) never reached /tf, which ended at -0.00146 rad. Now
# the newest state held back is kept and ``flush`` publishes it, with its
# own stamp, ``trailing_in`` seconds after it came: one interval after it
# falls due, so that a later state, when one comes, is published instead.

def joints_of(update):
    joints = {j.child: j.name for j in TREE.movable_joints}
    return {joints[child] for _, child, _ in update.transforms}


def test_the_newest_state_held_back_is_published_by_flush():
    publisher = TransformPublisher(TREE, publish_frequency=50.0)    # 20 ms
    now = to_sec(EPOCH_NS) + 3600.0
    first = publisher.update(NAMES, [0.1] * 6, to_sec(EPOCH_NS), now)
    assert joints_of(first) == set(NAMES) and first.trailing_in is None
    held = [publisher.update(NAMES, [0.1 + 0.01 * k] * 6, to_sec(EPOCH_NS + k * 4 * MS),
                             now + 0.004 * k) for k in (1, 2, 3)]
    assert all(not u.transforms for u in held)
    # due at 20 ms, 8 ms after the last one came, then an interval more
    assert held[-1].trailing_in == pytest.approx(0.008 + 0.020, abs=1e-6)
    [update] = publisher.flush()
    assert joints_of(update) == set(NAMES)
    assert update.stamp == to_sec(EPOCH_NS + 12 * MS)
    expected = TREE.joint_transforms([0.13] * 6)
    for (_, child, dq), joint in zip(update.transforms, TREE.movable_joints):
        assert child == joint.child
        np.testing.assert_allclose(dq, expected[TREE.movable_joint_names.index(joint.name)],
                                   atol=1e-15)
    assert publisher.latest_positions["joint_1"] == 0.13
    assert publisher.flush() == []            # nothing held any more
    # the throttle now counts from the state flushed
    later = publisher.update(NAMES, [0.2] * 6, to_sec(EPOCH_NS + 30 * MS), now + 0.04)
    assert not later.transforms and later.trailing_in is not None
    due = publisher.update(NAMES, [0.2] * 6, to_sec(EPOCH_NS + 32 * MS), now + 0.05)
    assert joints_of(due) == set(NAMES) and due.trailing_in is None
    assert publisher.flush() == []            # 30 ms: superseded by 32 ms


def test_a_stream_faster_than_the_throttle_leaves_only_its_last_state_to_flush():
    """At twice the publish frequency every other state is published as it
    comes, as before; the states between are superseded, never flushed."""
    feed = Feed(publish_frequency=50.0)
    got = feed.send([k * 10 * MS for k in range(201)])
    assert [bool(joints) for joints in got] == [k % 2 == 0 for k in range(201)]
    assert feed.publisher.flush() == []       # the last, 2000 ms, was published
    feed.send([2005 * MS])
    [update] = feed.publisher.flush()
    assert update.stamp == to_sec(EPOCH_NS + 2005 * MS)


def test_flush_publishes_mimic_joints_and_each_joint_with_its_own_stamp():
    tree = KinematicTree.from_file(os.path.join(ROOT, "test", "urdf", "branchy.urdf"))
    publisher = TransformPublisher(tree, publish_frequency=50.0)
    names = tree.joint_names
    now = 100.0
    publisher.update(names, [0.01] * len(names), 10.0, now)
    publisher.update(names[:2], [0.02] * 2, 10.005, now + 0.005)
    publisher.update(names[2:], [0.03] * (len(names) - 2), 10.010, now + 0.010)
    updates = publisher.flush()
    assert [u.stamp for u in updates] == [10.005, 10.010]
    children = {j.child: j.name for j in tree.movable_joints}
    flushed = [{children[c] for _, c, _ in u.transforms} for u in updates]
    mimics = {j.name for j in tree.movable_joints if j.mimic}
    assert flushed[0] == set(names[:2]) | {m for m in mimics if
                                           tree.joints_by_name[m].mimic[0] in names[:2]}
    assert set(names[2:]) <= flushed[1]
    assert mimics <= flushed[0] | flushed[1]


def test_the_clock_going_back_forgets_what_was_held():
    feed = Feed(publish_frequency=50.0)
    feed.send([0, 5 * MS])
    feed.publisher.update(NAMES, [0.2] * 6, to_sec(EPOCH_NS), feed.now - 100.0)
    assert feed.publisher.flush() == []
