"""A node stopped by SIGINT while it publishes ends, wherever the signal lands.

rospy runs its whole shutdown inside its SIGINT handler, on the main thread,
wherever the signal interrupted it. A node that publishes with a queue
(``queue_size``) takes a ``QueuedConnection``'s lock (a ``threading.Lock``,
not re-entrant) for every message it sends; a SIGINT that landed inside
made the shutdown take that lock again, on the same thread, and wait for
ever: the node stayed up with its XML-RPC server answering, and
test/ros/faults.py timed out "waiting for the player to end" once in two
runs on a slow machine. The window is a few microseconds a message, so here
each write holds the lock for ``HOLD`` s (rospy's own ``write_data`` with a
sleep inside its lock, patched into the node's process before the node's
script runs), so that nearly every SIGINT lands inside it. Each node must
then end within ``DEADLINE`` s, with exit status 0 and no traceback, every
time.
"""

import os
import signal
import subprocess
import sys
import textwrap

import pytest

from ros_graph import DEADLINE, log_text, node_pid, ros_master, wait_until

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
HOLD = 0.02
STOPS = 3          # SIGINTs, each to a new player

HOLDING_THE_LOCK = textwrap.dedent(f"""\
    import runpy, sys, time
    import rospy.impl.tcpros_pubsub as pubsub

    def write_data(self, data):            # rospy's, with a sleep in its lock
        with self._lock:
            time.sleep({HOLD})
            if self._error:
                error, self._error = self._error, None
                raise error
            self._queue.append(data)
            self._cond_data_available.notify()
        return True

    pubsub.QueuedConnection.write_data = write_data
    script = sys.argv.pop(1)
    runpy.run_path(script, run_name="__main__")
    """)


@pytest.fixture(scope="module")
def ros(tmp_path_factory):
    with ros_master(tmp_path_factory.mktemp("node_signals")) as (env, children):
        subprocess.run(["rosparam", "set", "-t", URDF, "/robot_description"], env=env,
                       check=True, capture_output=True, timeout=DEADLINE)
        children.start("listener", ["rostopic", "echo", "/joint_states"])
        yield env, children


def test_the_player_ends_on_sigint_while_it_holds_a_publishing_lock(ros, tmp_path):
    env, children = ros
    wrapper = tmp_path / "holding_the_lock.py"
    wrapper.write_text(HOLDING_THE_LOCK)
    script = os.path.join(ROOT, "scripts", "trajectory_player")
    heard = os.path.join(children.log_dir, "listener.log")
    for stop in range(STOPS):
        before = len(log_text(heard))
        player = children.start(f"player_{stop}", [
            sys.executable, str(wrapper), script, "__name:=trajectory_player",
            "_trajectory:=config/trajectories/circle.yaml", "_loop:=true"])
        pid = wait_until(lambda: node_pid(env, "/trajectory_player"), "the player")
        assert pid == player.pid
        wait_until(lambda: "position:" in log_text(heard)[before:],
                   "the player's joint states")
        player.send_signal(signal.SIGINT)
        try:
            code = player.wait(DEADLINE)
        except subprocess.TimeoutExpired:
            pytest.fail(f"SIGINT {stop + 1}: the player did not end within {DEADLINE:g} s")
        output = log_text(player.log_path)
        assert code == 0 and "Traceback" not in output, (code, output)
