"""One sign for every printed quaternion: the node's line, dq-fk fk (text and
JSON) and dq-fk plot.

q and -q are one rotation, so every output must pick one, and all the same
one: the first component that is not zero at 4 decimals is positive, and
where that component is small (under 0.001) a stream keeps the sign of what
it showed before. Before, the node picked the sign from a component of about
2e-7 (w, with the tool pointing down), so in a minute of the default demo
qx flickered between +1 and -1, and the three outputs disagreed. The rule is
checked here on the printed text, as a reader sees it; the rotations
against the DH matrices of test/oracle.py.
"""

import json
import math
import os
import re

import numpy as np
import pytest

import dq_fk
from dq_fk.algebra.quaternion import SignMemory, canonical_signs
from dq_fk.cli import main
from dq_fk.render.plot import plot_trajectory, sample_tool_poses, unwrapped_rpy
from dq_fk.ros.transform_publisher import pose_line
from oracle import LIRL15_ROWS, chain_matrices, matrix_of_pose

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LIRL15_DH = os.path.join(ROOT, "config", "lirl15_dh.yaml")
TRAJECTORIES = os.path.join(ROOT, "config", "trajectories")
BAND = 0.001            # a deciding component under this keeps the sign before
PRINTED = 0.5e-4        # half the node's last printed place
NEGATIVE_ZERO_OR_MINUS_180 = re.compile(r"(?<![\d.])-(0\.0+|180\.0+|3\.141593)(?![\d])")


def chain():
    return dq_fk.DHChain.from_yaml(LIRL15_DH)


def line_quaternion(line):
    return np.array([float(v) for v in line.split("|")[2].split()])


def line_rpy(line):
    return np.array([float(v) for v in line.split("|")[3].split()[:3]])


def leading(printed):
    """The first component that does not print as zero."""
    return next(v for v in printed if v != 0.0)


def fk_json(q, capsys):
    assert main(["fk", "--dh", LIRL15_DH, "--json", "--q",
                 *(f"{v:.17f}" for v in q)]) == 0
    return json.loads(capsys.readouterr().out)["poses"][-1]


def fk_text(q, capsys):
    assert main(["fk", "--dh", LIRL15_DH, "--q", *(f"{v:.17f}" for v in q)]) == 0
    return capsys.readouterr().out


def text_quaternion(text):
    row = next(l for l in text.splitlines() if "quaternion (w,x,y,z)" in l)
    return np.array([float(v) for v in row.split(")", 1)[1].split()])


def rotation(q):
    w, x, y, z = q
    return matrix_of_pose((0, 0, 0), (x, y, z, w))[:3, :3]


def demo_minute(robot, name="circle.yaml", seconds=60.0, rate=2.0):
    """Tool poses the default demo prints in a minute: the looping circle at 2 Hz."""
    trajectory = dq_fk.JointTrajectory.from_file(os.path.join(TRAJECTORIES, name),
                                                 robot.joints)
    times = np.arange(0.0, seconds, 1.0 / rate)
    q, _ = trajectory.sample_joints(robot.joints, times, loop=True)
    return q, robot.fk(q)


def test_the_demo_minute_prints_one_sign_whatever_the_rounding_noise():
    """116-odd lines of the default demo, each pose given as dq or -dq (one
    pose): the printed quaternion never flips, and it is the rotation of the
    DH matrices to the printed precision."""
    robot = chain()
    q, poses = demo_minute(robot)
    signs = np.random.default_rng(3).choice([-1.0, 1.0], size=(len(poses), 1))
    memory = SignMemory()
    lines = [pose_line(0.5 * i, dq, memory) for i, dq in enumerate(poses * signs)]
    printed = np.array([line_quaternion(line) for line in lines])
    assert abs(poses[:, 0]).max() < 1e-6, "the demo's tool no longer points down"
    assert abs(poses[:, 0]).max() > 1e-9, "no rounding noise left to test against"
    flips = int(np.sum(np.einsum("ij,ij->i", printed[1:], printed[:-1]) < 0))
    assert flips == 0, f"{flips} of {len(lines)} lines flip the quaternion's sign"
    assert np.all(printed[:, 1] > 0.99), "qx is not +1 on every line"
    for line, values, row in zip(lines, printed, q):
        assert not NEGATIVE_ZERO_OR_MINUS_180.search(line), line
        expected = chain_matrices(LIRL15_ROWS, row)[-1][:3, :3]
        assert np.abs(rotation(values) - expected).max() < 4 * PRINTED


def test_an_ambiguous_sign_stays_continuous_from_line_to_line():
    """w hovering about zero within the band, x negative: printed on its own
    each line would take the sign from w (or from x when w prints as zero) and
    jump; the node's lines keep the sign of the line before."""
    k = np.arange(200)
    w = 0.0004 * np.sin(0.7 * k)
    q = np.stack([w, -0.6 + 0 * k, 0.8 + 0 * k, 0.02 * np.cos(0.3 * k)], axis=-1)
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    poses = np.concatenate([q, np.zeros_like(q)], axis=-1)
    memory = SignMemory()
    kept = np.array([line_quaternion(pose_line(0.0, dq, memory)) for dq in poses])
    alone = np.array([line_quaternion(pose_line(0.0, dq)) for dq in poses])
    assert np.any(np.einsum("ij,ij->i", alone[1:], alone[:-1]) < 0), \
        "the case does not exercise the ambiguity"
    assert np.all(np.einsum("ij,ij->i", kept[1:], kept[:-1]) > 0)
    # outside the band the rule holds whatever came before
    clear = np.array([-0.3, 0.5, -0.6, 0.548])
    clear /= np.linalg.norm(clear)
    memory.last = clear          # the quaternion shown before: its own negative
    line = pose_line(0.0, np.concatenate([clear, np.zeros(4)]), memory)
    assert leading(line_quaternion(line)) > 0


def test_every_output_shows_the_same_sign_for_the_same_pose(capsys, tmp_path):
    """dq-fk fk (text and JSON), the node's line and dq-fk plot, on the
    circle and wave trajectories and random configurations: the same
    quaternion, the first printed non-zero component positive wherever that
    component is outside the band, and the rotation of the DH matrices."""
    robot = chain()
    checked = 0
    for name in ("circle.yaml", "wave.yaml"):
        trajectory = dq_fk.JointTrajectory.from_file(os.path.join(TRAJECTORIES, name),
                                                     robot.joints)
        times, q, poses = sample_tool_poses(robot, trajectory, 120)
        drawn = plot_trajectory(robot, trajectory, str(tmp_path / "plot.png"),
                                samples=120)["quaternions"]
        memory = SignMemory()
        lines = [pose_line(t, dq, memory) for t, dq in zip(times, poses)]
        for i in range(0, len(times), 6):
            node = line_quaternion(lines[i])
            if abs(leading(node)) < BAND:
                continue          # ambiguous: a stream's history decides
            record = fk_json(q[i], capsys)
            text = text_quaternion(fk_text(q[i], capsys))
            json_wxyz = np.array(record["quaternion_wxyz"])
            assert leading(node) > 0, lines[i]
            for other in (json_wxyz, text, drawn[i]):
                np.testing.assert_allclose(other, node, atol=PRINTED + 1e-12)
            x, y, z, w = record["quaternion_xyzw"]
            np.testing.assert_allclose([w, x, y, z], json_wxyz, atol=0)
            expected = chain_matrices(LIRL15_ROWS, q[i])[-1][:3, :3]
            np.testing.assert_allclose(rotation(json_wxyz), expected, atol=1e-12)
            checked += 1
    rng = np.random.default_rng(5)
    for row in rng.uniform(robot.lower_limits, robot.upper_limits, (20, robot.dof)):
        node = line_quaternion(pose_line(0.0, robot.fk(row)))
        record = fk_json(row, capsys)
        if abs(leading(node)) >= BAND:
            assert leading(node) > 0
            np.testing.assert_allclose(record["quaternion_wxyz"], node, atol=PRINTED)
            checked += 1
    assert checked >= 30


def test_no_minus_zero_and_no_minus_180_anywhere(capsys):
    """Poses whose arithmetic gives -0.0 or a roll of exactly -pi (a half turn
    about x, the tool straight down): +0.0000 and +180.00, in every output."""
    half_turns = [[0.0, 1.0, 0.0, 0.0], [-0.0, -1.0, -0.0, 0.0],
                  [6e-17, -1.0, 0.0, -0.0], [0.0, 0.0, 0.0, -1.0]]
    for r in half_turns:
        for t in ([0.0, 0.0, 0.0], [-1e-17, -0.0, 0.5]):
            dq = dq_fk.dq_from_rotation_translation(r, t)
            line = pose_line(0.0, dq)
            assert not NEGATIVE_ZERO_OR_MINUS_180.search(line), line
            assert np.all(np.abs(line_rpy(line)) <= 180.0)
    robot = chain()
    configurations = [np.zeros(6), np.array([0, 0.5, -0.5, 0, 0, 0]),
                      *np.random.default_rng(9).uniform(robot.lower_limits,
                                                        robot.upper_limits, (10, 6))]
    for q in configurations:
        text = fk_text(q, capsys)
        assert not NEGATIVE_ZERO_OR_MINUS_180.search(text), text
        record = fk_json(q, capsys)
        values = (record["position"] + record["quaternion_wxyz"]
                  + record["quaternion_xyzw"] + record["rpy"] + record["rpy_deg"])
        assert not any(v == 0.0 and math.copysign(1.0, v) < 0 for v in values), record
        assert all(round(v, 3) != -180.0 for v in record["rpy_deg"]), record
        assert all(round(v, 6) != round(-math.pi, 6) for v in record["rpy"]), record
    # the arm's zero configuration has the tool's roll at a half turn
    assert "+180.000" in fk_text(np.zeros(6), capsys)


def test_the_plot_draws_a_half_turn_roll_at_plus_180():
    """The demo's tool pointing down, w a rounding noise of either sign: the
    plot's roll is +180 degrees throughout, as the node prints it."""
    w = 2e-7 * np.random.default_rng(4).choice([-1.0, 1.0], 50)
    w[0] = -2e-7                 # the first sample alone gives -180 (unwrap keeps it)
    q = np.stack([w, np.sqrt(1 - w * w), 0 * w, 0 * w], axis=-1)
    rpy = np.degrees(unwrapped_rpy(canonical_signs(q)))
    np.testing.assert_allclose(rpy, [[180.0, 0.0, 0.0]] * 50, atol=1e-4)


@pytest.mark.parametrize("q", [[0.0, 1.0, 0.0, 0.0], [0.3, -0.5, 0.6, -0.548]])
def test_the_sign_does_not_depend_on_the_sign_given(q):
    q = np.array(q) / np.linalg.norm(q)
    for sign in (1.0, -1.0):
        line = pose_line(0.0, np.concatenate([sign * q, np.zeros(4)]))
        assert leading(line_quaternion(line)) > 0
