#!/usr/bin/env python3
"""Forward-kinematics speed of dq_fk against matrix baselines and PyKDL.

Prints, from one run on the same machine state:

* batch FK of N LIRL15 configurations, ns per configuration: dq_fk's
  ``chain.fk(Q)`` against a numpy homogeneous-matrix batch;
* a single call, median microseconds, q in, position and quaternion out:
  dq_fk's ``chain.pose(q)`` against a pure-Python 3x4 matrix loop on floats,
  and PyKDL's ChainFkSolverPos_recursive.

Timings interleave the contenders round by round so that the machine's noise
falls on all of them alike; the figures that matter are the ratios. The
targets (issue "dq_fk core"): batch at least 1.5x faster than the numpy
matrix baseline, single call at most 1.25x the pure-Python baseline.

    .ws/venv/bin/python bench/fk_bench.py [--n 100000] [--rounds 15]
"""

import argparse
import math
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src"))

import dq_fk  # noqa: E402

CONFIG = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                      "config", "lirl15_dh.yaml")
BATCH_TARGET = 1.5     # dq_fk batch at least this much faster than numpy matrices
SINGLE_TARGET = 1.25   # dq_fk single call at most this multiple of pure Python


# -- baselines ---------------------------------------------------------------

class MatrixBatch:
    """Homogeneous matrices in numpy, structure of arrays over chunks.

    The constant parts of each DH matrix (cos and sin of alpha, a, d, the
    theta offset) are computed once; per chunk, each of the twelve entries of
    the running 3x4 transform is one array, updated by the matrix product
    written out entry by entry (the structural zero of the DH matrix skipped).
    """

    def __init__(self, chain, chunk=4096):
        self.rows = [(j.theta_offset, j.d, j.a, math.cos(j.alpha), math.sin(j.alpha))
                     for j in chain.joints]
        self.chunk = chunk

    def __call__(self, q):
        out = np.empty((len(q), 3, 4))
        for start in range(0, len(q), self.chunk):
            block = q[start:start + self.chunk]
            theta = block.T + np.array([r[0] for r in self.rows])[:, None]
            cos_t, sin_t = np.cos(theta), np.sin(theta)
            m = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]
            for i, (_, d, a, ca, sa) in enumerate(self.rows):
                ct, st = cos_t[i], sin_t[i]
                a00, a01, a02, a03 = ct, -st * ca, st * sa, a * ct
                a10, a11, a12, a13 = st, ct * ca, -ct * sa, a * st
                m = [[r0 * a00 + r1 * a10,
                      r0 * a01 + r1 * a11 + r2 * sa,
                      r0 * a02 + r1 * a12 + r2 * ca,
                      r0 * a03 + r1 * a13 + r2 * d + r3]
                     for r0, r1, r2, r3 in m]
            block_out = out[start:start + self.chunk]
            for r in range(3):
                for c in range(4):
                    block_out[:, r, c] = m[r][c]
        return out


class MatrixLoop:
    """A 3x4 homogeneous transform on Python floats, one link at a time."""

    def __init__(self, chain):
        self.rows = [(j.theta_offset, j.d, j.a, math.cos(j.alpha), math.sin(j.alpha))
                     for j in chain.joints]

    def __call__(self, q):
        cos, sin = math.cos, math.sin
        r00, r01, r02, px = 1.0, 0.0, 0.0, 0.0
        r10, r11, r12, py = 0.0, 1.0, 0.0, 0.0
        r20, r21, r22, pz = 0.0, 0.0, 1.0, 0.0
        for qi, (offset, d, a, ca, sa) in zip(q, self.rows):
            theta = qi + offset
            ct, st = cos(theta), sin(theta)
            b01, b02, b11, b12 = -st * ca, st * sa, ct * ca, -ct * sa
            act, ast = a * ct, a * st
            r00, r01, r02, px = (r00 * ct + r01 * st, r00 * b01 + r01 * b11 + r02 * sa,
                                 r00 * b02 + r01 * b12 + r02 * ca,
                                 r00 * act + r01 * ast + r02 * d + px)
            r10, r11, r12, py = (r10 * ct + r11 * st, r10 * b01 + r11 * b11 + r12 * sa,
                                 r10 * b02 + r11 * b12 + r12 * ca,
                                 r10 * act + r11 * ast + r12 * d + py)
            r20, r21, r22, pz = (r20 * ct + r21 * st, r20 * b01 + r21 * b11 + r22 * sa,
                                 r20 * b02 + r21 * b12 + r22 * ca,
                                 r20 * act + r21 * ast + r22 * d + pz)
        return (px, py, pz), _quaternion_of(r00, r01, r02, r10, r11, r12, r20, r21, r22)


def _quaternion_of(r00, r01, r02, r10, r11, r12, r20, r21, r22):
    """(w, x, y, z) of a rotation matrix, Shepperd's branch on the largest."""
    trace = r00 + r11 + r22
    if trace > 0.0:
        s = 2.0 * math.sqrt(1.0 + trace)
        return (0.25 * s, (r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s)
    if r00 > r11 and r00 > r22:
        s = 2.0 * math.sqrt(1.0 + r00 - r11 - r22)
        return ((r21 - r12) / s, 0.25 * s, (r01 + r10) / s, (r02 + r20) / s)
    if r11 > r22:
        s = 2.0 * math.sqrt(1.0 + r11 - r00 - r22)
        return ((r02 - r20) / s, (r01 + r10) / s, 0.25 * s, (r12 + r21) / s)
    s = 2.0 * math.sqrt(1.0 + r22 - r00 - r11)
    return ((r10 - r01) / s, (r02 + r20) / s, (r12 + r21) / s, 0.25 * s)


class KDL:
    """PyKDL's recursive FK solver on the same DH table."""

    def __init__(self, chain):
        import PyKDL
        kdl_chain = PyKDL.Chain()
        for j in chain.joints:
            kdl_chain.addSegment(PyKDL.Segment(
                PyKDL.Joint(PyKDL.Joint.RotZ),
                PyKDL.Frame.DH(j.a, j.alpha, j.d, j.theta_offset)))
        self.chain = kdl_chain  # the solver holds a C++ reference to it
        self.solver = PyKDL.ChainFkSolverPos_recursive(kdl_chain)
        self.joints = PyKDL.JntArray(chain.dof)
        self.frame = PyKDL.Frame()
        self.dof = chain.dof

    def __call__(self, q):
        joints = self.joints
        for i in range(self.dof):
            joints[i] = q[i]
        self.solver.JntToCart(joints, self.frame)
        x, y, z, w = self.frame.M.GetQuaternion()
        p = self.frame.p
        return (p[0], p[1], p[2]), (w, x, y, z)


# -- timing ------------------------------------------------------------------

def time_batch(contenders, q, rounds):
    """Best-of-rounds seconds per call for each (name, function), interleaved."""
    best = {name: math.inf for name, _ in contenders}
    for _ in range(rounds):
        for name, function in contenders:
            start = time.perf_counter()
            function(q)
            best[name] = min(best[name], time.perf_counter() - start)
    return best


def time_single(contenders, configurations, rounds, calls):
    """Median seconds per call for each (name, function), interleaved."""
    samples = {name: [] for name, _ in contenders}
    for r in range(rounds):
        qs = configurations[(r * calls) % len(configurations):][:calls]
        for name, function in contenders:
            start = time.perf_counter()
            for q in qs:
                function(q)
            samples[name].append((time.perf_counter() - start) / len(qs))
    return {name: statistics.median(values) for name, values in samples.items()}


def check_agreement(chain, q, matrix_batch, matrix_loop, kdl):
    positions = dq_fk.position(chain.fk(q[:200]))
    worst = np.abs(positions - matrix_batch(q[:200])[:, :, 3]).max()
    for k in range(20):
        p, r = chain.pose(q[k].tolist())
        for other in (matrix_loop, kdl):
            p2, r2 = other(q[k].tolist())
            sign = 1.0 if np.dot(r, r2) >= 0 else -1.0
            worst = max(worst, np.abs(np.subtract(p, p2)).max(),
                        np.abs(np.subtract(r, np.multiply(sign, r2))).max())
    return worst


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=100_000, help="batch size")
    parser.add_argument("--rounds", type=int, default=15, help="timing rounds")
    parser.add_argument("--calls", type=int, default=2000, help="single calls per round")
    args = parser.parse_args(argv)

    chain = dq_fk.DHChain.from_yaml(CONFIG)
    rng = np.random.default_rng(2024)
    q = rng.uniform(chain.lower_limits, chain.upper_limits, (args.n, chain.dof))
    matrix_batch, matrix_loop, kdl = MatrixBatch(chain), MatrixLoop(chain), KDL(chain)
    worst = check_agreement(chain, q, matrix_batch, matrix_loop, kdl)
    if worst > 1e-12:
        sys.exit(f"fk_bench: contenders disagree by {worst:.2e}; not timing")

    def kdl_batch(configurations):
        for row in configurations.tolist():
            kdl(row)

    batch = time_batch([("dq_fk", chain.fk), ("numpy matrices", matrix_batch)],
                       q, args.rounds)
    kdl_q = q[:args.n // 10]
    kdl_per_config = min(time_batch([("PyKDL", kdl_batch)], kdl_q, 3).values()) / len(kdl_q)
    lists = q[:5000].tolist()
    single = time_single([("dq_fk", chain.pose), ("pure Python 3x4", matrix_loop),
                          ("PyKDL", kdl)], lists, args.rounds, args.calls)

    ns = {name: t / args.n * 1e9 for name, t in batch.items()}
    ns["PyKDL (loop)"] = kdl_per_config * 1e9
    us = {name: t * 1e6 for name, t in single.items()}
    batch_speedup = ns["numpy matrices"] / ns["dq_fk"]
    single_ratio = us["dq_fk"] / us["pure Python 3x4"]

    print(f"LIRL15 forward kinematics, N = {args.n}, {args.rounds} rounds, "
          f"numpy {np.__version__}, Python {sys.version.split()[0]}")
    print(f"contenders agree within {worst:.1e} (positions m, quaternions)")
    print()
    print("batch, ns per configuration (best round)")
    for name, value in ns.items():
        print(f"  {name:<18} {value:9.1f}")
    print(f"  numpy matrices / dq_fk = {batch_speedup:.2f}x faster "
          f"(target >= {BATCH_TARGET}x): {'MET' if batch_speedup >= BATCH_TARGET else 'MISSED'}")
    print()
    print("single call, q in, position and quaternion out, median us")
    for name, value in us.items():
        print(f"  {name:<18} {value:9.2f}")
    print(f"  dq_fk / pure Python 3x4 = {single_ratio:.2f}x "
          f"(target <= {SINGLE_TARGET}x): {'MET' if single_ratio <= SINGLE_TARGET else 'MISSED'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
