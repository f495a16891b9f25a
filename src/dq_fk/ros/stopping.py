"""How the nodes stop: rospy's shutdown beside the main thread, and the
main thread's publishing ended before the topics close.

rospy's own stop-signal handler runs the whole shutdown inside the handler,
on the main thread, wherever the signal interrupted it: inside a publish,
that is with a ``QueuedConnection``'s lock held (a ``threading.Lock``),
which the shutdown then takes again and waits for ever; the node stays up
with its XML-RPC server answering (test/test_node_signals.py). So the nodes
start rospy without its handlers and ``shut_down_beside`` runs the shutdown
on a thread of its own. The main thread then goes on while the topics
close, and ``Publishing`` keeps it from sending a last message to some
subscribers and not to others.
"""

import signal
import threading

import rospy

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def shut_down_beside(signum, _frame):
    """A stop signal's handler: ``rospy.signal_shutdown`` on a new thread
    (not a daemon: the process waits for it to finish)."""
    threading.Thread(target=rospy.signal_shutdown, args=(f"signal-{signum}",),
                     name="shutdown").start()


def handle_stop_signals():
    """Before ``rospy.init_node(..., disable_signals=True)``."""
    for signum in STOP_SIGNALS:
        signal.signal(signum, shut_down_beside)


class Publishing:
    """The main loop's publishing, ended before rospy's shutdown closes the topics.

    ``with publishing as open:`` holds the lock for one round of publishing;
    ``open`` is False once the shutdown has begun. rospy runs its
    ``on_shutdown`` hooks before it closes the topics, whichever way the
    shutdown came (a signal, ``rosnode kill``); this one waits for the
    round under way.
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._open = True
        rospy.on_shutdown(self._close)

    def _close(self):
        with self._lock:
            self._open = False

    def __enter__(self):
        self._lock.acquire()
        return self._open

    def __exit__(self, *exc):
        self._lock.release()
        return False
