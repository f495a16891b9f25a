"""Why roslaunch stopped, read from its log: which required node died and
how (exit code or signal), in one line for a ``RenderError``."""

import contextlib
import os
import re
import signal

from ..system.processes import log_tail

# What the user knows the nodes of launch/render.launch as.
NODE_NAMES = {"rviz": "RViz",
              "dq_transform_publisher": "the transform publisher (dq_transform_publisher)"}
_ESCAPES = re.compile(r"\x1b\[[0-9;]*[A-Za-z]|\x1b\][^\x07]*\x07")   # colours, titles


def launch_failure(log_path, returncode):
    """One line saying why roslaunch (log at ``log_path``) stopped."""
    text = ""
    with contextlib.suppress(OSError):
        with open(log_path, "rb") as stream:
            text = stream.read().decode("utf-8", "replace")
    text = _ESCAPES.sub("", text)
    required = re.search(r"REQUIRED process \[([^\]]+)\] has died", text)
    died = re.search(r"process has died \[pid \d+, exit code (-?\d+), cmd (\S+)", text)
    if required or died:
        node = required.group(1).rsplit("-", 1)[0] if required else \
            os.path.basename(died.group(2))
        who = NODE_NAMES.get(node, node)
        how = ""
        if died:
            code = int(died.group(1))
            how = f" (exit code {code})"
            if code < 0:
                with contextlib.suppress(ValueError):
                    how = f" (killed by {signal.Signals(-code).name})"
        return f"{who} died{how}; roslaunch stopped"
    return f"roslaunch stopped (exit {returncode}): {log_tail(log_path)}"
