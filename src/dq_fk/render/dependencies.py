"""What a render needs installed: ``PROGRAMS`` and ``ROS_PACKAGES`` with the
Debian package of each, ``missing_programs`` (what this machine lacks) and
``missing_message`` (one line saying what to install)."""

import os
import shutil
import subprocess
import sys

# What the render needs, with the Debian package that brings it.
PROGRAMS = (("Xvfb", "xvfb"), ("rviz", "rviz"), ("roslaunch", "python3-roslaunch"),
            ("rosmaster", "python3-rosmaster"), ("rosrun", "rosbash"),
            ("rospack", "rospack-tools"))
ROS_PACKAGES = (("lirl15", None), ("rviz", "rviz"),
                ("joint_state_publisher", "joint-state-publisher"))
CHECK_TIMEOUT = 60.0              # s for one `rospack find` or interpreter check


def missing_programs(video="gif", environ=None):
    """``[(what, Debian package or None)]`` of what a render needs and lacks."""
    environ = os.environ if environ is None else environ
    path = environ.get("PATH", os.defpath)
    missing = [(name, package) for name, package in PROGRAMS
               if shutil.which(name, path=path) is None]
    if video == "mp4" and shutil.which("ffmpeg", path=path) is None:
        missing.append(("ffmpeg (for --video mp4)", "ffmpeg"))
    try:
        from PIL import features
        if not features.check("xcb"):
            missing.append(("Pillow with XCB screenshots", "python3-pil"))
    except ImportError:
        missing.append(("Pillow (python module PIL)", "python3-pil"))
    # RViz is told what to load by a rospy child run with this interpreter.
    if not _runs([sys.executable, "-c", "import rospy"], environ):
        missing.append((f"rospy for {sys.executable} (run dq-fk with "
                        f".ws/venv/bin/python or /usr/bin/python3)", "python3-rospy"))
    if shutil.which("rospack", path=path) is not None:
        for package, debian in ROS_PACKAGES:
            if not _runs(["rospack", "find", package], environ):
                missing.append((f"ROS package {package}", debian))
    return missing


def _runs(argv, environ):
    try:
        return subprocess.run(argv, env=environ, stdin=subprocess.DEVNULL,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              timeout=CHECK_TIMEOUT).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


def missing_message(missing):
    """One line: what is missing, and the apt-get line that installs it."""
    what = ", ".join(f"{name} (Debian package {package})" if package else
                     (f"{name} (source .ws/catkin/devel/setup.bash after ./run setup)"
                      if "lirl15" in name else name)
                     for name, package in missing)
    packages = sorted({package for _, package in missing if package})
    hint = (f"; install with: apt-get install {' '.join(packages)} "
            f"(./run setup installs them)" if packages else "")
    return f"cannot render, not installed: {what}{hint}"
