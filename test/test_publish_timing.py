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
