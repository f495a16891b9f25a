"""Starting a node again after a crash, but not after a configuration error.

roslaunch's ``respawn="true"`` starts a node again whatever ended it, so a
node that stops on a configuration error (a wrong ``dh:=`` path, a DH table
that disagrees with the URDF, ``print_rate:=abc``) came back once a second,
for ever, each time with the same error. So the launch files start the
transform publisher (and display.launch the trajectory player) with
``required="true"`` and ``--respawn``, with which its script runs the node
under ``respawning`` (``script``): the node runs in a child
process (a fork, before rospy is imported), and when the child

* exits with ``CONFIGURATION_ERROR`` (2: the node said why, in one line) or
  0 (a shutdown asked for through ROS: ``rosnode kill``, a node of the same
  name), this process exits with that status too, and roslaunch ends the
  launch (the node is required);
* is killed by SIGINT, SIGTERM or SIGHUP, or this process is (roslaunch
  stops a node's whole process group), the stop goes to the child and this
  process exits once it has;
* dies any other way (SIGKILL, SIGSEGV, an uncaught exception: a crash at
  run time), it is started again, after ``FIRST_DELAY`` s, doubled up to
  ``MAX_DELAY`` while it keeps dying within ``STEADY`` s of starting.

Nothing of rospy here: the child imports it fresh each time.
"""

import os
import signal
import sys
import time

CONFIGURATION_ERROR = 2
FIRST_DELAY = 0.5      # s before the first restart
MAX_DELAY = 30.0       # s, at most, between restarts of a node that keeps dying
STEADY = 10.0          # s: a child that ran this long resets the delay
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def script(main, name):
    """What a node's script runs: ``main()``, under ``respawning`` when the
    script was given ``--respawn`` (as the launch files give it)."""
    if "--respawn" in sys.argv:
        sys.argv.remove("--respawn")
        respawning(main, name)
    else:
        main()


def respawning(main, name):
    """Run ``main()`` (the node) in a child process, again after each crash.

    Returns ``main()``'s result in the child; in this process it never
    returns (it exits with the child's status).
    """
    state = {"child": None, "stop": None}

    def stop(signum, _frame):
        state["stop"] = signum
        if state["child"]:
            try:
                os.kill(state["child"], signum)
            except ProcessLookupError:   # (it has just ended)
                pass

    for signum in STOP_SIGNALS:
        signal.signal(signum, stop)
    delay = FIRST_DELAY
    while True:
        started = time.monotonic()
        pid = os.fork()
        if pid == 0:   # the child: the node, with the signals as if unsupervised
            signal.signal(signal.SIGINT, signal.default_int_handler)
            for signum in STOP_SIGNALS[1:]:
                signal.signal(signum, signal.SIG_DFL)
            return main()
        state["child"] = pid
        _, status = os.waitpid(pid, 0)   # (resumed after a signal: PEP 475)
        state["child"] = None
        code = os.waitstatus_to_exitcode(status)   # -N: killed by signal N
        if state["stop"] is not None or code in (0, CONFIGURATION_ERROR) or \
                -code in STOP_SIGNALS:
            sys.exit(code if code >= 0 else 128 - code)
        delay = FIRST_DELAY if time.monotonic() - started >= STEADY else delay
        how = f"exit status {code}" if code > 0 else _signal_name(-code)
        print(f"{name}: died ({how}); starting it again in {delay:g} s",
              file=sys.stderr, flush=True)
        end = time.monotonic() + delay
        while state["stop"] is None and time.monotonic() < end:
            time.sleep(0.05)
        if state["stop"] is not None:
            sys.exit(128 + state["stop"])
        delay = min(2 * delay, MAX_DELAY)


def _signal_name(signum):
    try:
        return signal.Signals(signum).name
    except ValueError:   # a real-time signal
        return f"signal {signum}"
