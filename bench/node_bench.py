#!/usr/bin/env python3
"""Our transform publisher node against robot_state_publisher, as ROS nodes.

One run starts its own master (``roscore`` on 127.0.0.1, a free port), loads
``urdf/lirl15.urdf`` as ``/robot_description`` and then, for each joint-state
rate, runs each publisher in turn (never two at once, so that they do not
share the machine's two cores): robot_state_publisher 1.15 and our
``dq_transform_publisher`` in DH mode (``~dh_file``, what the demo runs) and
in URDF mode. Both get ``publish_frequency`` far above the input rate
(``--frequency-factor`` times it), so neither throttles.

This process is the probe, one rospy node. Its main thread sends
``sensor_msgs/JointState`` for the six joints at the rate, each with a fresh
stamp (``rospy.Time.now()``) and random positions within the limits, written
synchronously (no queue thread between the stamp and the socket); a slot
missed by more than one period is skipped, never sent in a burst. Its
``/tf`` subscription takes raw bytes (``rospy.AnyMsg``) and keeps only the
receipt time and the buffer; stamps (bytes 8 to 16 of a TFMessage) are
read after the window. A TF message counts as received when its stamp is one of
the stamps sent in the window; latency is receipt time minus that stamp.

Per case: start the publisher, send until its first TF arrives, warm up
(``--warmup`` s), then measure for ``--seconds`` s: CPU (utime + stime from
``/proc/<pid>/stat``, per cent of one core) of the publisher, of the master
(rosmaster) and of this probe, and the publisher's resident memory (VmRSS
from ``/proc/<pid>/status``) at the end; then stop sending, wait
``--drain`` s for messages in flight, stop the publisher. Every figure and
ratio comes from this one run. The machine stalls now and then for tens of
milliseconds, so the targets compare p50 latency, delivery and CPU, never
the maximum. Targets (issue "node benchmark"), at 1000 Hz: our node delivers
at least 99.9 % of messages; its p50 latency is at most 0.7x
robot_state_publisher's; our node plus master CPU is at most
robot_state_publisher plus master.

    source .ws/catkin/devel/setup.bash
    .ws/venv/bin/python bench/node_bench.py [--seconds 5] [--rates 100 500 1000]
"""

import argparse
import math
import os
import shutil
import signal
import struct
import sys
import tempfile
import time
import warnings

import numpy as np

from bench_support import (  # (bench/, beside this file; puts src on sys.path)
    DEADLINE, ROOT, BenchError, bench_processes, check, machine, sharpen_timers,
    start_roscore, wait_until)
from dq_fk import KinematicTree
from dq_fk.system.ports import free_port
from dq_fk.system.proc import cpu_seconds, machine_cpu_seconds, rss_mib

URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
DH_FILE = os.path.join(ROOT, "config", "lirl15_dh.yaml")
TARGET_RATE = 1000       # the rate the targets are about
DELIVERY_TARGET = 99.9   # per cent of messages, our node
LATENCY_TARGET = 0.7     # our p50 at most this multiple of robot_state_publisher's
# A serialised TFMessage starts: len(transforms), then the first transform's
# header.seq, stamp.secs, stamp.nsecs (uint32 each, little-endian).
TF_HEAD = struct.Struct("<I4xII")

PUBLISHERS = {
    # label: (rosrun package, executable, extra private parameters)
    "robot_state_publisher": ("robot_state_publisher", "robot_state_publisher", {}),
    "dq DH mode": ("lirl15", "dq_transform_publisher",
                   {"print_rate": 0, "dh_file": DH_FILE}),
    "dq URDF mode": ("lirl15", "dq_transform_publisher", {"print_rate": 0}),
}
MODES = {"dh": "dq DH mode", "urdf": "dq URDF mode"}
RSP = "robot_state_publisher"


# -- the probe -----------------------------------------------------------------

class Probe:
    """Sends joint states at a rate; keeps every /tf message's receipt time."""

    def __init__(self, tree, seed=2024):
        import rospy
        from sensor_msgs.msg import JointState
        self.rospy = rospy
        rng = np.random.default_rng(seed)
        names = tree.joint_names
        pool = rng.uniform(tree.lower_limits, tree.upper_limits, (4096, len(names)))
        self.pool = pool.tolist()
        self.message = JointState()
        self.message.name = list(names)
        with warnings.catch_warnings():
            # queue_size=None: published in this thread, straight after the stamp
            warnings.simplefilter("ignore")
            self.publisher = rospy.Publisher("/joint_states", JointState,
                                             queue_size=None, tcp_nodelay=True)
        self.received = []      # (receipt ns, raw TFMessage bytes)
        self.subscriber = rospy.Subscriber("/tf", rospy.AnyMsg, self._on_tf,
                                           queue_size=None, tcp_nodelay=True,
                                           buff_size=1 << 20)
        self._k = 0

    def _on_tf(self, message, _now=time.time_ns):
        self.received.append((_now(), message._buff))

    def send(self, rate, seconds, until=None):
        """Send at ``rate`` for ``seconds`` (or until ``until()``); the stamps (ns)
        and the achieved rate over the time actually spent."""
        period = 1.0 / rate
        now_ros, publish, message, pool = (self.rospy.Time.now, self.publisher.publish,
                                           self.message, self.pool)
        clock, sleep = time.monotonic, time.sleep
        stamps = []
        start = clock()
        end = start + seconds
        slot = start
        while True:
            t = clock()
            if t >= end or (until is not None and until()):
                break
            if t < slot:
                sleep(slot - t)
                continue
            stamp = now_ros()
            message.header.stamp = stamp
            message.position = pool[self._k % len(pool)]
            self._k += 1
            publish(message)
            stamps.append(stamp.secs * 1_000_000_000 + stamp.nsecs)
            slot += period
            if t - slot > period:   # behind by more than one period: skip, no burst
                slot = t + period
        elapsed = clock() - start
        return stamps, (len(stamps) / elapsed if elapsed > 0 else 0.0)

    def stamps_received(self, since=0):
        """(stamp ns, receipt ns, number of transforms) of messages from ``since``."""
        out = []
        for receipt, buff in self.received[since:]:
            count, secs, nsecs = TF_HEAD.unpack_from(buff, 0)
            out.append((secs * 1_000_000_000 + nsecs, receipt, count))
        return out


def check_messages(buffers):
    """Child frames seen in a sample of TF messages; raises on a non-finite value."""
    from tf2_msgs.msg import TFMessage
    frames = set()
    for buff in buffers:
        message = TFMessage().deserialize(buff)
        for t in message.transforms:
            v = (t.transform.translation.x, t.transform.translation.y,
                 t.transform.translation.z, t.transform.rotation.x,
                 t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w)
            if not all(map(math.isfinite, v)):
                raise BenchError(f"non-finite transform on /tf: {t}")
            frames.add((t.header.frame_id, t.child_frame_id))
    return frames


# -- one case ------------------------------------------------------------------

def run_case(processes, probe, master_pid, label, rate, args, case_number):
    package, executable, params = PUBLISHERS[label]
    params = dict(params, publish_frequency=float(rate * args.frequency_factor))
    node_name = f"bench_{case_number}"
    argv = ["rosrun", package, executable, f"__name:={node_name}"] + \
        [f"_{k}:={v}" for k, v in params.items()]
    probe.received = []
    process = processes.start(f"{case_number:02d}_{label.replace(' ', '_')}_{rate}", argv)
    try:
        def alive():
            check(process)
            return True

        wait_until(lambda: alive() and probe.publisher.get_num_connections() >= 1,
                   f"{label} to subscribe to /joint_states")
        first = len(probe.received)
        probe.send(rate, DEADLINE, until=lambda: len(probe.received) > first)
        if len(probe.received) == first:
            raise BenchError(f"{label}: no /tf within {DEADLINE:g} s")
        probe.send(rate, args.warmup)

        pids = {"node": process.pid, "master": master_pid, "probe": os.getpid()}
        alive()
        since = len(probe.received)
        cpu_start = {k: cpu_seconds(p) for k, p in pids.items()}
        machine_start = machine_cpu_seconds()
        t_start = time.monotonic()
        sent, achieved = probe.send(rate, args.seconds)
        t_end = time.monotonic()
        machine_end = machine_cpu_seconds()
        cpu_end = {k: cpu_seconds(p) for k, p in pids.items()}
        rss = rss_mib(process.pid)
        alive()
        time.sleep(args.drain)
    finally:
        processes.stop(process)

    window = t_end - t_start
    cpu = {k: 100.0 * (cpu_end[k] - cpu_start[k]) / window for k in pids}
    # everything else the machine did meanwhile: other users, the kernel, rosout
    other = 100.0 * (machine_end - machine_start) / window - sum(cpu.values())
    sent_set = set(sent)
    latency, seen, counts = [], set(), set()
    for stamp, receipt, count in probe.stamps_received(since):
        if stamp in sent_set and stamp not in seen:
            seen.add(stamp)
            latency.append((receipt - stamp) / 1e6)
            counts.add(count)
    buffers = [b for _, b in probe.received[since:since + 200]]
    frames = check_messages(buffers)
    latency = np.array(latency) if latency else np.array([math.nan])
    return {
        "rate": rate, "publisher": label, "sent": len(sent), "achieved": achieved,
        "received": len(seen), "delivered": 100.0 * len(seen) / max(1, len(sent)),
        "p50": float(np.percentile(latency, 50)), "p90": float(np.percentile(latency, 90)),
        "p99": float(np.percentile(latency, 99)),
        "node_cpu": cpu["node"], "master_cpu": cpu["master"], "probe_cpu": cpu["probe"],
        "other_cpu": max(0.0, other), "rss": rss, "frames": frames, "transforms": counts,
    }


# -- report --------------------------------------------------------------------

def print_table(results):
    header = (f"| {'rate Hz':>7} | {'publisher':<21} | {'sent Hz':>7} | {'sent':>6} | "
              f"{'received':>8} | {'delivered %':>11} | {'p50 ms':>6} | {'p90 ms':>6} | "
              f"{'p99 ms':>6} | {'node CPU %':>10} | {'master CPU %':>12} | {'RSS MiB':>7} | "
              f"{'other CPU %':>11} |")
    print(header)
    print("|" + "|".join("-" * len(c) for c in header.split("|")[1:-1]) + "|")
    for r in results:
        print(f"| {r['rate']:>7} | {r['publisher']:<21} | {r['achieved']:>7.1f} | "
              f"{r['sent']:>6} | {r['received']:>8} | {r['delivered']:>11.2f} | "
              f"{r['p50']:>6.3f} | {r['p90']:>6.3f} | {r['p99']:>6.3f} | "
              f"{r['node_cpu']:>10.1f} | {r['master_cpu']:>12.1f} | {r['rss']:>7.1f} | "
              f"{r['other_cpu']:>11.1f} |")


def print_targets(results, modes):
    by = {(r["rate"], r["publisher"]): r for r in results}
    rsp = by.get((TARGET_RATE, RSP))
    if rsp is None:
        print(f"targets: not checked (no {TARGET_RATE} Hz robot_state_publisher case)")
        return
    for mode in modes:
        ours = by.get((TARGET_RATE, MODES[mode]))
        if ours is None:
            continue
        latency_ratio = ours["p50"] / rsp["p50"]
        ours_cpu = ours["node_cpu"] + ours["master_cpu"]
        rsp_cpu = rsp["node_cpu"] + rsp["master_cpu"]
        checks = [
            (f"delivered {ours['delivered']:.2f} % (target >= {DELIVERY_TARGET} %)",
             ours["delivered"] >= DELIVERY_TARGET),
            (f"p50 {ours['p50']:.3f} ms = {latency_ratio:.2f}x robot_state_publisher's "
             f"{rsp['p50']:.3f} ms (target <= {LATENCY_TARGET}x)",
             latency_ratio <= LATENCY_TARGET),
            (f"node + master CPU {ours_cpu:.1f} % vs robot_state_publisher + master "
             f"{rsp_cpu:.1f} % (target <=)", ours_cpu <= rsp_cpu),
        ]
        print(f"{ours['publisher']} at {TARGET_RATE} Hz:")
        for text, met in checks:
            print(f"  {text}: {'MET' if met else 'MISSED'}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=5.0,
                        help="measuring window per case (default 5)")
    parser.add_argument("--warmup", type=float, default=1.0,
                        help="seconds sent before each window (default 1)")
    parser.add_argument("--drain", type=float, default=0.3,
                        help="seconds to wait for messages in flight (default 0.3)")
    parser.add_argument("--rates", type=int, nargs="+", default=[100, 500, 1000],
                        help="joint-state rates, Hz (default 100 500 1000)")
    parser.add_argument("--modes", nargs="+", choices=sorted(MODES), default=["dh", "urdf"],
                        help="our node's modes (default dh urdf; dh is the demo's)")
    parser.add_argument("--frequency-factor", type=float, default=100.0,
                        help="publish_frequency = this x the rate (default 100)")
    parser.add_argument("--port", type=int, default=0,
                        help="master port on 127.0.0.1 (default: a free one)")
    args = parser.parse_args(argv)
    args.rates = list(dict.fromkeys(args.rates))
    args.modes = list(dict.fromkeys(args.modes))
    if args.seconds <= 0 or min(args.rates) <= 0:
        parser.error("--seconds and --rates must be above 0")
    if not shutil.which("rosrun") or not shutil.which("roscore"):
        sys.exit("node_bench: rosrun/roscore not on PATH; "
                 "source .ws/catkin/devel/setup.bash first")

    try:
        port = free_port(args.port)
    except OSError as error:
        sys.exit(f"node_bench: port {args.port} on 127.0.0.1: {error.strerror}")
    os.environ.pop("ROS_HOSTNAME", None)
    os.environ.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1")
    log_dir = tempfile.mkdtemp(prefix="node_bench.")
    os.environ["ROS_LOG_DIR"] = log_dir
    processes = bench_processes(log_dir)

    def terminate(signum, _frame):
        raise KeyboardInterrupt(f"signal {signum}")
    signal.signal(signal.SIGINT, signal.default_int_handler)   # even if inherited ignored
    signal.signal(signal.SIGTERM, terminate)
    signal.signal(signal.SIGHUP, terminate)

    rospy = None
    try:
        _, master = start_roscore(processes, port, "/node_bench")
        master_pid = master.getPid()

        tree = KinematicTree.from_file(URDF)
        with open(URDF) as stream:
            master.setParam("/robot_description", stream.read())
        import rospy
        rospy.init_node("node_bench", disable_signals=True)
        sharpen_timers()
        probe = Probe(tree)

        labels = [RSP] + [MODES[m] for m in args.modes]
        results, case_number = [], 0
        total = len(args.rates) * len(labels)
        started = time.monotonic()
        for i, rate in enumerate(args.rates):
            # the order turns round rate by rate, so no publisher always goes first
            for label in labels[i % len(labels):] + labels[:i % len(labels)]:
                case_number += 1
                print(f"[{case_number}/{total}] {rate} Hz {label} ...", file=sys.stderr,
                      flush=True)
                results.append(run_case(processes, probe, master_pid, label, rate,
                                        args, case_number))
        results.sort(key=lambda r: (r["rate"], labels.index(r["publisher"])))

        frames = {r["publisher"]: r["frames"] for r in results}
        same = all(f == frames[RSP] for f in frames.values())
        per_message = sorted(set().union(*(r["transforms"] for r in results)))
        print(f"LIRL15 URDF, joint_1..joint_6; publish_frequency = "
              f"{args.frequency_factor:g} x rate; {args.seconds:g} s window after "
              f"{args.warmup:g} s warm-up per case; each publisher alone; "
              f"run {time.monotonic() - started:.0f} s")
        print(f"machine: {machine()}")
        print(f"latency: JointState stamp to /tf receipt; CPU: per cent of one core; "
              f"probe (sender + receiver) CPU "
              f"{min(r['probe_cpu'] for r in results):.1f}-"
              f"{max(r['probe_cpu'] for r in results):.1f} %; other CPU: the rest "
              f"of the machine meanwhile")
        print(f"/tf: {len(frames[RSP])} moving frames, "
              f"{'the same' if same else 'NOT the same'} for every publisher; "
              f"transforms per message: {', '.join(map(str, per_message))}")
        print()
        print_table(results)
        print()
        print_targets(results, args.modes)
    except BenchError as error:
        print(f"node_bench: {error} (logs: {log_dir})", file=sys.stderr)
        log_dir = None   # kept
        return 1
    except KeyboardInterrupt:
        print("node_bench: interrupted", file=sys.stderr)
        return 130
    finally:
        if rospy is not None:
            rospy.signal_shutdown("node_bench done")
        processes.close()
        if log_dir:
            shutil.rmtree(log_dir, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
