"""dq-fk plot: the batch FK behind it against the matrix oracle, and the PNG it writes."""

import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from oracle import LIRL15_ROWS, chain_matrices

from dq_fk import DHJoint, JointTrajectory, load_dh_table, orientation, position
from dq_fk.render.plot import sample_tool_poses, unwrapped_rpy

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DH = os.path.join(ROOT, "config", "lirl15_dh.yaml")
TRAJECTORIES = os.path.join(ROOT, "config", "trajectories")


@pytest.fixture(scope="module")
def chain():
    return load_dh_table(DH)


def dq_fk(*args, cwd=None):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.join(ROOT, "src")] + [p for p in [env.get("PYTHONPATH")] if p])
    return subprocess.run([sys.executable, "-m", "dq_fk", *args], env=env, cwd=cwd,
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("name", ["circle.yaml", "pick_and_place.yaml", "wave.csv"])
def test_batch_tool_poses_match_the_matrix_oracle(chain, name):
    trajectory = JointTrajectory.from_file(os.path.join(TRAJECTORIES, name), chain.joints)
    times, q, dq_base_tool = sample_tool_poses(chain, trajectory, samples=50)
    assert times.shape == (50,) and q.shape == (50, 6) and dq_base_tool.shape == (50, 8)
    assert times[0] == 0 and times[-1] == trajectory.duration
    for k in range(0, 50, 7):
        expected, _ = trajectory.sample(times[k])
        np.testing.assert_allclose(q[k], expected, atol=1e-12)
        m = chain_matrices(LIRL15_ROWS, q[k])[-1]
        np.testing.assert_allclose(position(dq_base_tool[k]), m[:3, 3], atol=1e-12)
        w, x, y, z = orientation(dq_base_tool[k])
        rotation = np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        np.testing.assert_allclose(rotation, m[:3, :3], atol=1e-12)


def test_the_circle_is_a_circle(chain):
    trajectory = JointTrajectory.from_file(os.path.join(TRAJECTORIES, "circle.yaml"),
                                           chain.joints)
    _, _, dq_base_tool = sample_tool_poses(chain, trajectory, samples=400)
    xyz = position(dq_base_tool)
    radius = np.hypot(xyz[:, 0] - 0.85, xyz[:, 1])
    np.testing.assert_allclose(radius, 0.2, atol=1e-3)
    np.testing.assert_allclose(xyz[:, 2], 0.35, atol=1e-3)


def test_joints_the_file_leaves_out_are_held_at_zero_or_the_nearest_limit(chain, tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text("joint_names: [joint_3, joint_1]\nunits: {angle: rad, length: m}\n"
                    "waypoints:\n  - {time_from_start: 0, positions: [0.5, -0.25]}\n"
                    "  - {time_from_start: 1, positions: [0.1, 0.2]}\n")
    trajectory = JointTrajectory.from_file(str(path), chain.joints)
    q, qdot = trajectory.sample_joints(chain.joints, [0.0, 1.0])
    np.testing.assert_allclose(q, [[-0.25, 0, 0.5, 0, 0, 0], [0.2, 0, 0.1, 0, 0, 0]],
                               rtol=0, atol=1e-15)   # the end of a quintic segment
    np.testing.assert_array_equal(qdot, np.zeros((2, 6)))

    # joints whose ranges leave zero out are held at the nearest limit
    joints = list(chain.joints) + [
        DHJoint("a", "revolute", 0, 0, 0, 0, lower=0.3, upper=1.0),
        DHJoint("b", "prismatic", 0, 0, 0, 0, lower=-1.0, upper=-0.5)]
    q, _ = trajectory.sample_joints(joints, 0.5)
    np.testing.assert_array_equal(q[-2:], [0.3, -0.5])


def test_unwrapped_rpy_is_continuous_and_blank_at_gimbal_lock():
    angles = np.linspace(0, 4 * math.pi, 200)
    # a turn about z, twice round: yaw runs on past +-180 degrees
    q = np.stack([np.cos(angles / 2), 0 * angles, 0 * angles, np.sin(angles / 2)], axis=-1)
    rpy = unwrapped_rpy(q)
    np.testing.assert_allclose(rpy[:, 2], angles, atol=1e-9)
    # pitch exactly +90 degrees: roll and yaw undefined
    half = math.sqrt(0.5)
    locked = unwrapped_rpy(np.array([[half, 0, half, 0], [1, 0, 0, 0]]))
    assert np.isnan(locked[0, 0]) and np.isnan(locked[0, 2])
    np.testing.assert_allclose(locked[0, 1], math.pi / 2)
    np.testing.assert_allclose(locked[1], 0, atol=1e-12)


# circle.yaml: 64 linear segments between waypoints on a circle of this
# radius (m), once round (the file's header; the waypoints are checked below).
CIRCLE_RADIUS = 0.2
CIRCLE_SEGMENTS = 64


def chord_error(radius, chords):
    """What a polygon of ``chords`` equal chords inscribed in a circle lacks
    of its circumference: 2 pi r - 2 n r sin(pi / n)."""
    return 2 * math.pi * radius - 2 * chords * radius * math.sin(math.pi / chords)


def assert_circle_length(length, samples, printed=0.0):
    """``length``, the polygon through ``samples`` evenly timed tool positions
    of circle.yaml, is the circle's 2 pi r within the chord error.

    The tool path joins the waypoints (on the circle) by curves that sag
    inwards, so it is longer than the chords between waypoints and shorter
    than the circle: 2 pi r less at most chord_error(r, 64). The sampled
    polygon is inscribed in that path: shorter, by the chord error of its
    samples-1 chords along the circle and by the corners it cuts at the 64
    waypoints, where the path turns by up to 2 pi / 64: a chord of length s
    across a turn of angle a is shorter than the path by at most
    s (1 - cos(a / 2)) <= s a^2 / 8. ``printed``: the rounding of the number.
    """
    circumference = 2 * math.pi * CIRCLE_RADIUS
    spacing = circumference / (samples - 1)
    turn = 2 * math.pi / CIRCLE_SEGMENTS
    short = (chord_error(CIRCLE_RADIUS, CIRCLE_SEGMENTS) + chord_error(CIRCLE_RADIUS, samples - 1)
             + CIRCLE_SEGMENTS * spacing * turn ** 2 / 8)
    assert circumference - short - printed <= length <= circumference + printed, \
        (length, circumference, short)


def test_the_circles_tool_path_length_is_its_circumference(chain):
    """The path length dq-fk plot prints, unrounded, and the bound's premises."""
    trajectory = JointTrajectory.from_file(os.path.join(TRAJECTORIES, "circle.yaml"),
                                           chain.joints)
    assert len(trajectory.times) == CIRCLE_SEGMENTS + 1
    for q in trajectory.positions:       # the waypoints lie on the circle
        x, y, _ = chain_matrices(LIRL15_ROWS, q)[-1][:3, 3]
        assert abs(math.hypot(x - 0.85, y) - CIRCLE_RADIUS) <= 1e-5
    for samples in (65, 200, 500, 2000):
        _, _, dq_base_tool = sample_tool_poses(chain, trajectory, samples=samples)
        xyz = position(dq_base_tool)
        length = float(np.sum(np.linalg.norm(np.diff(xyz, axis=0), axis=1)))
        assert_circle_length(length, samples)


def test_dq_fk_plot_writes_a_png(tmp_path):
    from PIL import Image
    output = tmp_path / "plots" / "circle.png"
    result = dq_fk("plot", "--dh", DH, "--trajectory",
                   os.path.join(TRAJECTORIES, "circle.yaml"), "-o", str(output))
    assert result.returncode == 0, result.stderr
    found = re.search(r": (\d+) samples over 8 s, tool path (\d+\.\d{3}) m,", result.stdout)
    assert found, result.stdout
    assert_circle_length(float(found[2]), samples=int(found[1]), printed=0.0005)
    with Image.open(output) as image:
        assert image.format == "PNG" and image.size == (1200, 800)
        pixels = np.asarray(image.convert("RGB"))
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 50, "an empty picture"
    assert sorted(os.listdir(output.parent)) == ["circle.png"], "a temporary file left"


def test_dq_fk_plot_names_its_output_after_the_trajectory(tmp_path):
    result = dq_fk("plot", "--dh", DH, "--trajectory",
                   os.path.join(TRAJECTORIES, "wave.csv"), "--samples", "50", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert os.path.isfile(tmp_path / "wave_plot.png")


@pytest.mark.parametrize("make, expected", [
    (lambda d: d / "missing.yaml", "cannot read"),
    (lambda d: (d / "bad.yaml", (d / "bad.yaml").write_text(
        "joint_names: [joint_9]\nunits: {angle: rad, length: m}\n"
        "waypoints:\n  - {time_from_start: 0, positions: [0]}\n"))[0], "joint_9"),
])
def test_dq_fk_plot_bad_trajectory_is_one_line_and_exit_2(tmp_path, make, expected):
    path = make(tmp_path)
    result = dq_fk("plot", "--dh", DH, "--trajectory", str(path), "-o",
                   str(tmp_path / "x.png"))
    assert result.returncode == 2
    assert len(result.stderr.splitlines()) == 1 and expected in result.stderr
    assert not os.path.exists(tmp_path / "x.png")


def test_dq_fk_plot_unwritable_output_is_one_line_and_exit_2(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    result = dq_fk("plot", "--dh", DH, "--trajectory",
                   os.path.join(TRAJECTORIES, "circle.yaml"), "-o", str(blocker / "x.png"))
    assert result.returncode == 2
    assert len(result.stderr.splitlines()) == 1 and "cannot write" in result.stderr


@pytest.mark.parametrize("samples, message", [
    ("1", "argument --samples: must be at least 2: '1'"),
    ("100000000", "argument --samples: must be at most 100,000: '100000000'"),
    ("1000001", "argument --samples: must be at most 100,000"),
])
def test_dq_fk_plot_samples_are_bounded_by_the_parser(tmp_path, samples, message):
    """Issue 21, point 6: --samples 1 passed the parser ("at least 1") and
    was then refused; 1e6 took 58 s and 1.27 GB, 1e8 a MemoryError."""
    result = dq_fk("plot", "--dh", DH, "--trajectory", os.path.join(TRAJECTORIES, "wave.csv"),
                   "--samples", samples, "-o", str(tmp_path / "x.png"))
    assert result.returncode == 2 and result.stdout == ""
    assert len(result.stderr.splitlines()) == 1 and message in result.stderr, result.stderr
    assert not os.path.exists(tmp_path / "x.png")


def test_dq_fk_plot_keeps_an_existing_picture_unless_force(tmp_path):
    """Issue 21, point 25: plot overwrote files without --force, unlike render."""
    output = tmp_path / "plot.png"
    output.write_bytes(b"mine")
    arguments = ("plot", "--dh", DH, "--trajectory", os.path.join(TRAJECTORIES, "wave.csv"),
                 "--samples", "20", "-o", str(output))
    result = dq_fk(*arguments)
    assert result.returncode == 2
    assert result.stderr == (f"dq-fk: error: {output}: already there; give --force to "
                             f"overwrite, or another --output\n")
    assert output.read_bytes() == b"mine"
    result = dq_fk(*arguments, "--force")
    assert result.returncode == 0, result.stderr
    assert output.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
