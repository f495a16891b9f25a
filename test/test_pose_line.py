"""The printed pose line (``pose_line``, ``pose_header``): format, rounding, widths.

docs/node.md shows the line: time in seconds with 3 decimals in 10 characters;
``x y z`` in metres with 4 decimals and a sign in 8 characters each; the
quaternion ``qw qx qy qz`` with 4 decimals in 7; roll, pitch, yaw in degrees
with 2 decimals in 7; the groups separated by `` | `` where the header puts
them, so that the columns stand under their titles. Each number is checked
against the 4x4 matrix oracle (test/oracle.py: position, and roll-pitch-yaw
from the rotation matrix with atan2) to within half a unit of its last
printed digit. Which of ``q`` and ``-q`` is printed is
test_printed_quaternions.py's subject; here either is accepted.
"""

import math
import re

import numpy as np
import pytest

import dq_fk
from dq_fk.ros.transform_publisher import pose_header, pose_line
from oracle import matrix_of_dq

WIDTHS = [10, 8, 8, 8, 7, 7, 7, 7, 7, 7, 7]
DECIMALS = [3, 4, 4, 4, 4, 4, 4, 4, 2, 2, 2]
TITLES = ["t (s)", "x", "y", "z", "qw", "qx", "qy", "qz", "roll", "pitch", "yaw"]
# "t | x y z     | qw qx qy qz | roll pitch yaw": fields, single spaces, bars
LENGTH = 10 + len(" | ") + (3 * 8 + 2) + len("     | ") + (4 * 7 + 3) + len(" | ") + (3 * 7 + 2)


def random_poses(count, seed, reach=5.0):
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(count, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return dq_fk.dq_from_rotation_translation(q, rng.uniform(-reach, reach, (count, 3)))


def fields(line):
    """The 11 numbers of a line, each as (text, start column)."""
    found = [(m.group().strip(), m.start()) for m in re.finditer(r"[-+]?\d+\.\d+", line)]
    assert len(found) == 11, line
    return found


def oracle_rpy(matrix):
    """ROS's fixed-axis XYZ: R = Rz(yaw) Ry(pitch) Rx(roll), in degrees."""
    roll = math.atan2(matrix[2, 1], matrix[2, 2])
    pitch = math.atan2(-matrix[2, 0], math.hypot(matrix[0, 0], matrix[1, 0]))
    yaw = math.atan2(matrix[1, 0], matrix[0, 0])
    return np.degrees([roll, pitch, yaw])


def test_the_columns_stand_under_the_header():
    header = pose_header("tool0", "base_link")
    bars = [i for i, c in enumerate(header) if c == "|"]
    assert len(bars) == 3
    assert header.endswith("(deg)   tool0 in base_link")
    for k, dq in enumerate(random_poses(300, seed=11)):
        line = pose_line(1000.0 * k / 7.0, dq)
        assert len(line) == LENGTH, repr(line)
        assert [i for i, c in enumerate(line) if c == "|"] == bars, (line, header)
        # every number ends where its title ends (right-aligned columns)
        for title, (text, start) in zip(TITLES, fields(line)):
            end = start + len(text)
            assert header[end - len(title):end] == title, (title, line, header)


def test_each_number_has_its_sign_decimals_and_width():
    for k, dq in enumerate(random_poses(300, seed=12, reach=99.0)):
        line = pose_line(99999.0 * k / 300.0, dq)
        pieces = [piece for group in line.split("|") for piece in group.split()]
        assert len(pieces) == 11, line
        for piece, width, decimals in zip(pieces, WIDTHS, DECIMALS):
            assert len(piece.split(".")[1]) == decimals, (piece, line)
            assert len(piece) <= width, (piece, line)
        for piece in pieces[1:]:
            assert piece[0] in "+-", (piece, line)   # signed, even at zero
            assert piece not in ("-0.0000", "-0.00"), line


def test_each_number_is_the_oracles_rounded_to_its_last_digit():
    for k, dq in enumerate(random_poses(500, seed=13)):
        seconds = 3.0 + 17.123456 * k
        line = pose_line(seconds, dq)
        values = [float(text) for text, _ in fields(line)]
        matrix = matrix_of_dq(dq)
        assert abs(values[0] - seconds) <= 0.5e-3 + 1e-9
        np.testing.assert_allclose(values[1:4], matrix[:3, 3], rtol=0, atol=0.5e-4 + 1e-12)
        printed_q = np.array(values[4:8])
        given = dq[:4]
        assert min(np.abs(printed_q - given).max(), np.abs(printed_q + given).max()) \
            <= 0.5e-4 + 1e-12, (line, given)
        expected = oracle_rpy(matrix)
        if abs(expected[1]) > 89.0:
            continue       # roll and yaw share one angle at gimbal lock
        difference = (np.array(values[8:]) - expected + 180.0) % 360.0 - 180.0
        assert np.abs(difference).max() <= 0.5e-2 + 1e-9, (line, expected)


@pytest.mark.parametrize("x, printed", [
    (1.23456, "+1.2346"), (-1.23454, "-1.2345"), (2.99996, "+3.0000"),
    (-0.00004, "+0.0000"), (0.00004, "+0.0000"), (-12.34564, "-12.3456"),
    (0.0, "+0.0000")])
def test_positions_round_to_four_decimals(x, printed):
    line = pose_line(0.0, dq_fk.dq_from_translation([x, 0.0, 0.0]))
    assert line.split("|")[1].split()[0] == printed, line


@pytest.mark.parametrize("seconds, printed", [
    (0.0, "     0.000"), (1.23449, "     1.234"), (1.2346, "     1.235"),
    (16.5014, "    16.501"), (123456.7891, "123456.789")])
def test_time_has_three_decimals_in_ten_characters(seconds, printed):
    line = pose_line(seconds, dq_fk.IDENTITY)
    assert line.split(" | ")[0] == printed, line


@pytest.mark.parametrize("yaw, printed", [(45.0, "+45.00"), (-90.004, "-90.00"),
                                          (12.345678, "+12.35"), (-0.004, "+0.00")])
def test_angles_round_to_two_decimals(yaw, printed):
    dq = dq_fk.dq_from_rotation_translation(
        dq_fk.quat_from_axis_angle([0, 0, 1], math.radians(yaw)), [0, 0, 0])
    line = pose_line(0.0, dq)
    assert line.split("|")[3].split()[2] == printed, line
