"""What the pytest files that start ROS graphs of their own share: a ROS
master on a free loopback port with every process stopped at the end, a
wait with a deadline, and a node's pid."""

import contextlib
import os
import shutil
import subprocess
import sys
import time

import pytest

from dq_fk.system.ports import free_port
from dq_fk.system.processes import Children

DEADLINE = 60.0     # seconds to wait for any one thing


def wait_until(condition, what, deadline=DEADLINE, step=0.1):
    """``condition()``'s first true value; AssertionError after ``deadline`` s."""
    end = time.monotonic() + deadline
    while True:
        result = condition()
        if result:
            return result
        assert time.monotonic() < end, f"timed out after {deadline:g} s waiting for {what}"
        time.sleep(step)


@contextlib.contextmanager
def ros_master(log_dir, **extra_env):
    """``(env, Children)``: a roscore of its own; the environment points at it.

    Skips (a failure in CI) when the catkin workspace is not built.
    """
    if shutil.which("roslaunch") is None or subprocess.run(
            ["rospack", "find", "lirl15"], capture_output=True).returncode != 0:
        pytest.skip("needs the catkin workspace: run through ./run test")
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
               ROS_LOG_DIR=str(log_dir), PYTHONUNBUFFERED="1", **extra_env)
    env.pop("ROS_HOSTNAME", None)
    with Children(log_dir, env=env, grace=10.0) as children:
        children.start("roscore", ["roscore", "-p", str(port)])
        wait_until(lambda: subprocess.run(["rosparam", "list"], env=env,
                                          capture_output=True).returncode == 0, "the master")
        yield env, children


def node_pid(env, name):
    """The pid that node ``name`` reports, or None while it is not there."""
    code = ("import rosgraph, xmlrpc.client\n"
            "m = rosgraph.Master('/test')\n"
            f"print(xmlrpc.client.ServerProxy(m.lookupNode({name!r})).getPid('/test')[2])\n")
    result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                            text=True, timeout=DEADLINE)
    return int(result.stdout) if result.returncode == 0 else None


def log_text(path):
    with open(path, encoding="utf-8", errors="replace") as stream:
        return stream.read()
