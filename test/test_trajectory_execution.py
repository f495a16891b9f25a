"""The player's side of the execution without a master
(dq_fk.ros.trajectory_execution): the checks before anything is sent, and
the time the arm is given to reach the start."""

import os

import pytest

import dq_fk
from dq_fk.kinematics.trajectory_points import controller_points
from dq_fk.ros.trajectory_execution import (MIN_APPROACH, START_TOLERANCE, approach_delay,
                                            check_before_sending)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CHAIN = dq_fk.DHChain.from_yaml(os.path.join(ROOT, "config", "lirl15_dh.yaml"))


def test_points_a_controller_would_refuse_are_not_sent():
    # built directly: JointTrajectory.from_file would refuse the limit itself
    trajectory = dq_fk.JointTrajectory(["joint_3"], [0.0, 1.0], [[0.0], [1.6]],
                                       source="reach.yaml")
    points = controller_points(trajectory, CHAIN.joints)
    with pytest.raises(dq_fk.InputError, match=r"^reach.yaml: not sent to the controller: "
                                               r"points\[1\].positions \(joint_3\): 1.6 is "
                                               r"beyond its upper limit 1.484$"):
        check_before_sending(trajectory, points, CHAIN.joints)
    fine = dq_fk.JointTrajectory(["joint_3"], [0.0, 1.0], [[0.0], [1.4]])
    check_before_sending(fine, controller_points(fine, CHAIN.joints), CHAIN.joints)


def test_the_arm_away_from_the_start_is_given_time_for_a_quintic_move_there():
    trajectory = dq_fk.JointTrajectory(["joint_2", "joint_5"], [0.0, 1.0],
                                       [[0.2, 1.0], [0.0, 0.0]])
    points = controller_points(trajectory, CHAIN.joints)
    names = CHAIN.joint_names[::-1]             # any order, as joint_states has them
    at = dict(zip(CHAIN.joint_names, points.positions[0]))
    here = [at[n] for n in names]
    assert approach_delay(points, names, here, 0.5) == (0.0, None, 0.0)
    away = dict(at, joint_5=at["joint_5"] - 0.8, joint_2=at["joint_2"] + 0.3)
    delay, joint, gap = approach_delay(points, names, [away[n] for n in names], 0.5)
    # a quintic move at rest at both ends peaks at 15/8 of its mean speed
    assert (joint, gap) == ("joint_5", pytest.approx(0.8))
    assert delay == pytest.approx(15 / 8 * 0.8 / 0.5)
    near = dict(at, joint_1=at["joint_1"] + 0.9 * START_TOLERANCE)
    assert approach_delay(points, names, [near[n] for n in names], 0.5)[0] == 0.0
    short = dict(at, joint_1=at["joint_1"] + 0.01)
    assert approach_delay(points, names, [short[n] for n in names], 0.5)[0] == MIN_APPROACH
    assert approach_delay(points, ["gripper"], [0.3], 0.5) == (0.0, None, 0.0)
