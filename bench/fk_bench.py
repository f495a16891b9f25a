#!/usr/bin/env python3
"""Forward-kinematics speed of dq_fk against baselines and peers, one run.

Prints, from one run on the same machine state (LIRL15, 6 revolute joints):

* one call, median microseconds, q in, position and quaternion out: dq_fk's
  ``chain.fk(q)`` and ``chain.pose(q)`` on the compiled (numba) and the
  numpy backend, a pure-Python 3x4 matrix loop, PyKDL's
  ChainFkSolverPos_recursive, and, when bench/setup_peers.sh has made
  .ws/peers, pinocchio, DQ Robotics and Robotics Toolbox;
* a batch of N configurations, ns per configuration (best round):
  ``chain.fk(Q)``, ``chain.pose(Q)``, ``chain.fk_all(Q)`` on both backends
  against a numpy structure-of-arrays matrix batch written as well as we can
  (bench/fk_baselines.py) and its all-frames variant, loops of the peers,
  ``dq_fk.position`` and ``dq_fk.orientation`` of a batch;
* the first call of a new chain in a new process, with a cold and a warm
  kernel cache;
* how the cost grows with the number of joints (6, 7, 12, 30) and with N
  (1, 10, 1e3, 1e6).

Contenders run interleaved, round by round, so the machine's noise falls on
all alike; the figures that matter are the ratios, printed against the
targets of the issues "dq_fk core" and "Fastest forward kinematics".

    .ws/venv/bin/python bench/fk_bench.py [--n 100000] [--rounds 15] [--quick]
"""

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "src"))

import dq_fk  # noqa: E402
from bench_support import machine  # noqa: E402
from fk_baselines import KdlChain, MatrixBatch, MatrixLoop  # noqa: E402

CONFIG = os.path.join(ROOT, "config", "lirl15_dh.yaml")
PEERS_PYTHON = os.path.join(ROOT, ".ws", "peers", "bin", "python")
TARGETS = [
    # (what, ours, baseline, kind, bound): kind "at most" ratio ours/baseline,
    # "faster" ratio baseline/ours
    ("compiled fk(q), one call", "numba fk(q)", "PyKDL", "at most", 0.25),
    ("compiled pose(q), one call", "numba pose(q)", "PyKDL", "at most", 0.25),
    ("compiled fk(Q), batch", "numba fk(Q)", "numpy matrices", "faster", 3.0),
    ("compiled pose(Q), batch", "numba pose(Q)", "numpy matrices", "faster", 3.0),
    ("compiled fk_all(Q), batch", "numba fk_all(Q)", "numpy matrices, all frames",
     "faster", 2.0),
    ("numpy pose(Q), batch", "numpy pose(Q)", "numpy matrices", "faster", 1.5),
    ("numpy fk(q), one call", "numpy fk(q)", "pure Python 3x4", "at most", 1.25),
]


def best_per_call(contenders, argument, rounds):
    """Best-of-rounds seconds of one call for each (name, function), interleaved."""
    best = {name: math.inf for name, _ in contenders}
    for _ in range(rounds):
        for name, function in contenders:
            start = time.perf_counter()
            function(argument)
            best[name] = min(best[name], time.perf_counter() - start)
    return best


def median_single(contenders, rounds, calls):
    """Median seconds per call; each contender is (name, function, inputs)."""
    samples = {name: [] for name, _, _ in contenders}
    for r in range(rounds):
        for name, function, inputs in contenders:
            block = inputs[(r * calls) % len(inputs):][:calls]
            start = time.perf_counter()
            for q in block:
                function(q)
            samples[name].append((time.perf_counter() - start) / len(block))
    return {name: statistics.median(values) for name, values in samples.items()}


def agreement(chain, q):
    """Worst difference (m, quaternion) between every contender and the others."""
    reference = MatrixBatch(chain)(q[:200])
    worst = 0.0
    for backend in ("numba", "numpy"):
        positions, _ = chain.pose(q[:200], backend=backend)
        worst = max(worst, np.abs(positions - reference[:, :, 3]).max())
        frames = chain.fk_all(q[:50], backend=backend)
        all_frames = MatrixBatch(chain, all_frames=True)(q[:50])
        worst = max(worst, np.abs(dq_fk.position(frames) - all_frames[..., 3]).max())
    loop, kdl = MatrixLoop(chain), KdlChain(chain)
    for k in range(20):
        p, r = chain.pose(q[k])
        others = [loop(q[k].tolist())]
        if kdl is not None:
            p2, (x, y, z, w) = kdl(q[k].tolist())
            others.append((p2, (w, x, y, z)))
        for p2, r2 in others:
            sign = 1.0 if np.dot(r, r2) >= 0 else -1.0
            worst = max(worst, np.abs(np.subtract(p, p2)).max(),
                        np.abs(np.subtract(r, np.multiply(sign, r2))).max())
    return worst


def single_calls(chain, q, rounds, calls):
    arrays = [row.copy() for row in q[:5000]]
    lists = q[:5000].tolist()
    loop, kdl = MatrixLoop(chain), KdlChain(chain)
    contenders = [
        ("numba fk(q)", lambda v: chain.fk(v, backend="numba"), arrays),
        ("numba pose(q)", lambda v: chain.pose(v, backend="numba"), arrays),
        ("numba fk(q), q a list", lambda v: chain.fk(v, backend="numba"), lists),
        ("numpy fk(q)", lambda v: chain.fk(v, backend="numpy"), lists),
        ("numpy pose(q)", lambda v: chain.pose(v, backend="numpy"), lists),
        ("pure Python 3x4", loop, lists),
    ]
    if kdl is not None:
        contenders.append(("PyKDL", kdl, lists))
        contenders.append(("PyKDL JntToCart alone", lambda _: kdl.solve_only(), lists))
    return {name: t * 1e6 for name, t in median_single(contenders, rounds, calls).items()}


def batches(chain, q, rounds):
    matrices, all_frames = MatrixBatch(chain), MatrixBatch(chain, all_frames=True)
    contenders = [(f"{backend} {name}(Q)", (lambda f, b: lambda v: f(v, backend=b))(
                      getattr(chain, name), backend))
                  for backend in ("numba", "numpy") for name in ("fk", "pose", "fk_all")]
    contenders += [("numpy matrices", matrices),
                   ("numpy matrices, all frames", all_frames)]
    best = best_per_call(contenders, q, rounds)
    per_config = {name: t / len(q) * 1e9 for name, t in best.items()}
    dq = chain.fk(q)
    readout = {}
    for backend in ("numba", "numpy"):
        os.environ["DQ_FK_BACKEND"] = backend
        readout[f"{backend} position(D)"] = _readout(dq_fk.position, dq, rounds, backend)
        readout[f"{backend} orientation(D)"] = _readout(dq_fk.orientation, dq, rounds, backend)
    del os.environ["DQ_FK_BACKEND"]
    kdl = KdlChain(chain)
    if kdl is not None:
        rows = q[:len(q) // 10].tolist()
        start = time.perf_counter()
        for row in rows:
            kdl(row)
        per_config["PyKDL (Python loop)"] = (time.perf_counter() - start) / len(rows) * 1e9
    return per_config, readout


def _readout(function, dq, rounds, backend):
    from dq_fk.algebra import backend as backends
    backends.cached_default.cache_clear()
    seconds = min(best_per_call([("f", function)], dq, rounds).values())
    backends.cached_default.cache_clear()
    return seconds / len(dq) * 1e9


def peers(chain, q, rounds, calls):
    """The peers' figures from .ws/peers, or the reason there are none."""
    if not os.path.exists(PEERS_PYTHON):
        return None, "not measured: run bench/setup_peers.sh first (makes .ws/peers)"
    rows = [[j.theta_offset, j.d, j.a, j.alpha] for j in chain.joints]
    job = json.dumps({"rows": rows, "q": q[:5000].tolist(), "rounds": rounds,
                      "calls": calls})
    result = subprocess.run([PEERS_PYTHON, os.path.join(HERE, "fk_peers.py")],
                            input=job, capture_output=True, text=True, timeout=900)
    if result.returncode != 0:
        return None, f"fk_peers.py failed: {result.stderr.strip()[-300:]}"
    report = json.loads(result.stdout)
    ours = dq_fk.position(chain.fk(q[:20]))
    for name, positions in report["positions"].items():
        off = np.abs(np.array(positions) - ours).max()
        if off > 1e-9:
            return None, f"{name} disagrees with dq_fk by {off:.2e} m: not reported"
    return report["contenders"], None


FIRST_CALL = """
import time
start = time.perf_counter()
import numpy as np, dq_fk
imported = time.perf_counter()
chain = dq_fk.DHChain.from_yaml({config!r})
loaded = time.perf_counter()
chain.fk(np.zeros(chain.dof))
single = time.perf_counter()
chain.fk(np.zeros((1000, chain.dof)))
batch = time.perf_counter()
print(imported - start, loaded - imported, single - loaded, batch - single)
"""


def first_calls(backend):
    """Seconds of (import, table, first single call, first batch), cold and warm cache."""
    code = FIRST_CALL.format(config=CONFIG)
    figures = {}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"),
                   DQ_FK_CACHE_DIR=cache, DQ_FK_BACKEND=backend)
        for run in ("cold", "warm"):
            out = subprocess.run([sys.executable, "-c", code], env=env,
                                 capture_output=True, text=True, timeout=600)
            if out.returncode != 0:
                raise SystemExit(f"fk_bench: first-call run failed: {out.stderr}")
            figures[run] = [float(v) for v in out.stdout.split()]
    return figures


def random_chain(dof, seed):
    rng = np.random.default_rng(seed)
    joints = [dq_fk.DHJoint(f"j{i}", "revolute", rng.uniform(-1, 1), rng.uniform(0, 0.3),
                            rng.uniform(0, 0.3), rng.choice([0.0, math.pi / 2, -math.pi / 2]),
                            lower=-math.pi, upper=math.pi)
              for i in range(dof)]
    return dq_fk.DHChain(joints, name=f"random{dof}")


def scaling(sizes, dofs, rounds):
    """ns per configuration of fk(Q) (numba, numpy) and the matrix batch."""
    table = {}
    for dof in dofs:
        chain = random_chain(dof, seed=dof)
        matrices, loop = MatrixBatch(chain), MatrixLoop(chain)
        chain.fk(np.zeros((2, dof)), backend="numba")     # compile outside the timing
        for n in sizes:
            q = np.random.default_rng(n).uniform(-math.pi, math.pi, (n, dof))
            repeat = max(1, min(rounds, int(2e6 // (n * dof))))
            contenders = [("numba", lambda v: chain.fk(v, backend="numba")),
                          ("numpy", lambda v: chain.fk(v, backend="numpy")),
                          ("matrices", matrices)]
            if n == 1:   # one configuration: the single-call paths
                contenders = [("numba", lambda v: chain.fk(v[0], backend="numba")),
                              ("numpy", lambda v: chain.fk(v[0].tolist(), backend="numpy")),
                              ("matrices", lambda v: loop(v[0].tolist()))]
            best = best_per_call(contenders, q, max(repeat, 20 if n <= 10 else 3))
            table[(dof, n)] = {name: t / n * 1e9 for name, t in best.items()}
    return table


def report(args):
    chain = dq_fk.DHChain.from_yaml(CONFIG)
    q = np.random.default_rng(2024).uniform(chain.lower_limits, chain.upper_limits,
                                            (args.n, chain.dof))
    chain.fk(q[:2], backend="numba")
    chain.pose(q[:2], backend="numba")
    chain.fk_all(q[:2], backend="numba")
    chain.fk(q[0], backend="numba")
    chain.pose(q[0], backend="numba")
    worst = agreement(chain, q)
    if worst > 1e-12:
        sys.exit(f"fk_bench: contenders disagree by {worst:.2e}; not timing")
    from numba import __version__ as numba_version
    print(f"LIRL15 forward kinematics: N = {args.n}, {args.rounds} rounds; numpy "
          f"{np.__version__}, numba {numba_version}, Python {sys.version.split()[0]}")
    print(f"machine: {machine()}")
    print(f"contenders agree within {worst:.1e} (positions m, quaternions)\n")

    single = single_calls(chain, q, args.rounds, args.calls)
    peer_figures, peer_note = (None, "not measured (--no-peers)") if args.no_peers \
        else peers(chain, q, max(3, args.rounds // 3), args.calls)
    print("one call, q in, position and quaternion out: median us")
    for name, value in single.items():
        print(f"  {name:<34} {value:8.2f}")
    for name, figures in (peer_figures or {}).items():
        text = f"{figures['single_us']:8.2f}" if "single_us" in figures else figures["error"]
        print(f"  {name:<34} {text}")
    if peer_note:
        print(f"  peers: {peer_note}")

    per_config, readout = batches(chain, q, args.rounds)
    print("\nbatch, ns per configuration (best round)")
    for name, value in per_config.items():
        print(f"  {name:<34} {value:8.1f}")
    for name, figures in (peer_figures or {}).items():
        if "loop_ns" in figures:
            print(f"  {name + ' (Python loop)':<34} {figures['loop_ns']:8.1f}")
    for name, value in readout.items():
        print(f"  {name:<34} {value:8.1f}")

    figures = {**single, **per_config}
    print("\ntargets")
    for what, ours, baseline, kind, bound in TARGETS:
        if ours not in figures or baseline not in figures:
            print(f"  {what}: not measured ({baseline} missing)")
            continue
        if kind == "at most":
            ratio = figures[ours] / figures[baseline]
            met = ratio <= bound
            text = f"{ratio:.2f}x {baseline} (target <= {bound}x)"
        else:
            ratio = figures[baseline] / figures[ours]
            met = ratio >= bound
            text = f"{ratio:.2f}x faster than {baseline} (target >= {bound}x)"
        print(f"  {what:<28} {text}: {'MET' if met else 'MISSED'}")
    # The issue judges one call against PyKDL; the strongest rival is shown too.
    rivals = {name: figures[name] for name in ("pure Python 3x4", "PyKDL") if name in figures}
    rivals.update({name: f["single_us"] for name, f in (peer_figures or {}).items()
                   if "single_us" in f})
    if rivals:
        rival = min(rivals, key=rivals.get)
        print(f"  one call against the fastest other one call, its result read "
              f"({rival}, {rivals[rival]:.2f} us): " + ", ".join(
                  f"{name} {figures[name] / rivals[rival]:.2f}x"
                  for name in ("numba fk(q)", "numba pose(q)", "numpy fk(q)")))

    print("\nfirst call of a new chain in a new process, seconds: import dq_fk, "
          "read the table, first fk(q), first fk(Q) of 1000")
    for backend in ("numba", "numpy"):
        for run, values in first_calls(backend).items():
            print(f"  {backend:<6} {run} cache  " + "  ".join(f"{v:6.3f}" for v in values))

    if args.quick:
        return 0
    sizes, dofs = (1, 10, 1000, 1_000_000), (6, 7, 12, 30)
    table = scaling(sizes, dofs, args.rounds)
    print("\nscaling, ns per configuration of fk: numba / numpy / numpy matrices "
          "(N = 1: the one-call paths, pure Python 3x4 for matrices)")
    print("  joints " + "".join(f"{f'N = {n:g}':>26}" for n in sizes))
    for dof in dofs:
        cells = ["{numba:7.0f} {numpy:7.0f} {matrices:7.0f}".format(**table[(dof, n)])
                 for n in sizes]
        print(f"  {dof:>6} " + "".join(f"{c:>26}" for c in cells))
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=100_000, help="batch size")
    parser.add_argument("--rounds", type=int, default=15, help="timing rounds")
    parser.add_argument("--calls", type=int, default=2000, help="single calls per round")
    parser.add_argument("--quick", action="store_true", help="no scaling table")
    parser.add_argument("--no-peers", action="store_true",
                        help="leave out pinocchio, DQ Robotics, Robotics Toolbox")
    return report(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
