"""``Scene``: RViz drawing the robot on a virtual display, as child processes.

Nothing here imports rospy. Every ROS and X program runs as a child process
that the scene starts, watches and stops (``system.processes.Children``):

* ``Xvfb`` on a display number of its own (found free at start, never a
  fixed one), software OpenGL (``LIBGL_ALWAYS_SOFTWARE=1``);
* ``rosmaster`` on a free port of 127.0.0.1, checked to be the one the
  scene started (its pid over XML-RPC), so two renders at once never share a
  master;
* ``roslaunch lirl15 render.launch``: robot_description, the dual quaternion
  transform publisher with its end-effector marker, and RViz full screen
  (so the render panel is the whole screen: ``size`` pixels, nothing else);
* ``joint_state_publisher`` holding a fixed configuration, or
  ``trajectory_player`` playing a trajectory once;
* ``python -m dq_fk.ros.rviz_load_config``, which makes RViz load another
  configuration (a link trail must be switched on only once the arm stands
  where it starts, or it would begin at the origin).

Screenshots come from Pillow's ``ImageGrab`` on the virtual display.
Leaving the ``with`` block, by return, exception, Ctrl-C or SIGTERM, stops
every process that was started, the nodes roslaunch started in their own
sessions included.
"""

import os
import random
import select
import shutil
import sys
import tempfile
import time
import xmlrpc.client

from ..system.ports import free_port
from ..system.processes import Children, log_tail
from .errors import RenderError, Stopped
from .launch_log import launch_failure
from .ros_master import MasterClient
from .rviz_config import DEFAULT_SIZE, background_colour, write_rviz_config
from .screenshots import same_picture, share_of_colour

STARTUP_TIMEOUT = 60.0            # s for RViz to draw its first frame
SCENE_TIMEOUT = 30.0              # s for a new configuration to be drawn
LOAD_TIMEOUT = 20.0               # s for RViz to answer a load request
STEADY = 0.4                      # s a picture must stay the same to count as drawn
POLL = 0.1                        # s between screenshots while waiting
RVIZ_ATTEMPTS = 2                 # RViz is started this often before giving up
LOAD_SERVICE = "/rviz/load_config_discarding_changes"
# The folder that holds the dq_fk package, for the Python children.
PACKAGE_PARENT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


class Scene:
    """Xvfb, a ROS master, render.launch (RViz full screen) and the joint driver.

    ``config`` is a parsed ``.rviz`` file; ``size`` the screen and RViz
    window in pixels. Use as a context manager; ``start()`` brings RViz up
    (``RVIZ_ATTEMPTS`` tries), ``hold()`` shows a fixed configuration,
    ``play()`` a trajectory, ``grab()`` takes a screenshot.
    """

    def __init__(self, config, size=DEFAULT_SIZE, model=None, dh=None,
                 marker_rate=30.0, anti_aliasing=True, progress=None,
                 work_dir=None, extra_env=None):
        self.config = config
        self.size = tuple(int(v) for v in size)
        self.model, self.dh = model, dh
        self.marker_rate = float(marker_rate)
        self.anti_aliasing = anti_aliasing
        self.progress = progress or (lambda text: None)
        self.extra_env = dict(extra_env or {})
        self._own_dir = work_dir is None
        self.work_dir = work_dir or tempfile.mkdtemp(prefix="dq-fk-render-")
        self.log_dir = os.path.join(self.work_dir, "logs")
        os.makedirs(self.log_dir, exist_ok=True)
        self.children = None
        self.display = None
        self.master = None
        self.launch = None
        self.driver = None
        self.background = background_colour(config)
        self.failed = False

    @property
    def master_uri(self):
        return self.master.uri if self.master else None

    # -- context manager
    def __enter__(self):
        self.children = Children(self.log_dir)
        return self

    def __exit__(self, kind, error, trace):
        # Logs stay for a failure, not for a stop asked for.
        self.failed = kind is not None and not issubclass(kind, (Stopped, KeyboardInterrupt))
        self.close()
        return False

    def close(self):
        if self.children is not None:
            self.children.close()
            self.children = None
        if self._own_dir and not self.failed:
            shutil.rmtree(self.work_dir, ignore_errors=True)

    def _start(self, name, argv, pass_fds=(), env=None):
        try:
            return self.children.start(name, argv, env or self.env(), pass_fds=pass_fds)
        except OSError as error:
            raise RenderError(f"cannot start {argv[0]}: {error.strerror}") from None

    # -- environment of the children
    def env(self):
        env = dict(os.environ)
        for name in ("ROS_HOSTNAME", "WAYLAND_DISPLAY", "SESSION_MANAGER"):
            env.pop(name, None)
        env.update({"ROS_IP": "127.0.0.1", "LIBGL_ALWAYS_SOFTWARE": "1",
                    "QT_QPA_PLATFORM": "xcb", "ROS_LOG_DIR": self.log_dir,
                    "XDG_RUNTIME_DIR": self.work_dir, "PYTHONUNBUFFERED": "1"})
        if self.display:
            env["DISPLAY"] = self.display
        if self.master:
            env["ROS_MASTER_URI"] = self.master.uri
        env.update(self.extra_env)
        return env

    # -- start-up
    def start(self, timeout=STARTUP_TIMEOUT):
        self.start_display()
        self.start_master()
        for attempt in range(1, RVIZ_ATTEMPTS + 1):
            try:
                self.start_rviz(timeout)
                return
            except RenderError as error:
                if attempt == RVIZ_ATTEMPTS or isinstance(error, Stopped):
                    raise
                self.progress(f"{error}; starting RViz again")
                if self.launch is not None:
                    self.children.stop(self.launch)
                    self.launch = None

    def start_display(self, attempts=8):
        width, height = self.size
        for _ in range(attempts):
            number = random.randrange(200, 1000)
            if os.path.exists(f"/tmp/.X{number}-lock") or \
                    os.path.exists(f"/tmp/.X11-unix/X{number}"):
                continue
            # Xvfb writes its display number to -displayfd once it serves.
            read_end, write_end = os.pipe()
            try:
                process = self._start(
                    "xvfb", ["Xvfb", f":{number}", "-displayfd", str(write_end),
                             "-screen", "0", f"{width}x{height}x24", "-nolisten", "tcp",
                             "-noreset"], pass_fds=(write_end,))
            finally:
                os.close(write_end)
            try:
                answer = _read_line(read_end, process, 15.0)
            finally:
                os.close(read_end)
            if answer.strip() == str(number):
                self.display = f":{number}"
                self.progress(f"virtual display {self.display} ({width}x{height}, "
                              f"software OpenGL)")
                return
            self.children.stop(process)
            if "already" not in log_tail(process.log_path, 20).lower():
                raise RenderError(f"Xvfb did not start: "
                                  f"{log_tail(process.log_path) or 'no output'}")
        raise RenderError("Xvfb did not start: no free display number found")

    def start_master(self, attempts=5):
        for _ in range(attempts):
            port = free_port()
            master = MasterClient(f"http://127.0.0.1:{port}/")
            process = self._start("rosmaster", ["rosmaster", "--core", "-p", str(port),
                                                "-w", "3"])
            deadline = time.monotonic() + 20.0
            while time.monotonic() < deadline and process.poll() is None:
                try:
                    if master.pid() == process.pid:
                        self.master = master
                        return
                    break                    # someone else's master on that port
                except (OSError, xmlrpc.client.Error):
                    time.sleep(0.1)
            self.children.stop(process)
        raise RenderError("could not start a ROS master of its own on 127.0.0.1")

    def start_rviz(self, timeout):
        folder = os.path.join(self.work_dir, "config")
        os.makedirs(folder, exist_ok=True)
        config_path = os.path.join(folder, "render.rviz")
        write_rviz_config(self.config, config_path)
        argv = ["roslaunch", "lirl15", "render.launch",
                f"rvizconfig:={config_path}", f"marker_rate:={self.marker_rate:g}",
                "rviz_args:=" + ("" if self.anti_aliasing else "--disable-anti-aliasing")]
        if self.model:
            argv.append(f"model:={os.path.abspath(self.model)}")
        if self.dh:
            argv += ["mode:=dh", f"dh:={os.path.abspath(self.dh)}"]
        elif self.dh is not None:   # '' asks for URDF mode
            argv.append("mode:=urdf")
        self.progress("starting RViz (roslaunch lirl15 render.launch)")
        self.launch = self._start("roslaunch", argv)
        self.wait_for(lambda image: share_of_colour(image, self.background) > 0.2,
                      timeout, "RViz to draw its first frame", steady=0.0)

    def load_config(self, config, timeout=LOAD_TIMEOUT):
        """Make RViz load another configuration (its displays are made anew)."""
        path = os.path.join(self.work_dir, "config", f"loaded_{time.monotonic_ns()}.rviz")
        write_rviz_config(config, path)
        env = self.env()        # this interpreter, this dq_fk: the child's module is ours
        env["PYTHONPATH"] = os.pathsep.join(
            [PACKAGE_PARENT] + [p for p in [env.get("PYTHONPATH")] if p])
        caller = self._start("load_config", [sys.executable, "-m", "dq_fk.ros.rviz_load_config",
                                             LOAD_SERVICE, path, f"{timeout:g}"], env=env)
        deadline = time.monotonic() + timeout + 10.0     # the child's own start-up
        while caller.poll() is None:
            self.check_running()
            if time.monotonic() > deadline:
                self.children.stop(caller)
                raise RenderError(f"RViz did not answer {LOAD_SERVICE} within "
                                  f"{timeout:g} s")
            time.sleep(0.05)
        self.children.stop(caller)                       # (it has exited)
        if caller.returncode != 0:
            raise RenderError(f"RViz did not load {path}: "
                              f"{log_tail(caller.log_path, 1) or 'no output'}")
        self.config = config

    # -- the joints
    def stop_driver(self):
        if self.driver is not None:
            self.children.stop(self.driver)
            self.driver = None

    def hold(self, joint_names, positions):
        """Publish one configuration (joint_state_publisher) until the next call."""
        self.stop_driver()
        self.master.set_param("/hold_configuration/zeros",
                              {n: float(v) for n, v in zip(joint_names, positions)})
        self.master.set_param("/hold_configuration/rate", 20)
        self.driver = self._start(
            "hold_configuration", ["rosrun", "joint_state_publisher",
                                   "joint_state_publisher", "__name:=hold_configuration"])
        self.children.remember()

    def play(self, trajectory_path, rate=100.0, obstacles=""):
        """Start trajectory_player on a file, once; returns its process.

        The held configuration stays on until the player is registered (its
        first point is that configuration), so RViz never goes without joint
        states while the player starts; then the holder is killed at once.
        With ``obstacles`` (a scene file) the player verifies the trajectory
        in it and draws its planned path, coloured, and plays it whatever it
        finds; the SRDF is the one beside the model, if there is one.
        """
        self.master.set_param("/trajectory_player/trajectory",
                              os.path.abspath(trajectory_path))
        self.master.set_param("/trajectory_player/loop", False)
        self.master.set_param("/trajectory_player/rate", float(rate))
        if obstacles:
            self.master.set_param("/trajectory_player/scene", os.path.abspath(obstacles))
            self.master.set_param("/trajectory_player/allow_violations", True)
            srdf = os.path.splitext(self.model)[0] + ".srdf"
            if os.path.isfile(srdf):
                self.master.set_param("/trajectory_player/srdf", srdf)
        holder = self.driver
        self.driver = self._start(
            "trajectory_player", ["rosrun", "lirl15", "trajectory_player",
                                  "__name:=trajectory_player"])
        self.children.remember()
        if holder is not None:
            deadline = time.monotonic() + SCENE_TIMEOUT
            while not self.master.publishes("/joint_states", "/trajectory_player"):
                self.check_running()
                if self.driver.poll() is not None or time.monotonic() > deadline:
                    break
                time.sleep(0.05)
            self.children.kill(holder)
        return self.driver

    # -- pictures
    def grab(self):
        from PIL import ImageGrab
        self.check_running()
        try:
            image = ImageGrab.grab(xdisplay=self.display)
        except OSError as error:
            raise RenderError(f"cannot take a screenshot of {self.display}: {error}") from None
        if image.size != self.size:
            image = image.crop((0, 0) + self.size)
        return image.convert("RGB")

    def check_running(self):
        """RenderError if roslaunch (so RViz, which it requires) has stopped."""
        if self.children is not None:
            self.children.remember()
        if self.launch is not None and self.launch.poll() is not None:
            raise RenderError(launch_failure(self.launch.log_path, self.launch.returncode))
        if self.driver is not None and self.driver.poll() not in (None, 0):
            raise RenderError(f"{self.driver.name} failed "
                              f"(exit {self.driver.returncode}): "
                              f"{log_tail(self.driver.log_path, 3)}")

    def wait_for(self, accept, timeout, what, steady=STEADY):
        """The first screenshot that ``accept`` takes and that stays the same
        for ``steady`` seconds; RenderError naming ``what`` after ``timeout``."""
        deadline = time.monotonic() + timeout
        candidate, since = None, None
        while True:
            image = self.grab()
            now = time.monotonic()
            if accept(image):
                if candidate is not None and same_picture(candidate, image):
                    if now - since >= steady:
                        return image
                else:
                    candidate, since = image, now
                    if steady <= 0:
                        return image
            else:
                candidate = None
            if now > deadline:
                raise RenderError(f"timed out after {timeout:g} s waiting for {what}")
            time.sleep(POLL)


def _read_line(fd, process, timeout):
    """What ``process`` writes to ``fd`` up to a newline, within ``timeout`` s."""
    deadline = time.monotonic() + timeout
    data = b""
    while time.monotonic() < deadline and not data.endswith(b"\n"):
        ready, _, _ = select.select([fd], [], [], 0.1)
        if ready:
            chunk = os.read(fd, 64)
            if not chunk:
                break
            data += chunk
        elif process.poll() is not None:
            break
    return data.decode("ascii", "replace")
