#!/usr/bin/env python3
"""Jacobian and inverse-kinematics speed of dq_fk against baselines, one run.

Prints, from one run on the same machine state (LIRL15, 6 revolute joints):

* one call, median microseconds, q (a numpy array) in, a numpy array out:
  ``chain.jacobian(q)``, ``chain.jacobian(q, frame="tool")`` and
  ``chain.pose_jacobian(q)`` on the compiled (numba) and the numpy backend,
  and PyKDL's ChainJntToJacSolver (q in, the 6 x 6 array out; and its
  ``JntToJac`` call alone);
* a batch of N configurations, ns per configuration (best round): the same
  on both backends against a numpy structure-of-arrays matrix Jacobian
  written as well as we can (bench/jacobian_baselines.py), at N and at one
  chunk (8192, one thread: the compiled batch runs on all cores from 16384);
* inverse kinematics, solves per second: a batch of reachable targets in one
  call, one target at a time from the middle of the limits (cold), and one
  target at a time a small step from the last solution (what the teleop and
  a program's knots do), on both backends.

Contenders run interleaved, round by round; the ratios are printed against
the targets of the issue "Program the robot in task space" (the same as
forward kinematics'): one compiled call at most 0.5x PyKDL's, the compiled
batch at least 2x faster than the numpy matrix baseline.

    .ws/venv/bin/python bench/jacobian_bench.py [--n 100000] [--rounds 15] [--quick]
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
from jacobian_baselines import KdlJacobian, MatrixJacobianBatch  # noqa: E402

ONE_CHUNK = 8192
TARGETS = [
    # (what, ours, baseline, kind, bound): "at most" ours/baseline, "faster" baseline/ours
    ("compiled jacobian(q), one call", "numba jacobian(q)", "PyKDL", "at most", 0.5),
    ("compiled pose_jacobian(q), one call", "numba pose_jacobian(q)", "PyKDL", "at most",
     0.5),
    ("compiled jacobian(Q), batch", "numba jacobian(Q)", "numpy matrices", "faster", 2.0),
    ("compiled pose_jacobian(Q), batch", "numba pose_jacobian(Q)", "numpy matrices",
     "faster", 2.0),
]


def agreement(chain, q):
    """Worst difference between dq_fk's Jacobian (both backends), the matrix
    baseline and PyKDL on the configurations ``q``."""
    reference = MatrixJacobianBatch(chain)(q)
    worst = max(np.abs(chain.jacobian(q, backend=b) - reference).max()
                for b in ("numba", "numpy"))
    kdl = KdlJacobian(chain)
    if kdl is not None:
        worst = max([worst] + [np.abs(kdl(row) - reference[k]).max()
                               for k, row in enumerate(q[:50])])
    return float(worst)


def single_calls(chain, q, rounds, calls):
    arrays = [row.copy() for row in q[:5000]]
    contenders = []
    for backend in ("numba", "numpy"):
        contenders += [
            (f"{backend} jacobian(q)", (lambda b: lambda v: chain.jacobian(v, backend=b))(
                backend), arrays),
            (f"{backend} jacobian(q, frame=tool)",
             (lambda b: lambda v: chain.jacobian(v, "tool", b))(backend), arrays),
            (f"{backend} pose_jacobian(q)",
             (lambda b: lambda v: chain.pose_jacobian(v, backend=b))(backend), arrays)]
    kdl = KdlJacobian(chain)
    if kdl is not None:
        contenders.append(("PyKDL", kdl, arrays))
        contenders.append(("PyKDL JntToJac alone", lambda _: kdl.solve_only(), arrays))
    return {name: t * 1e6 for name, t in median_single(contenders, rounds, calls).items()}


def batches(chain, q, rounds):
    contenders = [(f"{backend} {name}(Q)", (lambda f, b: lambda v: f(v, backend=b))(
                      getattr(chain, name), backend))
                  for backend in ("numba", "numpy") for name in ("jacobian", "pose_jacobian")]
    contenders.append(("numpy matrices", MatrixJacobianBatch(chain)))
    per_config = {}
    for size, label in ((len(q), ""), (ONE_CHUNK, f" N={ONE_CHUNK}")):
        best = best_per_call(contenders, q[:size], rounds)
        per_config.update({name + label: t / size * 1e9 for name, t in best.items()})
    return per_config


def ik_rates(chain, rng, quick):
    """Solves per second: batch, one at a time cold, one at a time warm."""
    lower, upper = chain.lower_limits, chain.upper_limits
    count = 200 if quick else 1000
    q_true = rng.uniform(lower, upper, (count, chain.dof))
    targets = chain.fk(q_true)
    rates = {}
    for backend in ("numba", "numpy"):
        chain.ik(targets[:2], backend=backend)       # kernels made outside the timing
        start = time.perf_counter()
        result = chain.ik(targets, backend=backend, seed=1)
        rates[f"{backend} batch of {count}"] = (count / (time.perf_counter() - start),
                                                 float(np.mean(result.success)))
        cold = targets[:count // 10]
        start = time.perf_counter()
        solved = sum(chain.ik(t, backend=backend).success for t in cold)
        rates[f"{backend} one at a time, cold"] = (len(cold) / (time.perf_counter() - start),
                                                    solved / len(cold))
        near = q_true[:count // 2] + rng.normal(scale=0.01, size=(count // 2, chain.dof))
        near = np.clip(near, lower, upper)
        start = time.perf_counter()
        solved = sum(chain.ik(t, q0=q0, seeds=1, backend=backend).success
                     for t, q0 in zip(targets[:count // 2], near))
        rates[f"{backend} one at a time, 0.01 rad away"] = (
            (count // 2) / (time.perf_counter() - start), solved / (count // 2))
    return rates


def report(args):
    chain = dq_fk.DHChain.from_yaml(CONFIG)
    rng = np.random.default_rng(2026)
    q = rng.uniform(chain.lower_limits, chain.upper_limits, (args.n, chain.dof))
    for backend in ("numba", "numpy"):   # compile and render outside the timing
        chain.jacobian(q[:2], backend=backend), chain.pose_jacobian(q[0], backend=backend)
        chain.jacobian(q[0], "tool", backend)
    print(f"LIRL15 Jacobians: N = {args.n}, {args.rounds} rounds; machine: {machine()}")
    print(f"contenders agree within {agreement(chain, q[:1000]):.1e} (m/s, rad/s per unit)\n")
    single = single_calls(chain, q, args.rounds, 200 if args.quick else 2000)
    print("one call, q in, the matrix out: median us")
    for name, value in single.items():
        print(f"  {name:<34} {value:8.2f}")
    batch = batches(chain, q, args.rounds)
    print("\nbatch, ns per configuration (best round)")
    for name, value in batch.items():
        print(f"  {name:<34} {value:8.1f}")
    print("\ninverse kinematics (1e-9 m, 1e-9 rad): solves per second, converged")
    for name, (rate, success) in ik_rates(chain, rng, args.quick).items():
        print(f"  {name:<34} {rate:10.0f}   {100 * success:5.1f} %")
    print("\ntargets")
    figures = dict(single, **batch)
    for what, ours, baseline, kind, bound in TARGETS:
        if baseline not in figures:
            print(f"  {what}: not measured ({baseline} missing)")
            continue
        ratio = (figures[ours] / figures[baseline] if kind == "at most"
                 else figures[baseline] / figures[ours])
        met = ratio <= bound if kind == "at most" else ratio >= bound
        text = (f"{ratio:.2f}x {baseline} (at most {bound}x)" if kind == "at most"
                else f"{ratio:.2f}x faster than {baseline} (at least {bound}x)")
        print(f"  {what:<36} {text}: {'MET' if met else 'MISSED'}")
    if "PyKDL JntToJac alone" in figures:
        # PyKDL's Jacobian stays in its own object; reading its 36 entries
        # into Python costs most of "PyKDL". Against the bare call:
        print(f"  (compiled jacobian(q), array out, against PyKDL's JntToJac alone, "
              f"its Jacobian not read: "
              f"{figures['numba jacobian(q)'] / figures['PyKDL JntToJac alone']:.2f}x)")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100_000, help="batch size")
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--quick", action="store_true", help="fewer calls and targets")
    args = parser.parse_args(argv)
    if args.quick:
        args.n, args.rounds = min(args.n, 20_000), min(args.rounds, 5)
    report(args)


if __name__ == "__main__":
    main()
