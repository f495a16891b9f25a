"""The frame labels and the tool trail the transform publisher draws in RViz
(``dq_fk.ros.rviz_aids``), and the markers that carry them.

Issue 21, point 24: RViz's names of link_4, link_5 and link_6 lay on each
other at the wrist, link_2's on link_3's; RViz's trail of tool0 began with
a segment from the base's origin. Positions come from test/oracle.py.
"""

import math

import numpy as np
import pytest

from oracle import LIRL15_ROWS, chain_matrices

aids = pytest.importorskip("dq_fk.ros.rviz_aids")
messages = pytest.importorskip("dq_fk.ros.messages")   # (rospy's message types)

FRAMES = ["base_link"] + [f"link_{i}" for i in range(1, 7)]


def origins(q):
    matrices = [np.eye(4)] + list(chain_matrices(LIRL15_ROWS, q))
    return [(name, tuple(m[:3, 3])) for name, m in zip(FRAMES, matrices)]


@pytest.mark.parametrize("q", [[0, 0, 0, 0, math.pi / 2, 0], [0.3, 0.5, -0.4, 0.2, 0.9, 0.1]])
def test_frames_closer_than_a_label_share_one(q):
    labels = aids.frame_labels(origins(q))
    assert [text for text, _ in labels] == ["base_link", "link_1", "link_2, link_3",
                                            "link_4, link_5, link_6"]
    where = dict(origins(q))
    for text, point in labels:
        first = where[text.split(", ")[0]]
        np.testing.assert_allclose(point, np.add(first, [0, 0, aids.LABEL_LIFT]), atol=1e-12)
    # every two labels farther apart than one is wide
    points = [p for _, p in labels]
    assert min(math.dist(a, b) for k, a in enumerate(points) for b in points[k + 1:]) > \
        aids.GROUP_DISTANCE


def test_the_trail_keeps_the_last_metres_from_the_first_point_given():
    trail = aids.Trail(length=1.0, step=0.01)
    assert trail.add((0.81, 0.0, 1.07)) and trail.points == [(0.81, 0.0, 1.07)]
    assert not trail.add((0.81, 0.0, 1.065))         # moved less than a step
    angles = np.linspace(0, 2 * math.pi, 400)
    circle = [(0.85 + 0.2 * math.cos(a), 0.2 * math.sin(a), 0.35) for a in angles]
    for point in circle:
        trail.add(point)
    assert all(p[2] == 0.35 for p in trail.points)   # the first point is long gone
    length = sum(math.dist(a, b) for a, b in zip(trail.points, trail.points[1:]))
    assert 1.0 - 0.02 < length <= 1.0
    assert math.dist(trail.points[-1], circle[-1]) < 0.01


def test_the_markers_carry_the_labels_and_the_trail():
    labels = aids.frame_labels(origins([0, 0, 0, 0, math.pi / 2, 0]))
    array = messages.frame_markers("base_link", labels, [(0, 0, 0), (0.1, 0, 0)])
    texts = [m for m in array.markers if m.ns == "frame_labels"]
    assert [m.text for m in texts] == [t for t, _ in labels]
    assert len({m.id for m in texts}) == len(texts)
    [line] = [m for m in array.markers if m.ns == "tool_trail"]
    assert line.type == line.LINE_STRIP and [(p.x, p.y, p.z) for p in line.points] == \
        [(0, 0, 0), (0.1, 0, 0)]
    # one point is no line (RViz would warn about it)
    assert not [m for m in messages.frame_markers("base_link", [], [(0, 0, 0)]).markers]
