"""The simulated controller's core (dq_fk.ros.trajectory_controller),
without ROS: what joint_trajectory_controller does with goals, checked
against the laws written out here (the quintic time law between points at
rest, the first-order lag's exponential), step by step."""

import math
import os

import numpy as np
import pytest

import dq_fk
from dq_fk.ros.trajectory_controller import (GOAL_TOLERANCE_VIOLATED, INVALID_GOAL,
                                             INVALID_JOINTS, PATH_TOLERANCE_VIOLATED,
                                             SUCCESSFUL, Rejected, Tolerances,
                                             TrajectoryController)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CHAIN = dq_fk.DHChain.from_yaml(os.path.join(ROOT, "config", "lirl15_dh.yaml"))
NAMES = CHAIN.joint_names
N = len(NAMES)
RATE = 100.0
TARGET = np.array([0.5, -0.4, 0.3, 1.0, -0.8, 2.0])


def controller(lag=0.0, path=None, goal=None, goal_time=0.0, start=None):
    return TrajectoryController(
        CHAIN.joints, np.zeros(N) if start is None else start,
        Tolerances.defaults(N, path=path, goal=goal, goal_time=goal_time), lag)


def move(core, duration=2.0, target=TARGET, **tolerances):
    """A plan from rest at zero to rest at ``target`` in ``duration`` s."""
    return core.check(NAMES, [0.0, duration], [np.zeros(N), target], np.zeros((2, N)),
                      np.zeros((2, N)), **tolerances)


def smoothstep(u):
    u = min(max(u, 0.0), 1.0)
    return u ** 3 * (10 - 15 * u + 6 * u * u)


def run(core, begin, end, rate=RATE):
    """Steps from ``begin`` to ``end`` s; the outcomes with their times."""
    outcomes = []
    for k in range(int(round((end - begin) * rate)) + 1):
        step = core.step(begin + k / rate)
        if step.outcome is not None:
            outcomes.append((step.time, step.outcome))
    return outcomes


def test_without_lag_the_joints_follow_the_trajectory_and_the_goal_succeeds():
    core = controller(path=np.full(N, 1e-9), goal=np.full(N, 1e-9))
    assert core.start(10.0, 10.0, move(core), goal="A") is None
    for k in range(0, 201, 7):
        t = 10.0 + k / RATE
        step = core.step(t)
        np.testing.assert_allclose(step.actual.positions, TARGET * smoothstep((t - 10) / 2),
                                   rtol=0, atol=1e-12)
        assert step.outcome is None
    outcomes = run(core, 12.0, 12.5)
    assert outcomes == [(12.0, ("A", SUCCESSFUL, ""))]
    np.testing.assert_allclose(core.actual.positions, TARGET, rtol=0, atol=1e-15)
    assert core.goal is None


def test_a_first_order_lag_closes_the_gap_by_exp_of_minus_dt_over_lag_each_step():
    lag = 0.2
    core = controller(lag=lag)
    core.start(0.0, 0.0, core.check(NAMES, [0.01], [TARGET]), goal="A")
    run(core, 0.0, 0.05)                    # the desired state reaches TARGET at 0.01 s
    gaps = []
    for k in range(1, 40):
        step = core.step(0.05 + k / RATE)
        gaps.append(TARGET - step.actual.positions)
        # velocity: the step's difference of positions
        if k > 1:
            np.testing.assert_allclose(step.actual.velocities,
                                       (gaps[-2] - gaps[-1]) * RATE, rtol=1e-9)
    ratios = np.array(gaps[1:]) / np.array(gaps[:-1])
    np.testing.assert_allclose(ratios, math.exp(-1 / (RATE * lag)), rtol=1e-9)


def test_a_path_tolerance_broken_by_the_lag_aborts_the_goal_and_holds_the_joints():
    tolerance = 0.01
    core = controller(lag=0.1, path=np.full(N, tolerance))
    core.start(0.0, 0.0, move(core), goal="A")
    errors, outcome = [], None
    for k in range(201):
        t = k / RATE
        step = core.step(t)
        errors.append(np.abs(step.desired.positions - step.actual.positions))
        if step.outcome is not None:
            outcome = (t, step.outcome)
            break
    t, (goal, code, text) = outcome
    assert (goal, code) == ("A", PATH_TOLERANCE_VIOLATED) and 0 < t < 2.0
    joint = int(np.argmax(errors[-1] > tolerance))
    assert errors[-1][joint] > tolerance and np.all(errors[-2] <= tolerance)
    assert text.startswith(f"{NAMES[joint]} path error ")
    assert abs(abs(float(text.split()[-1])) - errors[-1][joint]) < 1e-6
    held = core.actual.positions.copy()
    for k in range(1, 5):
        step = core.step(t + k / RATE)
        np.testing.assert_array_equal(step.actual.positions, held)
        assert not step.actual.velocities.any() and step.outcome is None
    assert core.goal is None


def test_a_goal_tolerance_waits_for_the_goal_time_then_fails_or_succeeds():
    lag = 0.1
    for goal_time, expected in ((0.05, GOAL_TOLERANCE_VIOLATED), (2.0, SUCCESSFUL)):
        core = controller(lag=lag, goal=np.full(N, 1e-3), goal_time=goal_time)
        core.start(0.0, 0.0, move(core), goal="A")
        (t, (goal, code, text)), = run(core, 0.0, 5.0)
        assert (goal, code) == ("A", expected)
        if expected == SUCCESSFUL:
            gap = np.abs(TARGET - core.actual.positions)
            assert 2.0 < t < 2.0 + goal_time and np.all(gap <= 1e-3)
            assert np.all(np.abs(core.actual.velocities) <= 0.01)
        else:
            assert t == pytest.approx(2.05) and "goal error" in text


def test_the_goal_time_and_the_tolerances_of_a_goal_replace_the_defaults():
    defaults = Tolerances.defaults(N, path=np.full(N, 0.1), goal=np.full(N, 0.2),
                                   goal_time=1.0)
    changed = defaults.for_goal(NAMES, [("joint_1", 0.5, 0.0, 0.0), ("joint_2", -1, 0, 0),
                                        ("elsewhere", 9.0, 9.0, 9.0)],
                                [("joint_3", 0.0, 0.3, 0.0)], 2.5)
    assert changed.path[:3, 0].tolist() == [0.5, 0.0, 0.1]
    assert changed.goal[2].tolist() == [0.2, 0.3, 0.0]
    assert changed.goal[0].tolist() == [0.2, 0.01, 0.0]
    assert changed.goal_time == 2.5
    assert defaults.for_goal(NAMES, [], [], -1.0).goal_time == 0.0
    assert defaults.for_goal(NAMES, [], [], 0.0).goal_time == 1.0
    assert defaults.path[0, 0] == 0.1       # the defaults stay
    with pytest.raises(Rejected) as refused:
        defaults.for_goal(NAMES, [("joint_1", math.nan, 0, 0)], [], 0.0)
    assert refused.value.code == INVALID_GOAL


def test_a_cancel_holds_the_joints_where_they_are_from_the_next_step():
    core = controller(lag=0.05)
    core.start(0.0, 0.0, move(core), goal="A")
    run(core, 0.0, 0.8)
    moving = core.actual
    assert np.any(moving.velocities)
    assert core.hold(0.805) == "A" and core.goal is None
    for k in range(1, 6):
        step = core.step(0.80 + k / RATE)
        np.testing.assert_array_equal(step.actual.positions, moving.positions)
        assert not step.actual.velocities.any() and step.outcome is None


def test_a_new_goal_takes_over_from_the_desired_state_of_the_old_one():
    core = controller()
    core.start(0.0, 0.0, move(core), goal="A")
    run(core, 0.0, 1.0)
    before = core.desired(1.0)
    other = core.check(NAMES, [0.0, 1.5], [np.zeros(N), -TARGET / 2], np.zeros((2, N)),
                       np.zeros((2, N)))
    assert core.start(1.0, 1.0, other, goal="B") == "A"
    after = core.desired(1.0)
    for old, new in zip(before, after):
        np.testing.assert_allclose(new, old, rtol=0, atol=1e-12)
    assert run(core, 1.01, 3.0) == [(2.5, ("B", SUCCESSFUL, ""))]
    np.testing.assert_allclose(core.actual.positions, -TARGET / 2, rtol=0, atol=1e-15)


def test_a_goal_that_starts_later_lets_the_old_one_run_until_then():
    core = controller()
    core.start(0.0, 0.0, move(core), goal="A")
    later = core.check(NAMES, [0.0, 1.0], [np.zeros(N), -TARGET / 2])
    assert core.start(0.5, 1.2, later, goal="B") == "A"
    np.testing.assert_allclose(core.desired(1.1).positions, TARGET * smoothstep(0.55),
                               rtol=0, atol=1e-12)
    assert run(core, 0.5, 1.19) == []      # B's segments have not begun
    np.testing.assert_allclose(core.desired(2.2).positions, -TARGET / 2, rtol=0, atol=1e-12)


@pytest.mark.parametrize("names, times, positions, code, message", [
    (NAMES[:5] + ["wrist"], [0.0], [np.zeros(N)], INVALID_JOINTS, "unknown: wrist"),
    (NAMES[1:], [0.0], [np.zeros(N - 1)], INVALID_JOINTS, "missing: joint_1"),
    (NAMES, [0.0, 2.0, 1.0], [np.zeros(N)] * 3, INVALID_GOAL, "not after"),
    (NAMES, [0.0], [[0, 0, math.nan, 0, 0, 0]], INVALID_GOAL, "nan is not finite"),
    (NAMES, [1.0], [[3.0, 0, 0, 0, 0, 0]], INVALID_GOAL, "beyond its upper limit"),
])
def test_bad_trajectories_are_refused_and_change_nothing(names, times, positions, code,
                                                         message):
    core = controller()
    core.start(0.0, 0.0, move(core), goal="A")
    with pytest.raises(Rejected) as refused:
        core.check(names, times, positions)
    assert refused.value.code == code and message in refused.value.text
    assert core.goal == "A"
    assert run(core, 0.0, 2.2)[0][1] == ("A", SUCCESSFUL, "")


def test_a_trajectory_all_in_the_past_is_refused():
    core = controller()
    plan = move(core, duration=1.0)
    with pytest.raises(Rejected) as refused:
        core.start(10.0, 5.0, plan, goal="A")
    assert refused.value.code == INVALID_GOAL
    assert "all 2 trajectory point(s)" in refused.value.text and "4.000000 s" in refused.value.text
    assert core.goal is None
    assert core.start(10.0, 9.5, plan, goal="B") is None   # half in the past: the rest runs
    np.testing.assert_allclose(core.desired(11.0).positions, TARGET, rtol=0, atol=1e-15)
