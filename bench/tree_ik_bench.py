#!/usr/bin/env python3
"""URDF closed-form inverse kinematics speed (issue 19), against the DH
chain's, one run.

For LIRL15's URDF (against config/lirl15_dh.yaml's chain) and the UR5
layout of test/urdf/ur5_layout.urdf (against the equivalent DH chain the
tree reads, ``closed_form_chain``), on reachable targets (the FK of seeded
random joint values within the limits), median wall and thread-CPU
microseconds of one call, the contenders interleaved block by block:

* ``tree.ik_all(dq)`` against ``chain.ik_all(dq)``: what the tree adds
  (the joint order, its input checks);
* ``tree.ik(dq, q0=q)`` (the closed form, q0 a little off the solution)
  against ``chain.ik`` and against the numerical ``tree.ik(..., seeds=1)``
  that the teleop ran before;
* the teleop's solve (the configuration kept, the closed form run by
  Python: ``teleop.CLOSED_FORM_BACKEND``).

    .ws/venv/bin/python bench/tree_ik_bench.py [--calls 200] [--rounds 7]
"""

import argparse
import os
import statistics
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "src"))

import dq_fk  # noqa: E402
from bench_support import machine  # noqa: E402



def timed(contenders, rounds, calls):
    """``{name: (median wall us, median thread-CPU us)}`` of one call."""
    samples = {name: ([], []) for name, _ in contenders}
    for _ in range(rounds):
        for name, function in contenders:
            wall, cpu = time.perf_counter(), time.thread_time_ns()
            for k in range(calls):
                function(k)
            samples[name][0].append((time.perf_counter() - wall) / calls * 1e6)
            samples[name][1].append((time.thread_time_ns() - cpu) / calls * 1e-3)
    return {name: (statistics.median(w), statistics.median(c))
            for name, (w, c) in samples.items()}


def bench(name, tree, chain, calls, rounds):
    link = tree.end_link()
    generator = np.random.default_rng(19)
    q = generator.uniform(np.maximum(tree.lower_limits, -np.pi),
                          np.minimum(tree.upper_limits, np.pi), (calls, 6))
    targets = tree.fk(q, links=[link])[:, 0]
    near = q + 0.01
    keep = tree.ik_all(targets[0], q0=q[0], link=link)[0].configuration
    keep = {"shoulder": keep.shoulder, "elbow": keep.elbow, "wrist": keep.wrist}
    contenders = [
        ("tree.ik_all", lambda k: tree.ik_all(targets[k])),
        ("chain.ik_all", lambda k: chain.ik_all(targets[k])),
        ("tree.ik closed form", lambda k: tree.ik(targets[k], q0=near[k])),
        ("chain.ik closed form", lambda k: chain.ik(targets[k], q0=near[k])),
        ("tree.ik seeds=1 (teleop before)",
         lambda k: tree.ik(targets[k], q0=near[k], seeds=1)),
        ("teleop solve (numpy backend)",
         lambda k: tree.ik(targets[k], q0=near[k], configuration=keep, backend="numpy")),
    ]
    for _, function in contenders:   # compile and warm up
        function(0)
    results = timed(contenders, rounds, calls)
    print(f"\n{name}: median of {rounds} rounds of {calls} calls, one target a call")
    base = results["chain.ik_all"][0]
    for label, (wall, cpu) in results.items():
        print(f"  {label:34s} {wall:9.1f} us wall {cpu:9.1f} us CPU "
              f"({wall / base:5.2f}x chain.ik_all)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args()
    print(machine())
    print(f"load before: {open('/proc/loadavg').read().strip()}")
    lirl15 = dq_fk.KinematicTree.from_file(os.path.join(ROOT, "urdf", "lirl15.urdf"))
    bench("LIRL15 (URDF vs config/lirl15_dh.yaml)", lirl15,
          dq_fk.DHChain.from_yaml(os.path.join(ROOT, "config", "lirl15_dh.yaml")),
          args.calls, args.rounds)
    ur5 = dq_fk.KinematicTree.from_file(os.path.join(ROOT, "test", "urdf", "ur5_layout.urdf"))
    bench("UR5 layout (URDF vs its closed_form_chain)", ur5, ur5.closed_form_chain(),
          args.calls, args.rounds)
    print(f"\nload after: {open('/proc/loadavg').read().strip()}")


if __name__ == "__main__":
    main()
