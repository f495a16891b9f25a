#!/usr/bin/env python3
"""The Robotics Toolbox's ``ik_LM`` on the targets of bench/ik_solver_bench.py.

Run by that bench in the interpreter of .ws/peers (bench/setup_peers.sh:
roboticstoolbox-python needs a numpy newer than Debian's, which the ROS
python must not see), as ``ik_peers.py JOB.npz RESULT.npz``. The job holds
the chain's DH table (``rows``: theta_offset, d, a, alpha, lower, upper per
joint; ``modified`` 1 for Craig's convention), its ``base`` and ``tool``
(4x4), the ``targets`` (N, 4, 4), the random ``starts`` (N, n), the
configurations ``check_q`` whose FK the bench compares with its own, and
``ik_LM``'s settings (``ilimit``, ``slimit``, ``tol``). The result: ``q``
(N, n) and ``success`` (its own flag) per target, the thread-CPU and wall
nanoseconds of each call, ``fk`` (M, 4, 4) at ``check_q``; the bench
judges every ``q`` by dq_fk's FK, not by ``success``.

The chain is an ETS built from the table, each joint's offset a constant
``Rz`` before it: ``ik_LM`` (C++) refuses a joint with an offset.
"""

import sys
import time

import numpy as np

WARM_UP = 20   # calls before the timed ones (first-call costs, caches)


def chain_ets(rows, modified, base, tool):
    from roboticstoolbox import ET
    ets = ET.SE3(base)
    for theta, d, a, alpha, lower, upper in rows:
        joint = ET.Rz(qlim=[lower, upper])
        offset = [ET.Rz(theta)] if theta else []
        z = offset + [joint, ET.tz(d)]
        x = [ET.Rx(alpha), ET.tx(a)] if modified else [ET.tx(a), ET.Rx(alpha)]
        for element in (x + z if modified else z + x):
            ets = ets * element
    return ets * ET.SE3(tool)


def main():
    import roboticstoolbox as rtb
    job = np.load(sys.argv[1])
    ets = chain_ets(job["rows"], bool(job["modified"]), job["base"], job["tool"])
    settings = {"ilimit": int(job["ilimit"]), "slimit": int(job["slimit"]),
                "tol": float(job["tol"]), "joint_limits": True}
    targets, starts = job["targets"], job["starts"]
    for k in range(min(WARM_UP, len(targets))):
        ets.ik_LM(targets[k], q0=starts[k], **settings)
    q = np.empty(starts.shape)
    success = np.zeros(len(targets), dtype=bool)
    cpu_ns, wall_ns = np.empty(len(targets)), np.empty(len(targets))
    for k in range(len(targets)):
        wall, cpu = time.perf_counter_ns(), time.thread_time_ns()
        answer = ets.ik_LM(targets[k], q0=starts[k], **settings)
        cpu_ns[k], wall_ns[k] = time.thread_time_ns() - cpu, time.perf_counter_ns() - wall
        q[k], success[k] = answer.q, answer.success
    np.savez(sys.argv[2], q=q, success=success, cpu_ns=cpu_ns, wall_ns=wall_ns,
             fk=np.array([ets.eval(row) for row in job["check_q"]]),
             version=np.array(f"Robotics Toolbox {rtb.__version__}"))


if __name__ == "__main__":
    main()
