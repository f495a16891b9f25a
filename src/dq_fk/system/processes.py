"""Child processes that are stopped with everything they started: the one
process helper of the render, the benchmarks (bench/) and the tests.

``Children`` starts programs each in a session of its own (so a Ctrl-C at
the terminal reaches only this process, which then stops them in order),
with their output in a log file each (or a pipe the caller reads), and
stops them with SIGINT, then SIGTERM, then SIGKILL, together with every
process below them. While a ``Children`` is open this process is a child
subreaper (Linux ``PR_SET_CHILD_SUBREAPER``): a process that a child started
and orphaned, as roslaunch's nodes are when roslaunch dies (each runs in a
session of its own), is handed to this process instead of init, so
``close`` still finds and stops it. Each child
also gets SIGTERM if this process dies without cleaning up
(``PR_SET_PDEATHSIG``). Processes are told apart by pid and start time, so a
reused pid is never signalled; the process table comes from ``proc``.
"""

import contextlib
import ctypes
import os
import signal
import subprocess
import time

from .proc import descendants, process_table, still_alive

STOP_GRACE = 4.0                  # s between SIGINT, SIGTERM and SIGKILL

_PR_SET_PDEATHSIG = 1
_PR_SET_CHILD_SUBREAPER = 36


def _load_libc():
    try:
        return ctypes.CDLL(None, use_errno=True)
    except OSError:
        return None


# Loaded here, in the parent: the child between fork and exec then only
# calls prctl, and loads nothing while another thread may hold a lock.
_LIBC = _load_libc()


def die_with_parent():
    """In a child before exec: SIGTERM when the parent dies.

    (Linux sends it when the thread that started the child ends: start
    children from a thread that lives as long as they should.)"""
    if _LIBC is not None:
        _LIBC.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)


def _set_subreaper(on):
    return _LIBC is not None and _LIBC.prctl(_PR_SET_CHILD_SUBREAPER, int(on), 0, 0, 0) == 0


def _signal_each(pids, signum):
    for pid in pids:
        with contextlib.suppress(OSError):
            os.kill(pid, signum)


@contextlib.contextmanager
def _signals_blocked():
    """Ctrl-C and SIGTERM wait until the block ends (so clean-up finishes)."""
    signals = {signal.SIGINT, signal.SIGTERM, signal.SIGHUP}
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, signals)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


class Children:
    """Child processes, each in its own session, stopped with all they started.

    ``env`` is the environment of every child unless ``start`` is given
    another; ``grace`` the seconds each of SIGINT and SIGTERM is given to
    work. While it is open this process is a child subreaper: a process that
    one of the children started and then orphaned (roslaunch's nodes each
    run in a session of their own) becomes a child of this one, so ``close``
    still finds it. Also a context manager: leaving the block closes it.
    """

    def __init__(self, log_dir, env=None, grace=STOP_GRACE):
        self.log_dir = str(log_dir)
        self.env = env
        self.grace = grace
        self.running = []                 # (name, Popen), oldest first
        self._before = set(descendants(os.getpid()))
        self._subreaper = _set_subreaper(True)
        self._seen = {}                   # pid -> start time of each descendant seen

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def start(self, name, argv, env=None, pass_fds=(), pipe=False):
        """Start ``argv``; its output goes to ``<log_dir>/<name>.log``, or
        with ``pipe`` to ``process.stdout`` (text, stderr included).
        OSError if it cannot be started."""
        log_path = None if pipe else os.path.join(self.log_dir, f"{name}.log")
        env = self.env if env is None else env
        with (contextlib.nullcontext(subprocess.PIPE) if pipe
              else open(log_path, "ab")) as output:
            process = subprocess.Popen(
                argv, env=env, stdin=subprocess.DEVNULL, stdout=output,
                stderr=subprocess.STDOUT, text=pipe, start_new_session=True,
                pass_fds=pass_fds, preexec_fn=die_with_parent)
        process.name = name
        process.log_path = log_path
        self.running.append((name, process))
        return process

    def remember(self):
        """Note every process below the children now (to stop them even if
        their parent dies first)."""
        table = process_table()
        for _, process in self.running:
            self._seen.update(descendants(process.pid, table))

    def stop(self, process, grace=None):
        """SIGINT to the process and everything below it, then SIGTERM, then SIGKILL."""
        grace = self.grace if grace is None else grace
        tree = descendants(process.pid)
        for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            targets = set(still_alive(tree))
            if process.poll() is None:
                targets.add(process.pid)
            if not targets:
                break
            _signal_each(targets, signum)
            deadline = time.monotonic() + grace
            while time.monotonic() < deadline:
                self._reap()
                if process.poll() is not None and not still_alive(tree):
                    break
                time.sleep(0.05)
        with contextlib.suppress(subprocess.TimeoutExpired):
            process.wait(timeout=grace)
        self.running = [(n, p) for n, p in self.running if p is not process]

    def kill(self, process):
        """SIGKILL the process and everything below it, now."""
        tree = descendants(process.pid)
        _signal_each(list(tree) + ([process.pid] if process.poll() is None else []),
                     signal.SIGKILL)
        self.stop(process, grace=1.0)

    def close(self):
        """Stop everything, newest first, then whatever they left behind."""
        with _signals_blocked():
            try:
                for _, process in reversed(list(self.running)):
                    self.stop(process)
                # Orphans handed to this process (the subreaper), and what
                # was seen below the children.
                me = os.getpid()
                strays = {pid: start for pid, (parent, start, state)
                          in process_table().items()
                          if parent == me and state != "Z" and pid not in self._before}
                for pid in list(strays):
                    strays.update(descendants(pid))
                strays.update(still_alive(self._seen))
                for signum in (signal.SIGTERM, signal.SIGKILL):
                    strays = still_alive(strays)
                    if not strays:
                        break
                    _signal_each(strays, signum)
                    deadline = time.monotonic() + self.grace
                    while still_alive(strays) and time.monotonic() < deadline:
                        self._reap()
                        time.sleep(0.05)
                self._reap()
            finally:
                if self._subreaper:
                    _set_subreaper(False)
                    self._subreaper = False

    def _reap(self):
        """Collect the exit status of orphans handed to this process."""
        ours = {p.pid for _, p in self.running}
        me = os.getpid()
        for pid, (parent, _, state) in process_table().items():
            if parent == me and state == "Z" and pid not in ours and pid not in self._before:
                with contextlib.suppress(ChildProcessError, OSError):
                    os.waitpid(pid, os.WNOHANG)


def log_tail(path, lines=6, separator=" | "):
    """The last ``lines`` non-empty lines of a log, each with its white space
    squeezed, joined by ``separator`` (by default: one line for a message)."""
    try:
        with open(path, "rb") as stream:
            text = stream.read()[-8000:].decode("utf-8", "replace")
    except OSError:
        return ""
    kept = [" ".join(line.split()) for line in text.splitlines() if line.strip()]
    return separator.join(kept[-lines:])
