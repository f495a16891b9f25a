"""Fuzzing the node's core: streams of joint states into TransformPublisher.

No ROS: ``TransformPublisher.update(names, positions, stamp, now)`` is what
the node calls for every JointState. Hypothesis draws streams of up to 30
messages that mix valid ones with partial, oversized (thousands of names),
NaN/Inf, huge (1e300, 1.7e308), unknown, duplicate and unicode names, names
and positions of different lengths, empty messages, and zero, repeated,
older and far-future stamps, on a clock that may stand still or jump back.
Three models: URDF mode on test/urdf/branchy.urdf (every joint type, mimic
joints) and on the same file with its joints in reverse order, and DH mode
on urdf/lirl15.urdf with config/lirl15_dh.yaml, with a tf_prefix.

After every stream:

* ``update`` never raised;
* every transform is finite, its translation too, and a unit dual
  quaternion (real part norm and real/dual orthogonality within 1e-9);
* per frame, the stamps published strictly increase (so no frame is ever
  published twice with one stamp) until the clock jumps back;
* every transform equals the 4x4 matrix oracle (test/urdf_oracle.py) for
  the value the message gave, or the mimic value derived from it, within
  1e-9 (plus the rounding of adding a huge value to an offset);
* every valid message (names all known and distinct, values finite, stamp
  at least one publish interval after every earlier one) published all its
  joints and the mimic joints that follow them.

A long run adds 20,000 messages 0.5 s apart (2.8 hours of stamps) with the
joints turning without bound: nothing builds up, every transform stays unit
within 2e-15 (what a fresh computation gives) and equals, to the bit, what a
fresh publisher makes of the same message.
"""

import math
import os
from collections import Counter
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dq_fk import load_dh_table
from dq_fk.ros.transform_publisher import TransformPublisher
from dq_fk import KinematicTree
from oracle import matrix_of_dq
from urdf_oracle import MatrixURDF

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
BRANCHY = os.path.join(HERE, "urdf", "branchy.urdf")
LIRL15_URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
LIRL15_DH = os.path.join(ROOT, "config", "lirl15_dh.yaml")
UNIT = 1e-9
ORACLE = 1e-9
FREQUENCY = 50.0
INTERVAL = 1.0 / FREQUENCY
EPOCH = 1.7e9           # seconds: stamps as the ROS clock gives them
FRESH_UNIT = 2e-15      # a transform computed afresh: a few rounding errors off unit


def _reversed_joints(text):
    """The same robot with its joints in reverse order (mimics before masters)."""
    root = ElementTree.fromstring(text)
    joints = root.findall("joint")
    for joint in joints:
        root.remove(joint)
    root.extend(reversed(joints))
    return ElementTree.tostring(root, encoding="unicode")


class Model:
    """A TransformPublisher's robot, its oracle, and which frame is which joint."""

    def __init__(self, text, dh=None, prefix=""):
        self.text, self.dh, self.prefix = text, dh, prefix
        self.tree = KinematicTree.from_urdf_string(text)
        self.chain = load_dh_table(dh) if dh else None
        self.oracle = MatrixURDF(text)
        self.by_child = {self.frame(j["child"]): j for j in self.oracle.joints}
        self.mimics = {j.name: j.mimic for j in self.tree.movable_joints if j.mimic}
        self.names = self.tree.joint_names                 # independent joints
        self.movable = self.tree.movable_joint_names       # mimic joints too

    def frame(self, link):
        return f"{self.prefix}/{link}" if self.prefix else link

    def publisher(self):
        return TransformPublisher(self.tree, self.chain, FREQUENCY, tf_prefix=self.prefix)


MODELS = {
    "branchy": Model(open(BRANCHY).read()),
    "branchy reversed": Model(_reversed_joints(open(BRANCHY).read())),
    "lirl15 DH": Model(open(LIRL15_URDF).read(), dh=LIRL15_DH, prefix="arm"),
}


def fuzz(examples):
    return settings(max_examples=examples, suppress_health_check=[
        HealthCheck.too_slow, HealthCheck.data_too_large])


# -- streams ---------------------------------------------------------------------

NORMAL = st.floats(-7.0, 7.0)
HUGE = st.sampled_from([1e300, -1e300, 1.7e308, -1.7e308, 1.79e308, -1.797e308, 1e16, 4.5e15, 1e8, -1e8])
NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf])
STRANGE_NAMES = st.one_of(
    st.text(min_size=0, max_size=12),
    st.sampled_from(["", " ", "joint_1 ", "JOINT_1", "joint_0", "joint_7", "lift",
                     "world_to_base", "camera_joint", "joint_1_hx", "tool0_joint",
                     "名前", "ĵoint_1", "joint_1\n", "\u0000", "/joint_1"]))
KINDS = ["valid", "valid", "valid", "partial", "mimic", "nan", "huge", "unknown",
         "duplicate", "oversized", "lengths", "empty", "no positions"]
STAMPS = ["fresh", "fresh", "fresh", "zero", "repeated", "older", "future", "same as now"]


@st.composite
def streams(draw, model, max_size=30, clock_jumps=False, min_size=1):
    """``[(names, positions, stamp, now)]``: one JointState and the clock, each."""
    now = draw(st.floats(1.0, 1e6))
    last_stamp = now
    stream = []
    for _ in range(draw(st.integers(min_size, max_size))):
        now += draw(st.sampled_from([0.0, 0.001, INTERVAL, 0.05, 0.5, 10.0]))
        if clock_jumps and draw(st.integers(0, 9)) == 0:
            now = draw(st.floats(1.0, now))
        kind = draw(st.sampled_from(KINDS))
        if kind == "partial":
            names = draw(st.lists(st.sampled_from(model.names), unique=True, min_size=1))
        elif kind == "mimic":
            names = draw(st.lists(st.sampled_from(model.movable), unique=True, min_size=1))
        else:
            names = list(draw(st.permutations(model.names)))
        positions = [draw(NORMAL) for _ in names]
        if kind in ("nan", "huge"):
            for i in draw(st.lists(st.integers(0, len(names) - 1), min_size=1, max_size=3)):
                positions[i] = draw(NON_FINITE if kind == "nan" else HUGE)
        elif kind == "unknown":
            for _ in range(draw(st.integers(1, 4))):
                where = draw(st.integers(0, len(names)))
                names.insert(where, draw(STRANGE_NAMES))
                positions.insert(where, draw(NORMAL))
        elif kind == "duplicate":
            for _ in range(draw(st.integers(1, 3))):
                names.append(draw(st.sampled_from(names)))
                positions.append(draw(NORMAL))
        elif kind == "oversized":
            count = draw(st.sampled_from([1000, 5000]))
            extra = [f"extra_{i}" for i in range(count)] if draw(st.booleans()) \
                else [names[i % len(names)] for i in range(count)]
            names, positions = names + extra, positions + [0.25] * count
        elif kind == "lengths":
            positions = positions[:-1] if draw(st.booleans()) else positions + [0.0]
        elif kind == "empty":
            names, positions = [], []
        elif kind == "no positions":
            positions = []
        stamp_kind = draw(st.sampled_from(STAMPS))
        stamp = {"fresh": now + draw(st.sampled_from([0.0, INTERVAL, 0.1, 1.0])),
                 "zero": 0.0, "repeated": last_stamp,
                 "older": max(0.0, last_stamp - draw(st.sampled_from([1e-9, INTERVAL / 2, 5.0]))),
                 "future": now + 1e6, "same as now": now}[stamp_kind]
        if stamp:
            last_stamp = stamp
        stream.append((names, positions, stamp, now))
    return stream


# -- what must hold ----------------------------------------------------------------

def expected_values(model, names, positions):
    """Each published joint's value: as given once, finite, else the mimic rule."""
    given, counts = {}, Counter(names)
    for name, value in zip(names, positions):
        if counts[name] == 1 and name in model.movable and math.isfinite(value):
            given[name] = value
    values = dict(given)

    def value(name):
        if name not in values and name in model.mimics:
            master, multiplier, offset = model.mimics[name]
            master_value = value(master)
            if master_value is not None and math.isfinite(multiplier * master_value + offset):
                values[name] = multiplier * master_value + offset
        return values.get(name)
    for name in model.mimics:
        value(name)
    return given, values


def assert_transform(model, child, dq, value):
    dq = np.asarray(dq, dtype=float)
    assert dq.shape == (8,) and np.all(np.isfinite(dq)), (child, dq)
    real, dual = dq[:4], dq[4:]
    assert abs(np.linalg.norm(real) - 1.0) <= UNIT, (child, dq)
    assert abs(np.dot(real, dual)) <= UNIT * max(1.0, np.linalg.norm(dual)), (child, dq)
    matrix = matrix_of_dq(dq)
    assert np.all(np.isfinite(matrix)), (child, "translation not finite", dq)
    joint = model.by_child[child]
    expected = model.oracle.joint_matrix(joint, value)
    # theta_offset + q (DH) or origin * motion(q) (URDF): a huge q loses its last bits
    tolerance = ORACLE + 4e-16 * abs(value) * max(1.0, abs(value))
    np.testing.assert_allclose(matrix, expected, rtol=0, atol=tolerance, err_msg=child)


def run_stream(model, stream):
    publisher = model.publisher()
    last_published = {}          # child frame -> last stamp published, this epoch
    latest = -math.inf           # the latest stamp of any message, this epoch
    last_now = -math.inf
    for names, positions, stamp, now in stream:
        update = publisher.update(names, positions, stamp, now)
        well_formed = len(names) == len(positions) and len(names) > 0
        if not well_formed:
            assert update.transforms == [], (names[:5], positions[:5])
            continue
        if now < last_now:       # the clock jumped back: a new epoch
            last_published.clear()
            latest = -math.inf
        last_now = now
        effective = now if stamp == 0.0 else stamp
        assert update.stamp == effective
        given, values = expected_values(model, names, positions)
        children = [child for _, child, _ in update.transforms]
        assert len(children) == len(set(children)), children
        for parent, child, dq in update.transforms:
            joint = model.by_child[child]
            assert parent == model.frame(joint["parent"])
            assert joint["name"] in values, (joint["name"], "published without a value")
            assert effective > last_published.get(child, -math.inf), \
                (child, effective, "published twice or backwards")
            last_published[child] = effective
            assert_transform(model, child, dq, values[joint["name"]])
        valid = (set(names) <= set(model.movable) and len(set(names)) == len(names)
                 and all(math.isfinite(v) for v in positions)
                 and effective > latest and effective - latest >= INTERVAL)
        if valid:
            published = {model.by_child[c]["name"] for c in children}
            overflowed = {n for n in values if not math.isfinite(values[n])
                          or abs(values[n]) > 1e307}
            assert published >= set(values) - overflowed, (sorted(set(values) - published))
        latest = max(latest, effective)
        assert all(isinstance(key, str) and isinstance(text, str)
                   for key, text in update.warnings)
    return publisher


@pytest.mark.parametrize("model", sorted(MODELS))
@fuzz(100)
@given(data=st.data())
def test_streams_of_joint_states(model, data):
    model = MODELS[model]
    run_stream(model, data.draw(streams(model)))


@pytest.mark.parametrize("model", sorted(MODELS))
@fuzz(40)
@given(data=st.data())
def test_streams_on_a_clock_that_jumps_back(model, data):
    model = MODELS[model]
    run_stream(model, data.draw(streams(model, clock_jumps=True)))


def test_a_valid_message_after_every_kind_of_bad_one():
    """Each bad kind, then a valid message: published whole and right."""
    model = MODELS["branchy reversed"]
    publisher = model.publisher()
    names = model.names
    good = [0.1 * (i + 1) for i in range(len(names))]
    bad = [(names, [math.nan] * len(names)), (names, [1.7e308] * len(names)),
           (names + names, good + good), (["ĵoint"] * 3000, [0.0] * 3000),
           (names, good[:-1]), ([], []), (names, [])]
    t = 10.0
    for bad_names, bad_positions in bad:
        t += 1.0
        publisher.update(bad_names, bad_positions, t, t)
        t += 1.0
        update = publisher.update(names, good, t, t)
        _, values = expected_values(model, names, good)
        assert {model.by_child[c]["name"] for _, c, _ in update.transforms} == set(values)
        for _, child, dq in update.transforms:
            assert_transform(model, child, dq, values[model.by_child[child]["name"]])


def test_mimic_joints_follow_whatever_the_order_in_the_file():
    """Regression: a mimic of a mimic listed before its master was not published."""
    for key in ("branchy", "branchy reversed"):
        model = MODELS[key]
        update = model.publisher().update(["finger_a_joint"], [0.02], 5.0, 5.0)
        published = {model.by_child[c]["name"] for _, c, _ in update.transforms}
        assert published == {"finger_a_joint", "finger_b_joint", "finger_c_joint"}, key


def test_a_mimic_joint_is_not_published_twice_with_one_stamp():
    """Regression: a mimic sent alone, then its master with the same stamp, was sent twice."""
    model = MODELS["branchy"]
    publisher = model.publisher()
    first = publisher.update(["finger_b_joint"], [-0.01], 5.0, 5.0)
    second = publisher.update(["finger_a_joint"], [0.02], 5.0, 5.0)
    children = [c for _, c, _ in first.transforms + second.transforms]
    assert len(children) == len(set(children)), children


def test_non_finite_stamps_are_dropped():
    """A NaN stamp (not from ROS, but from a caller) must not block a joint for ever."""
    model = MODELS["branchy"]
    publisher = model.publisher()
    for stamp in (math.nan, math.inf, -math.inf):
        assert publisher.update(model.names, [0.1] * len(model.names), stamp, 3.0).transforms == []
    update = publisher.update(model.names, [0.1] * len(model.names), 4.0, 4.0)
    assert len(update.transforms) == len(model.movable)


@pytest.mark.parametrize("model", ["branchy", "lirl15 DH"])
def test_long_runs_keep_the_dual_quaternions_unit(model):
    """20,000 messages 0.5 s apart from an epoch stamp; the joints turn on without bound.

    The publisher keeps state from message to message (stamps, the latest
    positions, the mimic joints): none of it may leak into the transforms.
    A publisher that composed its transforms incrementally, or cached one
    and corrected it, would drift; here every transform of every message is
    unit to a few rounding errors (a fresh computation from the joint value;
    an incremental one would be 1e-13 off after some thousand messages, see
    test_drift.py), and every 997th message gives, to the bit, what a fresh
    publisher makes of it, and the oracle's transforms.
    """
    model = MODELS[model]
    publisher = model.publisher()
    rates = np.linspace(0.37, 1.91, len(model.names))
    seen, worst, count = {}, 0.0, 0
    for k in range(20_000):
        t = EPOCH + 0.5 * k
        positions = (rates * k).tolist()
        update = publisher.update(model.names, positions, t, t)
        assert len(update.transforms) == len(model.movable)
        for _, child, dq in update.transforms:
            assert seen.get(child, -1.0) < t
            seen[child] = t
            real, dual = np.array(dq[:4]), np.array(dq[4:])
            worst = max(worst, abs(np.linalg.norm(real) - 1.0),
                        abs(np.dot(real, dual)) / max(1.0, np.linalg.norm(dual)))
            count += 1
        if k % 997 == 0:
            fresh = model.publisher().update(model.names, positions, t, t)
            assert fresh.transforms == update.transforms, f"message {k}"
            _, values = expected_values(model, model.names, positions)
            for _, child, dq in update.transforms:
                assert_transform(model, child, dq, values[model.by_child[child]["name"]])
    assert count == 20_000 * len(model.movable)
    assert worst <= FRESH_UNIT, worst
