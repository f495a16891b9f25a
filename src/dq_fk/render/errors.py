"""How a render ends early, and with which exit status.

``RenderError``: the render could not go on, said in one line. ``Stopped``:
a signal stopped it. ``signals_stop_the_render`` is the guard under which
SIGINT, SIGTERM and SIGHUP raise ``Stopped`` in the main thread, so that
every ``with`` block on the way out (the scene's processes, the temporary
files) is left in order. ``exit_status`` gives ``dq-fk render``'s status.
"""

import contextlib
import signal

EXIT_FAILED = 1                   # `dq-fk render` besides 0 and 2 (bad input)
EXIT_SIGNAL_BASE = 128            # + the signal's number, as a shell reports it


class RenderError(Exception):
    """The render could not go on; the message says why, in one line."""


class Stopped(RenderError):
    """A signal (Ctrl-C, SIGTERM, SIGHUP) stopped the render."""

    def __init__(self, signum):
        self.signum = signum
        super().__init__(f"stopped by {signal.Signals(signum).name}")


class signals_stop_the_render:
    """While active, SIGINT, SIGTERM and SIGHUP raise ``Stopped``."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)

    def __enter__(self):
        self.previous = {}
        for signum in self.SIGNALS:
            with contextlib.suppress(ValueError, OSError):   # not the main thread
                self.previous[signum] = signal.signal(signum, self._raise)
        return self

    @staticmethod
    def _raise(signum, _frame):
        raise Stopped(signum)

    def __exit__(self, *exc):
        for signum, handler in self.previous.items():
            signal.signal(signum, handler)
        return False


def exit_status(error):
    """128 + the signal for ``Stopped``, else 1 (for ``dq-fk render``)."""
    if isinstance(error, Stopped):
        return EXIT_SIGNAL_BASE + error.signum
    return EXIT_FAILED
