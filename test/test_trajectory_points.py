"""dq_fk.kinematics.trajectory_points: the points a trajectory becomes for
a joint trajectory controller, interpolated as the controller does
(joint_splines, itself checked against scipy), against the trajectory's
own law written out here: the quintic time law between waypoints, lines
for the linear one, and for a program the tool on the program's lines
(test/pick_and_place_oracle.py) by the matrix oracle's forward kinematics."""

import math
import re
import os

import numpy as np
import pytest

import dq_fk
from dq_fk.kinematics.joint_splines import JointSplines
from dq_fk.kinematics.trajectory_points import (controller_points, largest_velocity_jump,
                                                point_problems)
from oracle import LIRL15_ROWS, chain_matrices
from pick_and_place_oracle import LINES, program_tool

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TRAJECTORIES = os.path.join(ROOT, "config", "trajectories")
CHAIN = dq_fk.DHChain.from_yaml(os.path.join(ROOT, "config", "lirl15_dh.yaml"))
NAMES = [f"joint_{i}" for i in range(1, 7)]
# config/trajectories/wave.yaml, in degrees
WAVE_TIMES = [0.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 9.0]
WAVE = [[0, 0, 0, 0, 0, 0], [0, -10, -60, 0, -30, 0], [25, -10, -60, 0, 0, 0],
        [-25, -10, -60, 0, -60, 0], [25, -10, -60, 0, 0, 0], [-25, -10, -60, 0, -60, 0],
        [0, -10, -60, 0, -30, 0], [0, 0, 0, 0, 0, 0]]


def load(name, interpolation=None):
    return dq_fk.JointTrajectory.from_file(os.path.join(TRAJECTORIES, name), CHAIN.joints,
                                           interpolation, model=CHAIN)


def splines_of(points):
    return JointSplines(points.times, points.positions, points.velocities,
                        points.accelerations)


def waypoint_law(t, times, positions, quintic):
    """Between waypoints p0 + (p1 - p0) s(u), s the time law."""
    k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    u = np.clip((t - times[k]) / (times[k + 1] - times[k]), 0, 1)[:, None]
    s = u ** 3 * (10 - 15 * u + 6 * u ** 2) if quintic else u
    return positions[k] + (positions[k + 1] - positions[k]) * s


@pytest.mark.parametrize("interpolation", ["quintic", "linear"])
def test_waypoints_become_points_the_controller_joins_as_the_player_does(interpolation):
    points = controller_points(load("wave.yaml", interpolation), CHAIN.joints)
    assert points.names == NAMES
    assert points.times.tolist() == WAVE_TIMES
    if interpolation == "quintic":
        assert not points.velocities.any() and not points.accelerations.any()
    else:
        assert points.velocities is None and points.accelerations is None
    t = np.linspace(0, 9, 2001)
    want = waypoint_law(t, np.array(WAVE_TIMES), np.radians(WAVE), interpolation == "quintic")
    np.testing.assert_allclose(splines_of(points).sample(t)[0], want, rtol=0, atol=1e-12)


def test_a_program_becomes_points_that_keep_the_tool_on_its_lines():
    points = controller_points(load("pick_and_place_program.yaml"), CHAIN.joints)
    splines = splines_of(points)
    compared = 0
    for t in np.linspace(0.0, 13.0, 1301):
        want = program_tool(t)
        if want is None:
            continue
        q = splines.sample(t)[0]
        got = chain_matrices(LIRL15_ROWS, q)[-1][:3, 3]
        assert np.linalg.norm(got - want) < 2e-9, t
        compared += 1
    assert compared > 1000


def test_joints_the_trajectory_leaves_out_are_held_at_rest(tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text("joint_names: [joint_2, joint_5]\nunits: {angle: deg, length: m}\n"
                    "waypoints:\n  - {time_from_start: 0.5, positions: [0, 10]}\n"
                    "  - {time_from_start: 1.5, positions: [20, 30]}\n")
    trajectory = dq_fk.JointTrajectory.from_file(str(path), CHAIN.joints)
    points = controller_points(trajectory, CHAIN.joints)
    np.testing.assert_allclose(points.positions[:, [1, 4]], np.radians([[0, 10], [20, 30]]))
    assert not points.positions[:, [0, 2, 3, 5]].any()
    assert not points.velocities.any() and not points.accelerations.any()


def test_the_largest_velocity_jump_is_where_linear_segments_meet():
    assert largest_velocity_jump(load("pick_and_place_program.yaml")) is None
    assert largest_velocity_jump(load("wave.yaml")) is None
    jump, t, joint = largest_velocity_jump(load("pick_and_place_program.yaml", "linear"))
    assert jump > 0.1 and joint in NAMES
    starts = [start for start, _, _, _ in LINES] + [end for _, end, _, _ in LINES]
    assert min(abs(t - s) for s in starts) < 1e-9


GOOD = dict(names=NAMES, times=[0.0, 1.0], positions=np.zeros((2, 6)),
            velocities=np.zeros((2, 6)), accelerations=None)


@pytest.mark.parametrize("change, kind, message", [
    (dict(names=NAMES[:5]), "joints", "missing: joint_6"),
    (dict(names=NAMES[:5] + ["wrist"]), "joints", "unknown: wrist; missing: joint_6"),
    (dict(names=NAMES[:5] + ["joint_1"]), "joints", "repeated: joint_1; missing: joint_6"),
    (dict(times=[]), "goal", "no points"),
    (dict(times=[0.0]), "goal", "2 rows of positions for 1 points"),
    (dict(times=[1.0, 1.0]), "goal", r"points\[1\].time_from_start: 1 s is not after "
                                    r"points\[0\]'s 1 s"),
    (dict(times=[0.0, math.nan]), "goal", r"points\[1\].time_from_start: nan"),
    (dict(times=[-1.0, 1.0]), "goal", r"points\[0\].time_from_start: -1.0"),
    (dict(positions=[[0.0] * 6, [0.0] * 5]), "goal", r"points\[1\].positions: 5 values"),
    (dict(positions=np.array([[0.0] * 6, [0, 0, 0, math.nan, 0, 0]])), "goal",
     r"points\[1\].positions \(joint_4\): nan is not finite"),
    (dict(velocities=np.array([[0.0] * 6, [0, math.inf, 0, 0, 0, 0]])), "goal",
     r"points\[1\].velocities \(joint_2\): inf"),
    (dict(velocities=None, accelerations=np.zeros((2, 6))), "goal",
     "accelerations without velocities"),
    (dict(positions=np.array([[0.0] * 6, [0, 0, 1.6, 0, 0, 0]])), "goal",
     r"points\[1\].positions \(joint_3\): 1.6 is beyond its upper limit 1.484"),
    (dict(positions=np.array([[0, -1.8, 0, 0, 0, 0], [0.0] * 6])), "goal",
     r"points\[0\].positions \(joint_2\): -1.8 is beyond its lower limit -1.745"),
])
def test_what_a_controller_refuses_is_named(change, kind, message):
    arguments = dict(GOOD, **change)
    names = arguments.pop("names")
    problem = point_problems(names, arguments["times"], arguments["positions"],
                             arguments["velocities"], arguments["accelerations"],
                             CHAIN.joints)
    assert problem is not None and problem[0] == kind
    assert re.search(message, problem[1]), problem[1]


def test_good_points_in_any_joint_order_pass():
    order = [5, 0, 4, 1, 3, 2]
    assert point_problems([NAMES[i] for i in order], [0.0, 1.0], np.zeros((2, 6)),
                          None, None, CHAIN.joints) is None
