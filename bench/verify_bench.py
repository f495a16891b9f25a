#!/usr/bin/env python3
"""How long ``verify`` takes on the pick-and-place program in the cell, one run.

Prints, from one run on the same machine state (LIRL15, the cell
config/scenes/lirl15_cell.yaml, its SRDF, config/lirl15_joint_limits.yaml,
the compiled sphere checks):

* ``verify`` of config/trajectories/pick_and_place_program.yaml (12.5 s of
  motion; loaded beforehand: loading solves its inverse kinematics, timed
  apart), median of the rounds: collisions all along by conservative
  advancement, the limits, the singularities; the exact checks (FCL pair
  distances) and sphere-bound configurations it made, and the time per
  exact check measured alone;
* against the same question asked at discrete instants, as MoveIt's
  trajectory validation asks it: the exact ``in_collision`` of every
  configuration at 100 Hz and at 1 kHz (one batch each), which promise
  nothing between their samples (test_verify.py shows a graze that 100 Hz
  misses). The ratios say what the promise costs, or saves.

The target of issue 18: verifying the program at most 0.5 s. The CPU and
the machine's load are printed: on a shared machine the numbers move with
the load.

    .ws/venv/bin/python3 bench/verify_bench.py [--rounds 5]
"""

import argparse
import os
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "src"))

import numpy as np  # noqa: E402

from collision_bench import cpu_model  # noqa: E402
from dq_fk import CollisionModel, JointTrajectory, Scene, verify  # noqa: E402
from dq_fk.description.joint_limits_file import read_joint_limits  # noqa: E402

ROOT = os.path.dirname(HERE)
URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
CELL = os.path.join(ROOT, "config", "scenes", "lirl15_cell.yaml")
LIMITS = os.path.join(ROOT, "config", "lirl15_joint_limits.yaml")
PROGRAM = os.path.join(ROOT, "config", "trajectories", "pick_and_place_program.yaml")
TARGET = 0.5    # s


def _median(function, rounds):
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _discrete(model, trajectory, scene, rate):
    """Exact collision checks at ``rate`` Hz, each stretch in its own scene."""
    joints = model.tree.commanded_joints
    times = np.arange(0.0, trajectory.duration, 1.0 / rate)
    q = trajectory.sample_joints(joints, times)[0]
    for start, end, current in model.scenes_along(scene, trajectory):
        inside = (times >= start) & (times < end)
        if inside.any():
            model.in_collision(q[inside], current, backend="numba")
    return len(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    print(f"machine: {cpu_model()}, {os.cpu_count()} cores, load "
          f"{os.getloadavg()[0]:.2f}; numpy {np.__version__}")
    model = CollisionModel.from_urdf(URDF)
    joints = model.tree.commanded_joints
    scene = Scene.from_file(CELL)
    limits = read_joint_limits(LIMITS, joints)
    start = time.perf_counter()
    trajectory = JointTrajectory.from_file(PROGRAM, joints, model=model.tree)
    loading = time.perf_counter() - start
    report = verify(trajectory, model, scene, limits, backend="numba")   # warm: kernels, FCL
    assert report.ok, report.text()

    seconds = _median(lambda: verify(trajectory, model, scene, limits, backend="numba"),
                      args.rounds)
    checks, configurations = report.sweep.exact_checks, report.sweep.sphere_checks
    q = trajectory.sample_joints(joints, 6.0)[0]
    pair = model.pair_names(scene).index(("link_4", "link_6"))
    one_check = _median(lambda: model.pair_distances(q, [pair], scene, "numba"), 200)
    print(f"program: {os.path.relpath(PROGRAM, ROOT)}, {trajectory.duration:g} s of motion, "
          f"{len(trajectory.times)} knots (loading it, inverse kinematics: {loading:.2f} s)")
    print(f"verify: {seconds * 1000:.0f} ms (median of {args.rounds}; target at most "
          f"{TARGET * 1000:.0f} ms: {'met' if seconds <= TARGET else 'NOT MET'})")
    print(f"  {checks} exact pair distances (one alone: {one_check * 1e6:.0f} us, the "
          f"wrist pair), {configurations} configurations of sphere bounds; "
          f"{seconds / max(checks, 1) * 1e6:.0f} us of verify per exact check")
    for rate in (100.0, 1000.0):
        count = _discrete(model, trajectory, scene, rate)
        elapsed = _median(lambda: _discrete(model, trajectory, scene, rate), args.rounds)
        print(f"discrete exact checks at {rate:g} Hz ({count} configurations, no promise "
              f"between them): {elapsed * 1000:.0f} ms; verify / this = "
              f"{seconds / elapsed:.2f}")


if __name__ == "__main__":
    main()
