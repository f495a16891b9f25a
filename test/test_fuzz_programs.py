"""Fuzzing the programs of task-space moves (seeded, as test/test_fuzz_files.py).

The shipped programs (config/trajectories/*_program.yaml, and
pick_and_place_optimal.yaml, loaded with LIRL15's joint limits), with bytes,
tokens and YAML structure mutated by test/test_fuzz_files.py's strategies,
loaded against LIRL15 with its kinematics. Every load ends within the
watchdog in one ``InputError`` line naming the file, or in a trajectory
whose knots and samples are finite, within the joint limits, and whose tool
poses at the knots of its task-space segments are unit dual quaternions.
"""

import glob
import os

import numpy as np
from hypothesis import given, strategies as st

from dq_fk import JointTrajectory
from dq_fk.description.joint_limits_file import read_joint_limits
from dq_fk.description.trajectory_files import LIMIT_SLACK
from test_fuzz_files import (LIRL15, YAML_NASTY, byte_mutations, folder,  # noqa: F401
                             fuzz, outcome, target, token_mutations,
                             yaml_tree_mutations)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PROGRAMS = sorted(glob.glob(os.path.join(ROOT, "config", "trajectories", "*_program.yaml"))
                  + [os.path.join(ROOT, "config", "trajectories", "pick_and_place_optimal.yaml")])
LIMITS = read_joint_limits(os.path.join(ROOT, "config", "lirl15_joint_limits.yaml"),
                           LIRL15.joints)


def _read(path):
    with open(path, "rb") as stream:
        return stream.read()


ORIGINALS = {path: _read(path) for path in PROGRAMS}


def load_program(path):
    return JointTrajectory.from_file(path, LIRL15.joints, model=LIRL15, limits=LIMITS)


def check_program(path, data):
    with open(path, "wb") as stream:
        stream.write(data)
    trajectory = outcome(load_program, path)
    if trajectory is None:
        return None
    times, positions = trajectory.times, trajectory.positions
    assert np.all(np.isfinite(times)) and times[0] == 0 and np.all(np.diff(times) > 0)
    for array in (positions, trajectory.departures, trajectory.arrivals):
        assert np.all(np.isfinite(array))
    lower, upper = LIRL15.lower_limits - LIMIT_SLACK, LIRL15.upper_limits + LIMIT_SLACK
    assert np.all(positions >= lower) and np.all(positions <= upper)
    t = np.random.default_rng(0).uniform(-1.0, trajectory.duration + 1.0, 200)
    sampled, velocities = trajectory.sample(t, loop=True)
    assert np.all(np.isfinite(sampled)) and np.all(np.isfinite(velocities))
    assert np.all(sampled >= lower) and np.all(sampled <= upper)
    poses = LIRL15.fk(positions)
    np.testing.assert_allclose(np.linalg.norm(poses[:, :4], axis=1), 1.0, atol=1e-12)
    return trajectory


def originals_and(mutations):
    return st.sampled_from(PROGRAMS).flatmap(
        lambda path: st.tuples(st.just(path), mutations(ORIGINALS[path])))


@fuzz(60)
@given(originals_and(byte_mutations))
def test_programs_with_mutated_bytes(folder, case):   # noqa: F811
    check_program(target(folder, case[0]), case[1])


@fuzz(60)
@given(originals_and(lambda o: token_mutations(o, YAML_NASTY)))
def test_programs_with_mutated_tokens(folder, case):   # noqa: F811
    check_program(target(folder, case[0]), case[1])


@fuzz(100)
@given(originals_and(yaml_tree_mutations))
def test_programs_with_mutated_structure(folder, case):   # noqa: F811
    check_program(target(folder, case[0]), case[1])


def test_the_original_programs_load_and_pass_the_checks(folder):   # noqa: F811
    assert len(PROGRAMS) == 4
    for path in PROGRAMS:
        assert check_program(target(folder, path), ORIGINALS[path]) is not None
