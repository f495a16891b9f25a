"""Processes and /proc readings shared by the benchmarks in bench/.

``Processes`` starts each process in its own process group and stops it by
its id however a run ends; the readings are the CPU seconds and resident
memory of a pid, from /proc.
"""

import ctypes
import math
import os
import signal
import socket
import subprocess
import time

DEADLINE = 30.0          # seconds for any one thing to start or stop
CLOCK_TICKS = os.sysconf("SC_CLK_TCK")


class BenchError(Exception):
    """A benchmark could not run; the message says why."""


# -- processes -----------------------------------------------------------------

class Processes:
    """Every process this run starts, each in its own process group, stopped
    by its id (SIGINT, then SIGTERM, then SIGKILL) however the run ends."""

    def __init__(self, env, log_dir):
        self.env = env
        self.log_dir = log_dir
        self.running = []

    def start(self, name, argv):
        log = open(os.path.join(self.log_dir, f"{name}.log"), "wb")
        process = subprocess.Popen(argv, env=self.env, stdin=subprocess.DEVNULL,
                                   stdout=log, stderr=subprocess.STDOUT,
                                   start_new_session=True)
        log.close()
        process.run_name = name
        self.running.append(process)
        return process

    def log_tail(self, process, lines=15):
        path = os.path.join(self.log_dir, f"{process.run_name}.log")
        with open(path, errors="replace") as stream:
            return "".join(stream.readlines()[-lines:])

    def check(self, process):
        """``BenchError`` with the log's tail if ``process`` has exited."""
        if process.poll() is not None:
            raise BenchError(f"{process.run_name} exited ({process.returncode}):\n"
                             f"{self.log_tail(process)}")

    def stop(self, process):
        for sig, wait in ((signal.SIGINT, 10.0), (signal.SIGTERM, 5.0),
                          (signal.SIGKILL, 5.0)):
            if process.poll() is not None:
                break
            try:
                os.killpg(process.pid, sig)   # its own group: rosrun's and roscore's children
            except ProcessLookupError:
                break
            try:
                process.wait(wait)
            except subprocess.TimeoutExpired:
                continue
        if process in self.running:
            self.running.remove(process)

    def stop_all(self):
        for process in reversed(list(self.running)):
            self.stop(process)


def free_port(port=0):
    """``port`` (any free one if 0) on 127.0.0.1, checked to be free."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        try:
            probe.bind(("127.0.0.1", port))
        except OSError as error:
            raise BenchError(f"port {port} on 127.0.0.1: {error.strerror}") from None
        return probe.getsockname()[1]


def parent_pid(pid):
    with open(f"/proc/{pid}/stat") as stream:
        return int(stream.read().rsplit(")", 1)[1].split()[1])


def cpu_seconds(pid):
    """utime + stime of a process (all its threads), in seconds."""
    with open(f"/proc/{pid}/stat") as stream:
        fields = stream.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def machine_cpu_seconds():
    """Busy CPU seconds of the whole machine, all cores (``/proc/stat``)."""
    with open("/proc/stat") as stream:
        fields = [int(v) for v in stream.readline().split()[1:]]
    # user nice system idle iowait irq softirq steal (guest is inside user)
    return (sum(fields[:8]) - fields[3] - fields[4]) / CLOCK_TICKS


def rss_mib(pid):
    with open(f"/proc/{pid}/status") as stream:
        for line in stream:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return math.nan


def wait_until(condition, what, deadline=DEADLINE, step=0.02):
    end = time.monotonic() + deadline
    while not condition():
        if time.monotonic() > end:
            raise BenchError(f"timed out after {deadline:g} s waiting for {what}")
        time.sleep(step)


def sharpen_timers():
    """1 us timer slack for this thread, so sleeps end when asked (Linux)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(29, 1000, 0, 0, 0)  # PR_SET_TIMERSLACK
    except (OSError, AttributeError):
        pass
