#!/usr/bin/env python3
"""How long retiming a program takes, and the cycle times it gives.

Loads config/trajectories/pick_and_place_program.yaml at constant path
speed (``interpolation: linear``: how a move as fast as the limits allow is
sampled), then retimes every move within config/lirl15_joint_limits.yaml
(``program_timing.retime_program``: TOPP-RA per move, then the knots of the
result), which is what ``timing: optimal`` does after the inverse
kinematics. Prints the CPU, the median and the best of the rounds, and the
pick-and-place cycle time before (the program's own timing) and after, and
that of config/trajectories/pick_and_place_optimal.yaml.

The target of issue 18: retiming it at most 0.2 s. On a shared machine the
numbers move with the load.

    .ws/venv/bin/python3 bench/retime_bench.py [--rounds 7]
"""

import argparse
import os
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from bench_support import ROOT, machine  # noqa: E402  (puts src on the path)
from dq_fk import DHChain, JointTrajectory  # noqa: E402
from dq_fk.description.joint_limits_file import read_joint_limits  # noqa: E402
from dq_fk.kinematics.program_timing import retime_program  # noqa: E402

TARGET = 0.2     # s
TRAJECTORIES = os.path.join(ROOT, "config", "trajectories")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args()
    chain = DHChain.from_yaml(os.path.join(ROOT, "config", "lirl15_dh.yaml"))
    limits = read_joint_limits(os.path.join(ROOT, "config", "lirl15_joint_limits.yaml"),
                               chain.joints)
    program = os.path.join(TRAJECTORIES, "pick_and_place_program.yaml")
    given = JointTrajectory.from_file(program, chain.joints, model=chain)
    untimed = JointTrajectory.from_file(program, chain.joints, interpolation="linear",
                                        model=chain)
    moves = {label: 1.0 for label, _, _ in untimed.segments if "(wait)" not in label}
    seconds = []
    for _ in range(args.rounds):
        start = time.perf_counter()
        retimed = retime_program(untimed, moves, limits)
        seconds.append(time.perf_counter() - start)
    shipped = JointTrajectory.from_file(os.path.join(TRAJECTORIES, "pick_and_place_optimal.yaml"),
                                        chain.joints, model=chain, limits=limits)
    median = statistics.median(seconds)
    print(machine())
    print(f"retiming pick_and_place_program.yaml ({len(moves)} moves, {len(untimed.times)} "
          f"knots in, {len(retimed.times)} out): median {median:.3f} s, best "
          f"{min(seconds):.3f} s of {args.rounds} rounds (target: at most {TARGET:g} s: "
          f"{'met' if median <= TARGET else 'MISSED'})")
    print(f"cycle time of pick_and_place_program.yaml: {given.duration:.3f} s as given, "
          f"{retimed.duration:.3f} s as fast as config/lirl15_joint_limits.yaml allows")
    print(f"cycle time of pick_and_place_optimal.yaml: {shipped.duration:.3f} s")


if __name__ == "__main__":
    main()
