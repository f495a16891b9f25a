#!/usr/bin/env python3
"""Forward kinematics of a DH table in the packages we are measured against.

Run by bench/fk_bench.py in the interpreter of .ws/peers (made by
bench/setup_peers.sh: pinocchio, DQ Robotics and Robotics Toolbox from PyPI
need a numpy of their own, which Debian's ROS python must not see). Reads
``{"rows": [[theta_offset, d, a, alpha], ...], "q": [[...], ...],
"rounds": R, "calls": C}`` on stdin, checks that each contender's tool
position agrees with the others', and prints JSON: per contender the median
microseconds of one call (q as a numpy array in, position and quaternion
out, or the 4x4 matrix where a package has nothing cheaper) and the
nanoseconds per configuration of a Python loop over the batch (none of them
has a batch call).
"""

import json
import math
import statistics
import sys
import time

import numpy as np


def pinocchio_contender(rows):
    import pinocchio as pin
    model = pin.Model()
    parent = 0
    placement = pin.SE3.Identity()
    for i, (theta, d, a, alpha) in enumerate(rows):
        # Rz(theta + q) Tz(d) Tx(a) Rx(alpha) = Rz(theta) Rz(q) C: the
        # constant C of one row and Rz(theta) of the next are a placement.
        placement = placement * pin.SE3(pin.utils.rotate("z", theta), np.zeros(3))
        parent = model.addJoint(parent, pin.JointModelRZ(), placement, f"j{i}")
        placement = _constant(pin, d, a, alpha)
    frame = model.addFrame(pin.Frame("tool", parent, 0, placement, pin.FrameType.OP_FRAME))
    data = model.createData()

    def call(q):
        pin.framesForwardKinematics(model, data, q)
        pose = data.oMf[frame]
        return pose.translation, pin.Quaternion(pose.rotation).coeffs()
    return f"pinocchio {pin.__version__}", call


def _constant(pin, d, a, alpha):
    return (pin.SE3(np.eye(3), np.array([0.0, 0.0, d]))
            * pin.SE3(np.eye(3), np.array([a, 0.0, 0.0]))
            * pin.SE3(pin.utils.rotate("x", alpha), np.zeros(3)))


def dqrobotics_contender(rows):
    import dqrobotics
    from dqrobotics import rotation, translation
    from dqrobotics.robot_modeling import DQ_SerialManipulatorDH
    table = np.array([[r[0] for r in rows], [r[1] for r in rows], [r[2] for r in rows],
                      [r[3] for r in rows], [0.0] * len(rows)])
    robot = DQ_SerialManipulatorDH(table)

    def call(q):
        x = robot.fkm(q)
        return translation(x).vec3(), rotation(x).vec4()
    version = getattr(dqrobotics, "__version__", "")
    return f"DQ Robotics {version}".strip(), call


def rtb_contender(rows):
    import roboticstoolbox as rtb
    robot = rtb.DHRobot([rtb.RevoluteDH(d=d, a=a, alpha=alpha, offset=theta)
                         for theta, d, a, alpha in rows])
    ets = robot.ets()

    def call(q):
        m = ets.eval(q)           # 4x4 in C; no quaternion: cheaper than ours
        return m[:3, 3], None
    return f"Robotics Toolbox {rtb.__version__} (ETS, 4x4 out)", call


def main():
    job = json.load(sys.stdin)
    rows, q = job["rows"], np.array(job["q"], dtype=float)
    results, positions = {}, {}
    for make in (pinocchio_contender, dqrobotics_contender, rtb_contender):
        try:
            name, call = make(rows)
            # (copies: pinocchio returns views into its data)
            positions[name] = np.array([np.array(call(q[k])[0], dtype=float)
                                        for k in range(20)])
        except Exception as error:   # a package missing or broken: say so
            results[make.__name__] = {"error": f"{type(error).__name__}: {error}"}
            continue
        single = []
        for r in range(job["rounds"]):
            block = q[(r * job["calls"]) % len(q):][:job["calls"]]
            start = time.perf_counter()
            for row in block:
                call(row)
            single.append((time.perf_counter() - start) / len(block))
        start = time.perf_counter()
        for row in q:
            call(row)
        loop = (time.perf_counter() - start) / len(q)
        results[name] = {"single_us": statistics.median(single) * 1e6,
                         "loop_ns": loop * 1e9}
    names = list(positions)
    worst = max((np.abs(positions[a] - positions[b]).max()
                 for a in names for b in names), default=math.nan)
    print(json.dumps({"contenders": results, "agree_m": float(worst),
                      "positions": {n: p.tolist() for n, p in positions.items()}}))


if __name__ == "__main__":
    main()
