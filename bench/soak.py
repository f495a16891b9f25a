#!/usr/bin/env python3
"""Soak: the transform publisher node and the trajectory player, for minutes.

One run starts its own master (``roscore`` on 127.0.0.1, a free port),
loads ``urdf/lirl15.urdf`` as ``/robot_description`` and starts, as ROS
nodes, what the demo runs: the trajectory player on
``config/trajectories/circle.yaml`` looping at ``--rate`` Hz (1000) and our
``dq_transform_publisher`` in DH mode (``~dh_file``), its
``publish_frequency`` far above the rate (100x) so that it never throttles,
printing off. The player starts when both the node and this monitor have
subscribed, so nothing it sends is missed.

This process is the monitor, one rospy node that takes ``/joint_states``
and ``/tf`` as raw bytes (``rospy.AnyMsg``) and keeps, for each message,
its stamp (read from the bytes) and its receipt time. A joint state counts
as delivered when a ``/tf`` message with its stamp arrives; latency is that
receipt time minus the stamp (both wall clock, one machine). Joint states
sent are those the monitor received plus those it missed but whose stamp
came back on ``/tf`` (the player's queue to the monitor may overflow too,
so "in" is never undercounted for that). Every
``--sample`` seconds it reads the CPU time (utime + stime) and resident
memory (VmRSS) of the node, the player, the master and itself from
``/proc``. Messages are put in the interval of their stamp; an interval is
closed ``--drain`` s after its end, so nothing in flight is counted lost.

Output: one row per interval (messages in and out, delivered %, latency
p50/p90/p99, the player's achieved rate, CPU per cent of one core, the
node's RSS), then the targets (issue "Soak"), each MET or MISSED:

* at least 99.9 % of joint states delivered on /tf over the run;
* memory flat after warm-up: the node's RSS at the end at most 1 MiB above
  its RSS at the end of the warm-up (``--warmup``);
* p50 latency steady: the last interval's p50 within 25 % (or 0.05 ms,
  whichever is larger) of the first interval's.

The maximum latency is printed but not judged: the machine stalls now and
then for tens of milliseconds. Figures are from this one run; other load on
the machine shows in them (the load average is printed at start and end).

    source .ws/catkin/devel/setup.bash
    .ws/venv/bin/python bench/soak.py [--minutes 10] [--rate 1000] [--json FILE]
"""

import argparse
import collections
import json
import math
import os
import shutil
import signal
import struct
import sys
import tempfile
import time
import xmlrpc.client

import numpy as np

from bench_support import (  # (bench/, beside this file; puts src on sys.path)
    ROOT, BenchError, bench_processes, check, sharpen_timers, start_roscore, wait_until)
from dq_fk.system.ports import free_port
from dq_fk.system.proc import cpu_seconds, rss_mib

URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
DH_FILE = os.path.join(ROOT, "config", "lirl15_dh.yaml")
TRAJECTORY = os.path.join(ROOT, "config", "trajectories", "circle.yaml")

DELIVERY_TARGET = 99.9    # per cent of joint states delivered on /tf
MEMORY_TARGET = 1.0       # MiB of RSS growth after warm-up
P50_DRIFT = 0.25          # last interval's p50 within this fraction of the first's
P50_DRIFT_FLOOR = 0.05    # ... or within this many ms, whichever is larger
FREQUENCY_FACTOR = 100.0  # the node's publish_frequency = this x the rate
# JointState: header.seq, stamp.secs, stamp.nsecs; TFMessage: the array's
# length, then the first TransformStamped's header.seq, stamp.secs, stamp.nsecs
JOINT_STATE_STAMP = struct.Struct("<4xII")
TF_STAMP = struct.Struct("<8xII")


def node_pid(master, name):
    """The pid a node reports through its XML-RPC API (not rosrun's wrapper)."""
    import rosgraph
    try:
        uri = master.lookupNode(name)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/soak")
    except (OSError, rosgraph.MasterException):
        return None
    return pid if code == 1 else None


# -- the monitor ---------------------------------------------------------------

class Monitor:
    """Stamps and receipt times of /joint_states and /tf, bucketed by interval."""

    def __init__(self):
        import rospy
        self.rospy = rospy
        self._joint_states = collections.deque()   # (stamp ns, receipt ns)
        self._tf = collections.deque()
        self.joint_state_sub = rospy.Subscriber(
            "/joint_states", rospy.AnyMsg, self._on_joint_state, queue_size=None,
            tcp_nodelay=True, buff_size=1 << 20)
        self.tf_sub = rospy.Subscriber(
            "/tf", rospy.AnyMsg, self._on_tf, queue_size=None, tcp_nodelay=True,
            buff_size=1 << 20)
        self.start_ns = None
        self.interval_ns = None
        self.sent = collections.defaultdict(list)       # interval -> [stamp]
        self.received = collections.defaultdict(dict)   # interval -> {stamp: receipt}
        self.repeated = collections.Counter()           # interval -> /tf stamps seen twice
        self.first_tf = None

    # Callbacks run in rospy's receive threads: unpack, append, nothing more.
    def _on_joint_state(self, message, _now=time.time_ns, _unpack=JOINT_STATE_STAMP.unpack_from):
        secs, nsecs = _unpack(message._buff)
        self._joint_states.append((secs * 1_000_000_000 + nsecs, _now()))

    def _on_tf(self, message, _now=time.time_ns, _unpack=TF_STAMP.unpack_from):
        secs, nsecs = _unpack(message._buff)
        self._tf.append((secs * 1_000_000_000 + nsecs, _now()))

    def begin(self, start_ns, interval_s):
        """Count from ``start_ns`` (wall clock) in intervals of ``interval_s``."""
        self.start_ns = start_ns
        self.interval_ns = int(round(interval_s * 1e9))

    def drain(self):
        """Move what the callbacks collected into the interval buckets."""
        start, width = self.start_ns, self.interval_ns
        queue = self._joint_states
        while queue:
            stamp, _ = queue.popleft()
            if start is not None and stamp >= start:
                self.sent[(stamp - start) // width].append(stamp)
        queue = self._tf
        while queue:
            stamp, receipt = queue.popleft()
            if self.first_tf is None:
                self.first_tf = receipt
            if start is not None and stamp >= start:
                bucket = self.received[(stamp - start) // width]
                if stamp in bucket:
                    self.repeated[(stamp - start) // width] += 1
                else:
                    bucket[stamp] = receipt

    def close(self, index):
        """Figures of interval ``index``; its buckets are dropped."""
        sent = self.sent.pop(index, [])
        received = self.received.pop(index, {})
        repeated = self.repeated.pop(index, 0)
        # A /tf stamp is a joint state sent, even one this monitor missed.
        seen = set(sent)
        unmatched = sum(1 for s in received if s not in seen)
        sent_set = seen | set(received)
        latency = np.array([(r - s) / 1e6 for s, r in received.items()])
        gaps = np.diff(np.sort(np.array(sent, dtype=np.int64))) / 1e6 if len(sent) > 1 \
            else np.array([math.nan])
        if not len(latency):
            latency = np.array([math.nan])
        return {
            "sent": len(sent_set), "received": len(received),
            "unmatched": unmatched, "repeated": repeated,
            "p50": float(np.percentile(latency, 50)),
            "p90": float(np.percentile(latency, 90)),
            "p99": float(np.percentile(latency, 99)),
            "max": float(np.max(latency)),
            "max_gap": float(np.max(gaps)),
        }


# -- the run -------------------------------------------------------------------

def plan(args):
    """Duration, interval, sample period and warm-up, in seconds."""
    duration = args.minutes * 60.0
    if duration <= 0:
        raise BenchError("--minutes must be above 0")
    interval = args.interval or min(60.0, duration / 3.0)
    intervals = max(1, int(round(duration / interval)))
    interval = duration / intervals
    samples_per_interval = max(1, int(round(interval / args.sample)))
    sample = interval / samples_per_interval
    warmup = args.warmup if args.warmup is not None else min(60.0, duration / 4.0)
    warmup = min(max(sample, round(warmup / sample) * sample), duration)
    return duration, intervals, interval, sample, warmup


def soak(args, processes, log):
    duration, intervals, interval, sample, warmup = plan(args)
    port = int(os.environ["ROS_MASTER_URI"].rsplit(":", 1)[1])
    _, master = start_roscore(processes, port, "/soak")
    with open(URDF) as stream:
        master.setParam("/robot_description", stream.read())

    import rospy
    rospy.init_node("soak", disable_signals=True)
    sharpen_timers()
    monitor = Monitor()

    node = processes.start("node", [
        "rosrun", "lirl15", "dq_transform_publisher", "__name:=soak_node",
        f"_dh_file:={DH_FILE}", f"_publish_frequency:={args.rate * FREQUENCY_FACTOR:g}",
        "_print_rate:=0"])
    wait_until(lambda: check(node) or
               monitor.tf_sub.get_num_connections() >= 1, "the node to advertise /tf")
    player = processes.start("player", [
        "rosrun", "lirl15", "trajectory_player", "__name:=soak_player",
        f"_trajectory:={args.trajectory}", f"_rate:={args.rate:g}", "_loop:=true",
        "_subscribers:=2"])   # the node and this monitor
    wait_until(lambda: check(player) or
               monitor.joint_state_sub.get_num_connections() >= 1,
               "the player to advertise /joint_states")

    def first_tf():
        check(node)
        check(player)
        monitor.drain()
        return monitor.first_tf is not None
    wait_until(first_tf, "the first /tf")
    pids = {"node": node_pid(master, "/soak_node"),
            "player": node_pid(master, "/soak_player"),
            "master": master.getPid(), "monitor": os.getpid()}
    if None in pids.values():
        raise BenchError(f"could not find the pid of every node: {pids}")

    load_start = os.getloadavg()
    log(f"soak: LIRL15 DH mode, {os.path.relpath(args.trajectory, ROOT)} looping at "
        f"{args.rate:g} Hz, {duration / 60:g} min in {intervals} intervals of "
        f"{interval:g} s; samples every {sample:g} s; warm-up {warmup:g} s; "
        f"{os.cpu_count()} CPUs; load average {load_start[0]:.2f} at start")

    start_ns = time.time_ns()
    start = time.monotonic()
    monitor.begin(start_ns, interval)
    samples = []   # (t s, {name: cpu s}, node rss MiB, player rss MiB)

    def take_sample():
        t = time.monotonic() - start
        cpu = {name: cpu_seconds(pid) for name, pid in pids.items()}
        samples.append((t, cpu, rss_mib(pids["node"]), rss_mib(pids["player"])))

    rows = []

    def close(index):
        row = monitor.close(index)
        t0, t1 = index * interval, (index + 1) * interval
        inside = [s for s in samples if t0 - 1e-6 <= s[0] <= t1 + 0.5 * sample]
        first, last = inside[0], inside[-1]
        span = max(last[0] - first[0], 1e-9)
        row.update(index=index, start=t0, end=t1, rate=row["sent"] / interval,
                   delivered=100.0 * row["received"] / max(1, row["sent"]),
                   rss=last[2], player_rss=last[3],
                   **{f"{name}_cpu": 100.0 * (last[1][name] - first[1][name]) / span
                      for name in pids})
        rows.append(row)
        log(format_row(row))

    take_sample()
    next_sample, next_close = sample, 0
    print_header(log)
    while next_close < intervals:
        now = time.monotonic() - start
        due = [next_sample]
        if next_close < intervals:
            due.append((next_close + 1) * interval + args.drain)
        time.sleep(max(0.0, min(min(due) - now, 0.25)))
        now = time.monotonic() - start
        check(node)
        check(player)
        monitor.drain()
        if now >= next_sample and next_sample <= duration + 1e-6:
            take_sample()
            next_sample += sample
        if now >= (next_close + 1) * interval + args.drain:
            close(next_close)
            next_close += 1
    load_end = os.getloadavg()
    return summarise(rows, samples, warmup, interval, duration, args, load_start, load_end)


# -- report --------------------------------------------------------------------

COLUMNS = [  # (title, width, format, key)
    ("t min", 6, "{:6.2f}", "end"), ("in", 7, "{:7d}", "sent"),
    ("out", 7, "{:7d}", "received"), ("delivered %", 11, "{:11.3f}", "delivered"),
    ("sent Hz", 7, "{:7.1f}", "rate"), ("p50 ms", 6, "{:6.3f}", "p50"),
    ("p90 ms", 6, "{:6.3f}", "p90"), ("p99 ms", 6, "{:6.3f}", "p99"),
    ("max ms", 6, "{:6.1f}", "max"), ("node CPU %", 10, "{:10.1f}", "node_cpu"),
    ("player CPU %", 12, "{:12.1f}", "player_cpu"),
    ("master CPU %", 12, "{:12.1f}", "master_cpu"), ("node RSS MiB", 12, "{:12.2f}", "rss"),
]


def print_header(log):
    header = "| " + " | ".join(f"{title:>{width}}" for title, width, _, _ in COLUMNS) + " |"
    log(header)
    log("|" + "|".join("-" * (width + 2) for _, width, _, _ in COLUMNS) + "|")


def format_row(row):
    values = dict(row, end=row["end"] / 60.0)
    return "| " + " | ".join(fmt.format(values[key]) for _, _, fmt, key in COLUMNS) + " |"


def summarise(rows, samples, warmup, interval, duration, args, load_start, load_end):
    sent = sum(r["sent"] for r in rows)
    received = sum(r["received"] for r in rows)
    delivered = 100.0 * received / max(1, sent)
    after = [s for s in samples if s[0] >= warmup - 1e-6]
    rss_warm, rss_end = after[0][2], after[-1][2]
    t = np.array([s[0] for s in after])
    rss = np.array([s[2] for s in after])
    slope = float(np.polyfit(t, rss, 1)[0] * 3600.0) if len(after) > 2 else math.nan
    p50_first, p50_last = rows[0]["p50"], rows[-1]["p50"]
    allowed = max(P50_DRIFT * p50_first, P50_DRIFT_FLOOR)
    return {
        "rate": args.rate, "minutes": duration / 60.0, "interval_s": interval,
        "warmup_s": warmup, "cpus": os.cpu_count(),
        "load_average": [load_start[0], load_end[0]],
        "sent": sent, "received": received, "delivered": delivered,
        "lost": sent - received,
        "unmatched": sum(r["unmatched"] for r in rows),
        "repeated": sum(r["repeated"] for r in rows),
        "achieved_rate": sent / duration,
        "max_gap_ms": max(r["max_gap"] for r in rows),
        "rss_start": samples[0][2], "rss_after_warmup": rss_warm, "rss_end": rss_end,
        "rss_growth": rss_end - rss_warm, "rss_slope_mib_per_hour": slope,
        "player_rss_growth": after[-1][3] - after[0][3],
        "p50_first": p50_first, "p50_last": p50_last, "p50_allowed_drift": allowed,
        "node_cpu": float(np.mean([r["node_cpu"] for r in rows])),
        "player_cpu": float(np.mean([r["player_cpu"] for r in rows])),
        "targets": {
            "delivery": delivered >= DELIVERY_TARGET,
            "memory": rss_end - rss_warm < MEMORY_TARGET,
            "p50_steady": abs(p50_last - p50_first) <= allowed,
        },
        "intervals": rows,
        "samples": [   # every --sample seconds: CPU % since the previous sample, RSS
            {"t": b[0], "rss": b[2], "player_rss": b[3],
             **{f"{name}_cpu": 100.0 * (b[1][name] - a[1][name]) / max(b[0] - a[0], 1e-9)
                for name in b[1]}}
            for a, b in zip(samples, samples[1:])],
    }


def print_summary(summary, log):
    s = summary
    met = lambda ok: "MET" if ok else "MISSED"  # noqa: E731
    log("")
    log(f"player: {s['achieved_rate']:.1f} Hz achieved of {s['rate']:g} Hz asked "
        f"({100.0 * s['achieved_rate'] / s['rate']:.1f} %); longest gap between "
        f"joint states {s['max_gap_ms']:.1f} ms")
    log(f"node CPU {s['node_cpu']:.1f} %, player CPU {s['player_cpu']:.1f} % "
        f"(per cent of one core, mean of the intervals); load average "
        f"{s['load_average'][0]:.2f} at start, {s['load_average'][1]:.2f} at end")
    log(f"/tf: {s['received']} of {s['sent']} joint states delivered, {s['lost']} lost, "
        f"{s['repeated']} stamps repeated ({s['unmatched']} of the joint states "
        f"delivered reached the node but not this monitor, counted as sent)")
    targets = s["targets"]
    log(f"targets ({s['minutes']:g} min at {s['rate']:g} Hz):")
    log(f"  delivered {s['delivered']:.3f} % (target >= {DELIVERY_TARGET} %): "
        f"{met(targets['delivery'])}")
    log(f"  node RSS {s['rss_after_warmup']:.2f} MiB after {s['warmup_s']:g} s warm-up, "
        f"{s['rss_end']:.2f} MiB at the end: growth {s['rss_growth']:+.2f} MiB "
        f"(target < {MEMORY_TARGET:g} MiB; trend {s['rss_slope_mib_per_hour']:+.2f} "
        f"MiB/h; {s['rss_start']:.2f} MiB at the start): {met(targets['memory'])}")
    log(f"  p50 latency {s['p50_first']:.3f} ms in the first interval, "
        f"{s['p50_last']:.3f} ms in the last (target: within "
        f"{s['p50_allowed_drift']:.3f} ms): {met(targets['p50_steady'])}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--minutes", type=float, default=10.0,
                        help="length of the soak (default 10)")
    parser.add_argument("--rate", type=float, default=1000.0,
                        help="the player's rate, Hz (default 1000)")
    parser.add_argument("--interval", type=float, default=None,
                        help="seconds per table row (default 60, at most a third "
                             "of the run)")
    parser.add_argument("--sample", type=float, default=5.0,
                        help="seconds between CPU and memory samples (default 5)")
    parser.add_argument("--warmup", type=float, default=None,
                        help="seconds of warm-up before the memory baseline "
                             "(default 60, at most a quarter of the run)")
    parser.add_argument("--drain", type=float, default=1.0,
                        help="seconds an interval stays open after its end, for "
                             "messages in flight (default 1)")
    parser.add_argument("--trajectory", default=TRAJECTORY,
                        help="trajectory file (default config/trajectories/circle.yaml)")
    parser.add_argument("--json", metavar="FILE",
                        help="also write every figure to FILE as JSON")
    parser.add_argument("--port", type=int, default=0,
                        help="master port on 127.0.0.1 (default: a free one)")
    args = parser.parse_args(argv)
    if not shutil.which("rosrun") or not shutil.which("roscore"):
        sys.exit("soak: rosrun/roscore not on PATH; "
                 "source .ws/catkin/devel/setup.bash first")
    args.trajectory = os.path.abspath(args.trajectory)

    port = args.port or free_port()
    os.environ.pop("ROS_HOSTNAME", None)
    os.environ.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1")
    log_dir = tempfile.mkdtemp(prefix="soak.")
    os.environ["ROS_LOG_DIR"] = log_dir
    processes = bench_processes(log_dir)

    def log(text):
        print(text, flush=True)

    def terminate(signum, _frame):
        raise KeyboardInterrupt(f"signal {signum}")
    signal.signal(signal.SIGTERM, terminate)
    signal.signal(signal.SIGHUP, terminate)

    try:
        summary = soak(args, processes, log)
        print_summary(summary, log)
        if args.json:
            with open(args.json, "w") as stream:
                json.dump(summary, stream, indent=1)
    except BenchError as error:
        print(f"soak: {error} (logs: {log_dir})", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"soak: interrupted (logs: {log_dir})", file=sys.stderr)
        return 130
    finally:
        if "rospy" in sys.modules:   # imported once the master is up
            sys.modules["rospy"].signal_shutdown("soak done")
        processes.close()
    shutil.rmtree(log_dir, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
