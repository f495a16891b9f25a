#!/usr/bin/env python3
"""The numerical inverse kinematics solver's speed (issue 19), compiled against numpy, one run.

For LIRL15 and UR5 (their numerical path: ``seeds=`` given, so not the
closed form) and the Panda (7 joints, no closed form), on reachable targets
(the FK of seeded random joint values within the limits), each from a
random start within the limits:

* success: the share converged to 1e-9 m and 1e-9 rad over ``--n``
  targets, every other one counted by its status;
* one call, median microseconds, from a random start and from a nearby
  solution (the teleop's case: the answer moved by up to 0.02 rad a joint);
* a batch, solves per second (one call for all targets);
* an unreachable target (3.5 m away), milliseconds until it is reported.

The numpy backend of the same solver is the baseline, measured in the same
run on fewer targets; PyKDL's ``ChainIkSolverPos_LMA`` is a peer where
PyKDL imports and its chain of the table agrees with dq_fk's FK (standard
DH tables; no joint limits in LMA: its success is judged by dq_fk's FK to
the same tolerances). The Robotics Toolbox's ``ik_LM`` (C++) is the other
peer, where bench/setup_peers.sh has made .ws/peers (bench/ik_peers.py
runs it there): on all the same targets from the same random starts, 200
searches (``slimit``) at ``ilimit`` 100 (dq_fk's iterations per seed) and
30 (its default), ``tol`` 5e-19 on its ``0.5 |e|^2``, the joint limits on;
each answer judged by dq_fk's FK. Ratios are printed against the issue's
targets: random start at most 100 us and at most 0.5 x ``ik_LM``'s best
median, nearby at most 10 us, a batch at least 20,000 solves/s,
unreachable within 20 ms. Single calls are timed by thread CPU time (the
machine is shared), the batch by wall time (it runs on every core) and
per CPU second.

    .ws/venv/bin/python bench/ik_solver_bench.py [--n 10000] [--calls 300] [--quick]
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "src"))

import dq_fk  # noqa: E402
from collision_bench import cpu_model  # noqa: E402

ROOT = os.path.dirname(HERE)
ROBOTS = [("LIRL15", dq_fk.DHChain, "config/lirl15_dh.yaml"),
          ("UR5", dq_fk.DHChain, "config/ur5_dh.yaml"),
          ("Panda", dq_fk.ModifiedDHChain, "test/config/panda_mdh.yaml")]
RANDOM_US, NEARBY_US, BATCH_PER_S, UNREACHABLE_MS = 100.0, 10.0, 20000.0, 20.0
TOLERANCE = 1e-9
RTB_RATIO = 0.5        # dq_fk's median at most this times ik_LM's, random start
PEERS_PYTHON = os.path.join(ROOT, ".ws", "peers", "bin", "python")
# ik_LM's budget as dq_fk's (seeds=200 of at most 100 iterations each); its
# tol bounds E = 0.5 |e|^2 (e: position error and rotation angle-axis), so
# E < 5e-19 puts both below 1e-9, the tolerance dq_fk is judged at.
RTB_SETTINGS = {"slimit": 200, "tol": 5e-19}
RTB_ILIMITS = (100, 30)   # dq_fk's iterations per seed, and ik_LM's default


def median_us(solve, targets, starts):
    """Median microseconds of one call: ``(thread CPU, wall)``."""
    cpu, wall = [], []
    for target, start in zip(targets, starts):
        begin, begin_cpu = time.perf_counter_ns(), time.thread_time_ns()
        solve(target, start)
        cpu.append(time.thread_time_ns() - begin_cpu)
        wall.append(time.perf_counter_ns() - begin)
    return 1e-3 * statistics.median(cpu), 1e-3 * statistics.median(wall)


def kdl_solver(chain):
    """``solve(target dq, start) -> q`` by PyKDL's LMA, or None (why printed)."""
    try:
        import PyKDL
    except ImportError:
        print("  PyKDL: not importable, no peer")
        return None
    if chain.convention != "standard":
        print("  PyKDL: peer only for standard DH tables (Frame.DH)")
        return None
    kdl = PyKDL.Chain()
    for joint in chain.joints:
        kdl.addSegment(PyKDL.Segment(PyKDL.Joint(PyKDL.Joint.RotZ),
                                     PyKDL.Frame.DH(joint.a, joint.alpha, joint.d,
                                                    joint.theta_offset)))
    fk = PyKDL.ChainFkSolverPos_recursive(kdl)
    # (rotation weighted as position, L = 1, not LMA's default 0.01; eps on
    # its own squared error, past rounding, where it reports its steps too
    # small, -100 or -101: so dq_fk's FK judges its answer, not its return
    # code. Its answers here came out within 1e-14 m but 1e-8 to 1e-6 rad:
    # not yet understood, so its success rate is not a verdict on LMA.)
    lma = PyKDL.ChainIkSolverPos_LMA(kdl, np.ones((6, 1)), 1e-18, 500, 1e-15)
    dof = chain.dof

    def array(q):
        out = PyKDL.JntArray(dof)
        for i, v in enumerate(q):
            out[i] = float(v)
        return out
    q = np.linspace(-1.0, 1.0, dof)
    frame = PyKDL.Frame()
    fk.JntToCart(array(q), frame)
    position = np.array([frame.p[i] for i in range(3)])
    if np.abs(position - chain.pose(q)[0]).max() > 1e-9:
        print("  PyKDL: its chain of the table disagrees with dq_fk's FK, no peer")
        return None

    def solve(target, start):
        (x, y, z), (w, qx, qy, qz) = chain_pose(target)
        goal = PyKDL.Frame(PyKDL.Rotation.Quaternion(qx, qy, qz, w), PyKDL.Vector(x, y, z))
        out = PyKDL.JntArray(dof)
        lma.CartToJnt(array(start), goal, out)
        return np.array([out[i] for i in range(dof)])
    # LMA keeps only a C++ reference to the chain: without this the chain is
    # freed on return and LMA reads and writes freed memory (the heap
    # corrupted, a crash some runs later).
    solve.chain = kdl
    return solve


def rtb_peer(chain, targets, starts, settings):
    """The Robotics Toolbox's ``ik_LM`` (bench/ik_peers.py in .ws/peers) on
    ``targets`` from ``starts``: ``(version, q, its own success flags, thread
    CPU us per call, wall us per call)``, or None (why printed). Its ETS is
    built from the chain's table; its FK must agree with dq_fk's first."""
    from dq_fk.algebra.dual_quaternion import matrix_from_dq
    if not os.path.exists(PEERS_PYTHON):
        print("  Robotics Toolbox: not measured, run bench/setup_peers.sh first")
        return None
    if any(joint.type != "revolute" for joint in chain.joints):
        print("  Robotics Toolbox: peer only for revolute chains")
        return None
    check_q = np.random.default_rng(7).uniform(chain.lower_limits, chain.upper_limits,
                                               (20, chain.dof))
    rows = [[j.theta_offset, j.d, j.a, j.alpha, j.lower, j.upper] for j in chain.joints]
    with tempfile.TemporaryDirectory(prefix="ik_peers_") as folder:
        job, out = os.path.join(folder, "job.npz"), os.path.join(folder, "result.npz")
        np.savez(job, rows=np.array(rows), modified=int(chain.convention == "modified"),
                 base=matrix_from_dq(chain.base), tool=matrix_from_dq(chain.tool),
                 targets=matrix_from_dq(targets), starts=starts, check_q=check_q,
                 **settings)
        ran = subprocess.run([PEERS_PYTHON, os.path.join(HERE, "ik_peers.py"), job, out],
                             capture_output=True, text=True)
        if ran.returncode:
            print(f"  Robotics Toolbox: ik_peers.py failed: {ran.stderr.strip()[-300:]}")
            return None
        result = dict(np.load(out))
    disagree = np.abs(result["fk"] - matrix_from_dq(chain.fk(check_q))).max()
    if disagree > 1e-12:
        print(f"  Robotics Toolbox: its ETS of the table disagrees with dq_fk's FK "
              f"by {disagree:.2e}, no peer")
        return None
    return (str(result["version"]), result["q"], result["success"],
            result["cpu_ns"] / 1e3, result["wall_ns"] / 1e3)


def rtb_compare(chain, targets, starts, calls, solve, ours_us):
    """``ik_LM`` on all ``targets`` from ``starts``, at each ``ilimit``
    tried, judged by dq_fk's FK; dq_fk's median (``ours_us``, and again
    after the peer: the worse of the two) against its best median on the
    same ``calls`` targets and starts, thread CPU time."""
    ours_after = median_us(solve, targets[:calls], starts[:calls])[0]
    best = None
    for ilimit in RTB_ILIMITS:
        settings = dict(RTB_SETTINGS, ilimit=ilimit)
        peer = rtb_peer(chain, targets, starts, settings)
        if peer is None:
            return
        version, q, flag, cpu_us, wall_us = peer
        position, rotation = errors(chain, q, targets)
        inside = np.all((q >= chain.lower_limits) & (q <= chain.upper_limits), axis=1)
        ok = (position <= TOLERANCE) & (rotation <= TOLERANCE) & inside
        median = statistics.median(cpu_us[:calls])
        best = median if best is None else min(best, median)
        print(f"  {version} ik_LM {settings}: {100 * ok.mean():.2f} % of {len(q)} within "
              f"{TOLERANCE:g} m and rad and the limits by dq_fk's FK (its own flag "
              f"{100 * flag.mean():.2f} %); median {median:.1f} us "
              f"({statistics.median(wall_us[:calls]):.1f} wall) on the first {calls}, "
              f"{statistics.median(cpu_us):.1f} us on all")
    ours = max(ours_us, ours_after)
    print(f"  random start, dq_fk / ik_LM (its best): {ours:.1f} / {best:.1f} us = "
          f"{ours / best:.3f}, target <= {RTB_RATIO:g}: "
          f"{'met' if ours / best <= RTB_RATIO else 'NOT met'} (dq_fk {ours_us:.1f} before, "
          f"{ours_after:.1f} after)")


def chain_pose(dq):
    """Position and quaternion (w, x, y, z) of a unit dual quaternion."""
    position = dq_fk.algebra.dual_quaternion.position(dq)
    return tuple(position), tuple(dq[:4])


def errors(chain, q, targets):
    """dq_fk's position and rotation errors of ``q`` at ``targets``."""
    from dq_fk.kinematics.inverse_kinematics import pose_errors
    from dq_fk.algebra.dual_quaternion import dq_multiply, dq_quaternion_conjugate
    _, position, rotation = pose_errors(dq_multiply(dq_quaternion_conjugate(chain.fk(q)),
                                                    targets))
    return position, rotation


def bench_robot(name, make, path, n, calls, baseline_calls):
    chain = make.from_yaml(os.path.join(ROOT, path))
    rng = np.random.default_rng(19)
    lower, upper = chain.lower_limits, chain.upper_limits
    q_true = rng.uniform(lower, upper, (n, chain.dof))
    starts = rng.uniform(lower, upper, (n, chain.dof))
    targets = chain.fk(q_true)
    near = np.clip(q_true + rng.uniform(-0.02, 0.02, q_true.shape), lower, upper)
    seeds = {"seeds": 200}   # (the numerical path, not a closed form)
    chain.ik(targets[:2], q0=starts[:2], backend="numba", **seeds)   # compiled, outside
    chain.ik(targets[0], q0=starts[0], backend="numba", **seeds)     # the timing
    print(f"{name} ({chain.dof} joints):")

    begin, begin_cpu = time.perf_counter(), time.process_time()
    result = chain.ik(targets, q0=starts, backend="numba", **seeds)
    batch, batch_cpu = (n / (time.perf_counter() - begin),
                        n / (time.process_time() - begin_cpu))
    statuses = dict(zip(*np.unique(result.status, return_counts=True)))
    converged = float(np.mean(result.status == "converged"))
    print(f"  success: {100 * converged:.3f} % of {n} converged to {TOLERANCE:g} m and "
          f"rad ({', '.join(f'{k} {v}' for k, v in statuses.items())}); "
          f"worst converged {result.position_error[result.success].max():.2e} m, "
          f"{result.rotation_error[result.success].max():.2e} rad; seeds mean "
          f"{result.seeds.mean():.2f}, most {result.seeds.max()}")
    few = slice(0, baseline_calls)
    begin = time.perf_counter()
    chain.ik(targets[few], q0=starts[few], backend="numpy", **seeds)
    batch_numpy = baseline_calls / (time.perf_counter() - begin)

    def single(backend, first):
        return lambda target, start: chain.ik(target, q0=start, backend=backend, **first)
    random = single("numba", seeds)
    rows = {
        "random start, median us": (
            median_us(random, targets[:calls], starts[:calls]),
            median_us(single("numpy", seeds), targets[few], starts[few]), RANDOM_US, "<="),
        "nearby start, median us": (
            median_us(single("numba", seeds), targets[:calls], near[:calls]),
            median_us(single("numpy", seeds), targets[few], near[few]), NEARBY_US, "<="),
        "batch, solves/s": ((batch, batch_cpu), (batch_numpy, batch_numpy), BATCH_PER_S,
                            ">=")}
    far = np.array([3.5, 0.0, 0.0]), np.array([1.0, 0.0, 0.0, 0.0])
    times = {}
    for backend in ("numba", "numpy"):
        begin, begin_cpu = time.perf_counter(), time.process_time()
        answer = chain.ik(far, backend=backend, **seeds)
        times[backend] = (1e3 * (time.process_time() - begin_cpu),
                          1e3 * (time.perf_counter() - begin), answer.status)
    rows["unreachable, ms"] = (times["numba"][:2], times["numpy"][:2], UNREACHABLE_MS, "<=")
    for label, (compiled, numpy_time, target, sense) in rows.items():
        # (single calls by thread CPU time, the batch by wall time: it runs
        # on every core; the other figure in brackets)
        judged, other = compiled
        met = judged <= target if sense == "<=" else judged >= target
        print(f"  {label:26s} compiled {judged:10.1f} ({other:10.1f})   numpy "
              f"{numpy_time[0]:10.1f}   compiled/numpy {judged / numpy_time[0]:8.3g}   "
              f"target {sense} {target:g}: {'met' if met else 'NOT met'}")
    print(f"  (single calls: thread CPU (wall); batch: wall (per CPU second, all cores, "
          f"{os.cpu_count()}); "
          f"unreachable: process CPU (wall), compiled says {times['numba'][2]}, numpy "
          f"{times['numpy'][2]})")
    rtb_compare(chain, targets, starts, calls, random, rows["random start, median us"][0][0])
    kdl = kdl_solver(chain)
    if kdl is not None:
        solved = np.array([kdl(t, s) for t, s in zip(targets[:calls], starts[:calls])])
        position, rotation = errors(chain, solved, targets[:calls])
        ok = (position <= TOLERANCE) & (rotation <= TOLERANCE)
        inside = np.all((solved >= lower) & (solved <= upper), axis=1)
        print(f"  PyKDL LMA: median {median_us(kdl, targets[:calls], starts[:calls])[0]:.1f} "
              f"us from a random start, {100 * ok.mean():.1f} % of {calls} within "
              f"{TOLERANCE:g} ({100 * (ok & inside).mean():.1f} % also within the limits, "
              f"which LMA does not know)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=10000, help="targets per robot")
    parser.add_argument("--calls", type=int, default=300, help="single calls timed")
    parser.add_argument("--quick", action="store_true", help="1,000 targets, 100 calls")
    args = parser.parse_args()
    n, calls = (1000, 100) if args.quick else (args.n, args.calls)
    load = os.getloadavg()
    print(f"numerical IK: {cpu_model()}, {os.cpu_count()} cores, load {load[0]:.2f} "
          f"{load[1]:.2f} {load[2]:.2f}; numpy {np.__version__}, dq_fk from "
          f"{os.path.dirname(dq_fk.__file__)}\n")
    for name, make, path in ROBOTS:
        bench_robot(name, make, path, n, calls, min(calls, 30))
    load = os.getloadavg()
    print(f"\nload at the end {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")


if __name__ == "__main__":
    main()
