#!/usr/bin/env python3
"""Closed-form inverse kinematics speed (issue 19), against baselines, one run.

For LIRL15 (spherical wrist) and UR5 (UR wrist), on reachable targets (the
FK of seeded random joint values within the limits), every solution of
each target:

* one call, median microseconds: ``chain.ik_all(dq)`` (the whole API:
  input checks, the compiled kernel, the FK check, the turns, the result
  object), the compiled kernel's ``solve`` alone, the same kernel run by
  Python (the numpy backend's fallback), and the numerical search that
  ``chain.ik`` did before (``seeds=200``, from the middle of the limits:
  one solution, not all);
* a batch, ns per target (best round): ``chain.ik_all(D)``, the same
  without the turns (``respect_limits=False``: the up to 8 solutions in
  ``(-pi, pi]``), the compiled kernel's ``solve_batch`` alone (one thread),
  and the numerical batch ``chain.ik(D, seeds=200)``.

Ratios are printed against the issue's targets: one call at most 3 us, a
batch at most 300 ns a target; and against the numerical search.

    .ws/venv/bin/python bench/ik_bench.py [--n 4000] [--rounds 7] [--quick]
"""

import argparse
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "src"))

import dq_fk  # noqa: E402
from bench_support import machine  # noqa: E402
from fk_bench import CONFIG, best_per_call, median_single  # noqa: E402

from dq_fk.kinematics.kernels import closed_form_kernel  # noqa: E402
from dq_fk.kinematics.kernels.closed_form_numba import compiled  # noqa: E402

SINGLE_TARGET_US = 3.0
BATCH_TARGET_NS = 300.0


def kernel_call(kernel, geometry):
    """``f(dq)``: the kernel's ``solve`` on one target, outputs made once."""
    outputs = (np.zeros((8, 6)), np.zeros(8, dtype=np.int64), np.zeros((8, 2)))
    prefer = np.zeros(6)
    return lambda dq: kernel.solve(geometry, prefer, dq, *outputs)


def kernel_batch(kernel, geometry, count):
    outputs = (np.zeros((count, 8, 6)), np.zeros((count, 8), dtype=np.int64),
               np.zeros((count, 8, 2)), np.zeros(count, dtype=np.int64))
    prefer = np.zeros((count, 6))
    return lambda goal: kernel.solve_batch(geometry, prefer, goal, *outputs)


def bench_robot(name, n, rounds, calls, numeric_count):
    chain = dq_fk.DHChain.from_yaml(os.path.join(os.path.dirname(CONFIG), f"{name}_dh.yaml"))
    closed = chain.closed_form
    rng = np.random.default_rng(19)
    q = rng.uniform(chain.lower_limits, chain.upper_limits, (n, 6))
    goal = chain.fk(q)
    chain.ik_all(goal[:2])                          # compiled outside the timing
    single = [("ik_all(dq)", lambda dq: chain.ik_all(dq), goal),
              ("kernel solve", kernel_call(compiled(), closed.geometry), goal),
              ("kernel in Python", kernel_call(closed_form_kernel, closed.geometry),
               goal[:calls]),
              ("numerical ik, seeds=200", lambda dq: chain.ik(dq, seeds=200),
               goal[:numeric_count])]
    one = median_single(single[:3], rounds, calls)
    one.update(median_single(single[3:], 3, min(calls, numeric_count)))
    batch = {"ik_all(D)": lambda d: chain.ik_all(d),
             "ik_all(D), no turns": lambda d: chain.ik_all(d, respect_limits=False),
             "kernel solve_batch": kernel_batch(compiled(), closed.geometry, n)}
    many = {k: v / n for k, v in best_per_call(list(batch.items()), goal, rounds).items()}
    numeric = goal[:numeric_count]
    start = time.perf_counter()
    chain.ik(numeric, seeds=200)
    many["numerical ik(D), seeds=200"] = (time.perf_counter() - start) / numeric_count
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
    print(f"load: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} "
          f"{os.getloadavg()[2]:.2f} (1, 5, 15 min)")
    for name in ("lirl15", "ur5"):
        chain, kind, one, many, per_target, worst = bench_robot(
            name, n, args.rounds, calls, numeric_count)
        print(f"\n{name} ({kind} wrist): {per_target:.2f} solutions a target within the "
              f"limits (turns included), worst FK error {worst:.2g} (m, rad)")
        print("  one call, median us:")
        for what, seconds in one.items():
            print(f"    {what:<28} {seconds * 1e6:12.3f}")
        print("  batch, ns a target:")
        for what, seconds in many.items():
            print(f"    {what:<28} {seconds * 1e9:12.1f}")
        numeric = one["numerical ik, seeds=200"]
        print(f"  ratios: ik_all(dq) {one['ik_all(dq)'] * 1e6 / SINGLE_TARGET_US:.2f}x the "
              f"3 us target, kernel {one['kernel solve'] * 1e6 / SINGLE_TARGET_US:.2f}x; "
              f"batch ik_all {many['ik_all(D)'] * 1e9 / BATCH_TARGET_NS:.2f}x the 300 ns "
              f"target, kernel {many['kernel solve_batch'] * 1e9 / BATCH_TARGET_NS:.2f}x; "
              f"the numerical search takes {numeric / one['ik_all(dq)']:.0f}x ik_all(dq)'s "
              f"time (for one solution), the Python kernel "
              f"{one['kernel in Python'] / one['kernel solve']:.0f}x the compiled one's")


if __name__ == "__main__":
    main()
