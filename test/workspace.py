"""The catkin workspace that tests run ROS commands in, as a user's shell has it.

``devel_space()`` is the devel space of the workspace already sourced (first
on CMAKE_PREFIX_PATH with a setup.bash), else the one ``./run`` builds;
``sourced_environment()`` is the environment of a shell that sourced its
setup.bash, as the docs tell a user to.
"""

import functools
import os
import shlex
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEADLINE = 60.0             # s for sourcing


def devel_space():
    """The devel space of the sourced workspace (first on CMAKE_PREFIX_PATH
    with a setup.bash), else the one ./run builds."""
    for prefix in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep):
        if prefix and os.path.isfile(os.path.join(prefix, "setup.bash")) and \
                os.path.isfile(os.path.join(prefix, ".catkin")):
            return prefix
    return os.path.join(ROOT, ".ws", "catkin", "devel")


@functools.lru_cache(maxsize=None)
def _sourced(setup):
    script = f"source {shlex.quote(setup)} && env -0"
    result = subprocess.run(["bash", "-c", script], capture_output=True, check=True,
                            stdin=subprocess.DEVNULL, timeout=DEADLINE)
    return tuple(item.split("=", 1) for item in result.stdout.decode().split("\0")
                 if "=" in item)


def sourced_environment():
    """``os.environ`` after ``source <devel>/setup.bash`` (a new dict), or
    None when the workspace is not built."""
    setup = os.path.join(devel_space(), "setup.bash")
    return dict(_sourced(setup)) if os.path.isfile(setup) else None
