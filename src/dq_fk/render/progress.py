"""``Progress``: what ``dq-fk render`` is doing, one line at a time on
stderr; on a terminal the recording line is updated in place."""

import sys
import time

QUIET_PERIOD = 2.0                # s between repeated lines when not on a terminal


class Progress:
    """Progress lines on stderr; on a terminal the recording line updates in place."""

    def __init__(self, stream=None, prefix="dq-fk render: "):
        self.stream = stream or sys.stderr
        self.prefix = prefix
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self._open_line = False
        self._last = 0.0

    def __call__(self, text):
        self.end_line()
        print(self.prefix + text, file=self.stream, flush=True)

    def update(self, text, force=False):
        """A line that replaces the last (terminal), or that is printed at
        most every ``QUIET_PERIOD`` seconds unless ``force`` (log file)."""
        now = time.monotonic()
        if self.tty:
            self.stream.write("\r\033[K" + self.prefix + text)
            self.stream.flush()
            self._open_line = True
        elif force or now - self._last >= QUIET_PERIOD:
            print(self.prefix + text, file=self.stream, flush=True)
            self._last = now

    def end_line(self):
        if self._open_line:
            self.stream.write("\n")
            self.stream.flush()
            self._open_line = False
