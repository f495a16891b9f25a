"""``respawning``: a node started again after a crash, never after a
configuration error, and stopped with its supervisor.

Each case runs a small program in a process of its own (``respawning``
exits the process it supervises from): its ``main`` notes each start in a
file, then does what the case needs. No ROS.
"""

import os
import signal
import subprocess
import sys
import textwrap
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEADLINE = 30.0

PROGRAM = textwrap.dedent("""\
    import os, signal, sys, time
    from dq_fk.ros.respawn import respawning

    STARTS = sys.argv[1]
    PLAN = sys.argv[2].split(",")      # what the n-th start does

    def main():
        with open(STARTS, "a") as stream:
            stream.write(f"{os.getpid()}\\n")
        with open(STARTS) as stream:
            n = len(stream.read().split())
        step = PLAN[min(n, len(PLAN)) - 1]
        if step == "kill":
            os.kill(os.getpid(), signal.SIGKILL)
        if step == "raise":
            raise RuntimeError("a bug")
        if step == "wait":
            time.sleep(60)
        return int(step)

    sys.exit(respawning(main, "the_node"))
    """)


def start(tmp_path, plan):
    starts = tmp_path / "starts"
    program = tmp_path / "program.py"
    program.write_text(PROGRAM)
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"))
    process = subprocess.Popen([sys.executable, str(program), str(starts), plan], env=env,
                               stderr=subprocess.PIPE, text=True, start_new_session=True)
    return process, starts


def finish(process):
    try:
        _, errors = process.communicate(timeout=DEADLINE)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    return process.returncode, errors


def started(starts):
    return starts.read_text().split() if starts.exists() else []


def test_a_configuration_error_stops_at_once(tmp_path):
    process, starts = start(tmp_path, "2")
    code, errors = finish(process)
    assert code == 2 and len(started(starts)) == 1
    assert "starting it again" not in errors


def test_a_clean_exit_stops_too(tmp_path):
    process, starts = start(tmp_path, "0")
    assert finish(process)[0] == 0 and len(started(starts)) == 1


def test_a_crash_is_started_again_until_the_node_stops(tmp_path):
    process, starts = start(tmp_path, "kill,raise,2")
    code, errors = finish(process)
    assert code == 2
    pids = started(starts)
    assert len(pids) == 3 and len(set(pids)) == 3
    assert "the_node: died (SIGKILL); starting it again in 0.5 s" in errors
    assert "the_node: died (exit status 1); starting it again in 1 s" in errors
    assert "RuntimeError: a bug" in errors      # the crash's own traceback


def test_the_delay_grows_while_the_node_keeps_dying_at_once(tmp_path):
    process, starts = start(tmp_path, "kill,kill,kill,kill,0")
    t0 = time.monotonic()
    code, errors = finish(process)
    assert code == 0 and len(started(starts)) == 5
    delays = [line.rsplit(" in ", 1)[1] for line in errors.splitlines() if "again" in line]
    assert delays == ["0.5 s", "1 s", "2 s", "4 s"]
    assert time.monotonic() - t0 >= 7.5


def test_a_stop_reaches_the_node_and_ends_the_supervisor(tmp_path):
    process, starts = start(tmp_path, "wait")
    end = time.monotonic() + DEADLINE
    while not started(starts):
        assert time.monotonic() < end, "the node did not start"
        time.sleep(0.05)
    (child,) = started(starts)
    process.send_signal(signal.SIGTERM)   # to the supervisor alone
    code, errors = finish(process)
    assert code != 0 and "starting it again" not in errors
    assert not os.path.exists(f"/proc/{child}") or \
        open(f"/proc/{child}/stat").read().split()[2] == "Z"
    assert len(started(starts)) == 1
