"""What the benchmarks in bench/ share besides dq_fk.system's process
helper and /proc readings: ``BenchError``, waiting with a deadline, the
check that a started process still runs, a roscore of the run's own, and
sharper timers.

Importing this module puts the source tree's ``src`` on ``sys.path``, so
the benchmarks use the package as it stands in this checkout.
"""

import ctypes
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if os.path.join(ROOT, "src") not in sys.path:
    sys.path.insert(0, os.path.join(ROOT, "src"))

from dq_fk.system.proc import parent_pid  # noqa: E402  (after the path)
from dq_fk.system.processes import Children, log_tail  # noqa: E402

DEADLINE = 30.0          # seconds for any one thing to start or stop
STOP_GRACE = 10.0        # s a process gets after SIGINT, and after SIGTERM


class BenchError(Exception):
    """A benchmark could not run; the message says why."""


def bench_processes(log_dir):
    """The run's ``Children``: each process in its own session, with the
    environment as it is now and a log in ``log_dir``."""
    return Children(log_dir, env=dict(os.environ), grace=STOP_GRACE)


def check(process):
    """``BenchError`` with the log's tail if ``process`` has exited."""
    if process.poll() is not None:
        tail = log_tail(process.log_path, 15, separator="\n")
        raise BenchError(f"{process.name} exited ({process.returncode}):\n{tail}")


def start_roscore(processes, port, caller_id):
    """``roscore -p PORT`` started by ``processes``, and a ``rosgraph.Master``
    for ``caller_id`` (on ``ROS_MASTER_URI``) once the master answers and
    roscore has set its parameters. BenchError if roscore exits first, or if
    the master on the port is not the one it started."""
    import rosgraph
    roscore = processes.start("roscore", ["roscore", "-p", str(port)])
    master = rosgraph.Master(caller_id)

    def master_up():
        check(roscore)
        try:
            master.getPid()
            return master.hasParam("/run_id")
        except OSError:
            return False
    wait_until(master_up, f"the master on port {port}", step=0.1)
    if parent_pid(master.getPid()) != roscore.pid:   # never someone else's master
        raise BenchError(f"the master on port {port} is not the one this run started")
    return roscore, master


def wait_until(condition, what, deadline=DEADLINE, step=0.02):
    end = time.monotonic() + deadline
    while not condition():
        if time.monotonic() > end:
            raise BenchError(f"timed out after {deadline:g} s waiting for {what}")
        time.sleep(step)


SIMD_LEVELS = (("avx512f", "AVX-512"), ("avx2", "AVX2"), ("avx", "AVX"), ("sse4_2", "SSE4.2"))


def _widest(flags):
    return next((name for flag, name in SIMD_LEVELS if flag in flags), "no AVX")


def machine():
    """One line for a benchmark's header: the CPU, its widest SIMD, cores,
    and the SIMD numpy and numba use (``NPY_DISABLE_CPU_FEATURES``,
    ``NUMBA_CPU_NAME`` and ``NUMBA_CPU_FEATURES`` can narrow them, to measure
    here what an AVX2 machine does).

    Speed differs between CPUs (numpy's cosine and sine are SIMD only with
    AVX-512, for one), so every table says which machine it came from.
    """
    model, flags = "unknown CPU", set()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as cpuinfo:
            for line in cpuinfo:
                key, _, value = line.partition(":")
                if key.strip() == "model name":
                    model = value.strip()
                elif key.strip() == "flags":
                    flags = set(value.split())
                    break
    except OSError:
        pass
    line = f"{model}, {_widest(flags)}, {os.cpu_count()} cores"
    try:
        from numpy.core._multiarray_umath import __cpu_features__
        numpy_simd = _widest({name.lower() for name, on in __cpu_features__.items() if on})
        line += f"; numpy {numpy_simd}"
    except ImportError:
        pass
    try:
        import llvmlite.binding as llvm
        from numba.core import config
        llvm.initialize(), llvm.initialize_native_target()
        cpu = config.CPU_NAME or llvm.get_host_cpu_name()
        features = config.CPU_FEATURES or llvm.get_host_cpu_features().flatten()
        numba_simd = _widest({f[1:].replace(".", "_") for f in features.split(",")
                              if f.startswith("+")})
        line += f", numba {numba_simd} ({cpu})"
    except ImportError:
        pass
    return line


def sharpen_timers():
    """1 us timer slack for this thread, so sleeps end when asked (Linux)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(29, 1000, 0, 0, 0)  # PR_SET_TIMERSLACK
    except (OSError, AttributeError):
        pass
