#!/usr/bin/env python3
"""Closed-form inverse kinematics speed (issue 19), against baselines, one run.

For LIRL15 (spherical wrist) and UR5 (UR wrist), on reachable targets (the
FK of seeded random joint values within the limits), every solution of
each target:

* one call, median microseconds of wall and of this thread's CPU time
  (``time.thread_time``: what other work on the machine takes is not
  counted), the contenders interleaved: ``chain.ik_all(dq)`` (the whole
  API: input checks, the kernel, the FK check, the turns, the result
  object), the compiled call it makes (``closed_form_call.every_solution``)
  alone, the compiled kernel's ``solve`` alone, the same kernel run by
  Python (the numpy backend's fallback), ``chain.ik(dq, q0)`` by the
  closed form (the solution nearest ``q0``, a program's knot) and the same
  on the arm's URDF tree (``tree.ik``), and the numerical search that
  ``chain.ik`` did before (``seeds=200``, from the middle of the limits:
  one solution, not all);
* a batch, ns per target (best round, wall and the CPU time of all the
  process's threads): ``chain.ik_all(D)`` (on
  every core), the same without the turns (``respect_limits=False``: the
  up to 8 solutions in ``(-pi, pi]``), the compiled kernel's
  ``solve_batch`` alone on one thread and on every core, and the numerical
  batch ``chain.ik(D, seeds=200)``.

Ratios are printed against the issue's targets: one call at most 3 us, a
batch at most 300 ns a target; and against the numerical search.

    .ws/venv/bin/python bench/ik_bench.py [--n 4000] [--rounds 7] [--quick]
"""

import argparse
import math
import os
import statistics
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "src"))

import dq_fk  # noqa: E402
from bench_support import machine  # noqa: E402
from fk_bench import CONFIG  # noqa: E402

from dq_fk.kinematics import closed_form_ik  # noqa: E402
from dq_fk.kinematics.kernels import closed_form_solve  # noqa: E402
from dq_fk.kinematics.kernels.closed_form_numba import compiled  # noqa: E402
from dq_fk.kinematics.kernels.numba_backend import in_parallel  # noqa: E402

SINGLE_TARGET_US = 3.0
BATCH_TARGET_NS = 300.0


def kernel_call(kernel, geometry):
    """``f(dq)``: the kernel's ``solve`` on one target, outputs made once."""
    outputs = (np.zeros((8, 6)), np.zeros(8, dtype=np.int64), np.zeros((8, 2)))
    prefer = np.zeros(6)
    return lambda dq: kernel.solve(geometry, prefer, dq, *outputs)


def one_call(closed):
    """``f(dq)``: the compiled call ``ik_all(dq)`` makes, alone."""
    return lambda dq: compiled().every_solution(closed._one_target[0], dq,
                                                closed._no_preference)


def kernel_batch(kernel, geometry, count, every_core=False):
    outputs = (np.zeros((count, 8, 6)), np.zeros((count, 8), dtype=np.int64),
               np.zeros((count, 8, 2)), np.zeros(count, dtype=np.int64))
    prefer = np.zeros((count, 6))
    if not every_core:
        return lambda goal: kernel.solve_batch(geometry, prefer, goal, *outputs)
    return lambda goal: in_parallel(lambda a, b: kernel.solve_batch(
        geometry, prefer[a:b], goal[a:b], *(o[a:b] for o in outputs)), count,
        closed_form_ik.PARALLEL_MIN)


def best_batch(contenders, argument, rounds):
    """Best-of-rounds seconds of one call, ``(wall, CPU of the process's
    threads)``, of each (name, function), interleaved."""
    best = {name: (math.inf, math.inf) for name, _ in contenders}
    for _ in range(rounds):
        for name, function in contenders:
            wall, cpu = time.perf_counter(), time.process_time()
            function(argument)
            best[name] = tuple(min(b, t) for b, t in zip(best[name], (
                time.perf_counter() - wall, time.process_time() - cpu)))
    return best


def median_single(contenders, rounds, calls):
    """Median seconds a call, ``(wall, thread CPU)``, of each (name,
    function, inputs), interleaved round by round."""
    samples = {name: ([], []) for name, _, _ in contenders}
    for r in range(rounds):
        for name, function, inputs in contenders:
            block = inputs[(r * calls) % len(inputs):][:calls]
            wall, cpu = time.perf_counter(), time.thread_time()
            for dq in block:
                function(dq)
            samples[name][1].append((time.thread_time() - cpu) / len(block))
            samples[name][0].append((time.perf_counter() - wall) / len(block))
    return {name: tuple(statistics.median(v) for v in values)
            for name, values in samples.items()}


TREES = {"lirl15": ("urdf", "lirl15.urdf"), "ur5": ("test", "urdf", "ur5_layout.urdf")}


def knots(q, fk):
    """``(target, q0)`` pairs: the pose ``fk`` of each row of ``q`` and the
    row moved by 0.01 rad (the knot before, as a program solves them)."""
    return list(zip(fk(q), q + 0.01))


def bench_robot(name, n, rounds, calls, numeric_count):
    chain = dq_fk.DHChain.from_yaml(os.path.join(os.path.dirname(CONFIG), f"{name}_dh.yaml"))
    tree = dq_fk.KinematicTree.from_file(os.path.join(os.path.dirname(HERE), *TREES[name]))
    closed = chain.closed_form
    rng = np.random.default_rng(19)
    q = rng.uniform(chain.lower_limits, chain.upper_limits, (n, 6))
    goal = chain.fk(q)
    link = tree.end_link()
    q_tree = rng.uniform(np.maximum(tree.lower_limits, -np.pi),
                         np.minimum(tree.upper_limits, np.pi), (calls, len(tree.joint_names)))
    tree_knots = knots(q_tree, lambda v: tree.fk(v, links=[link])[:, 0])
    chain_knots = knots(q[:calls], chain.fk)
    chain.ik_all(goal[:2])                          # compiled outside the timing
    chain.ik(*chain_knots[0]), tree.ik(*tree_knots[0])
    single = [("ik_all(dq)", lambda dq: chain.ik_all(dq), goal),
              ("every_solution (compiled)", one_call(closed), goal),
              ("kernel solve", kernel_call(compiled(), closed.geometry), goal),
              ("kernel in Python", kernel_call(closed_form_solve, closed.geometry),
               goal[:calls]),
              ("chain.ik(dq, q0)", lambda knot: chain.ik(*knot), chain_knots),
              ("tree.ik(dq, q0)", lambda knot: tree.ik(*knot), tree_knots),
              ("numerical ik, seeds=200", lambda dq: chain.ik(dq, seeds=200),
               goal[:numeric_count])]
    one = median_single(single[:6], rounds, calls)
    one.update(median_single(single[6:], 3, min(calls, numeric_count)))
    batch = {"ik_all(D)": lambda d: chain.ik_all(d),
             "ik_all(D), no turns": lambda d: chain.ik_all(d, respect_limits=False),
             "kernel solve_batch": kernel_batch(compiled(), closed.geometry, n),
             "kernel, every core": kernel_batch(compiled(), closed.geometry, n, True)}
    many = {k: (wall / n, cpu / n)
            for k, (wall, cpu) in best_batch(list(batch.items()), goal, rounds).items()}
    numeric = goal[:numeric_count]
    # compiled (its parallel path too: from dls_numba.PARALLEL_MIN targets)
    # outside the timing, on other targets
    chain.ik(goal[-numeric_count:], seeds=200)
    wall, cpu = time.perf_counter(), time.process_time()
    chain.ik(numeric, seeds=200)
    many["numerical ik(D), seeds=200"] = ((time.perf_counter() - wall) / numeric_count,
                                          (time.process_time() - cpu) / numeric_count)
    solutions = chain.ik_all(goal)
    return chain, closed.kind, one, many, len(solutions) / n, \
        float(max(solutions.position_error.max(), solutions.rotation_error.max()))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=4000, help="targets in a batch")
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--quick", action="store_true", help="a small run (a check)")
    args = parser.parse_args()
    n, calls, numeric_count = (500, 50, 5) if args.quick else (args.n, 1000, 50)
    print(f"machine: {machine()}")
    print(load())
    for name in ("lirl15", "ur5"):
        chain, kind, one, many, per_target, worst = bench_robot(
            name, n, args.rounds, calls, numeric_count)
        print(f"\n{name} ({kind} wrist): {per_target:.2f} solutions a target within the "
              f"limits (turns included), worst FK error {worst:.2g} (m, rad)")
        print("  one call, median us:            wall    thread CPU")
        for what, (wall, cpu) in one.items():
            print(f"    {what:<28} {wall * 1e6:9.3f} {cpu * 1e6:10.3f}")
        print("  batch, ns a target:              wall    CPU (all threads)")
        for what, (wall, cpu) in many.items():
            print(f"    {what:<28} {wall * 1e9:9.1f} {cpu * 1e9:10.1f}")
        wall, cpu = (t / per_target for t in many["ik_all(D)"])
        print(f"    {'ik_all(D), a solution':<28} {wall * 1e9:9.1f} {cpu * 1e9:10.1f}")
        call, numeric = one["ik_all(dq)"][1], one["numerical ik, seeds=200"][1]
        print(f"  ratios (CPU): ik_all(dq) {call * 1e6 / SINGLE_TARGET_US:.2f}x the 3 us "
              f"target, its compiled call "
              f"{one['every_solution (compiled)'][1] * 1e6 / SINGLE_TARGET_US:.2f}x, the "
              f"kernel {one['kernel solve'][1] * 1e6 / SINGLE_TARGET_US:.2f}x; batch "
              f"ik_all {many['ik_all(D)'][0] * 1e9 / BATCH_TARGET_NS:.2f}x the 300 ns target "
              f"(wall; {many['ik_all(D), no turns'][0] * 1e9 / BATCH_TARGET_NS:.2f}x without "
              f"the turns), the kernel on every core "
              f"{many['kernel, every core'][0] * 1e9 / BATCH_TARGET_NS:.2f}x; the numerical "
              f"search takes {numeric / call:.0f}x ik_all(dq)'s time (for one solution), "
              f"the Python kernel {one['kernel in Python'][1] / one['kernel solve'][1]:.0f}x "
              f"the compiled one's")
    print(load())


def load():
    return (f"load: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} "
            f"{os.getloadavg()[2]:.2f} (1, 5, 15 min)")

if __name__ == "__main__":
    main()
