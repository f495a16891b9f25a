"""RViz without a screen: a virtual display, the display launch's nodes, pictures.

Nothing here imports rospy. Every ROS and X program runs as a child process
that this module starts, watches and stops:

* ``Xvfb`` on a display number of its own (found free at start, never a
  fixed one), software OpenGL (``LIBGL_ALWAYS_SOFTWARE=1``);
* ``rosmaster`` on a free port of 127.0.0.1, checked to be the one this
  module started (its pid over XML-RPC), so two renders at once never share a
  master;
* ``roslaunch lirl15 render.launch``: robot_description, the dual quaternion
  transform publisher with its end-effector marker, and RViz full screen
  (so the render panel is the whole screen: ``--size`` pixels, nothing else);
* ``joint_state_publisher`` holding a fixed configuration, or
  ``trajectory_player`` playing a trajectory once.

``Scene`` is that set of processes as a context manager; screenshots come
from Pillow's ``ImageGrab`` on the virtual display. Leaving the ``with``
block, by return, exception, Ctrl-C or SIGTERM, stops every process that
was started, the nodes roslaunch started in their own sessions included
(``processes.Children``). RViz is told to load another configuration over
TCPROS (``call_path_service``), since a link trail must be switched on only
once the arm stands where it starts.

``render`` is the ``dq-fk render`` command: the arm at the trajectory's
first configuration (the paper's Fig. 4), the whole trajectory played once
and recorded as an animated GIF or MP4, and the end-effector trail at the
end (Fig. 5). ``missing_programs`` says what is not installed.
"""

import contextlib
import os
import random
import re
import select
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import xmlrpc.client
from dataclasses import dataclass, replace

import numpy as np
import yaml

from ..algebra.errors import InputError
from ..system.processes import Children, die_with_parent, log_tail

# Exit statuses of `dq-fk render` besides 0 and 2 (bad input).
EXIT_FAILED = 1
EXIT_SIGNAL_BASE = 128

DEFAULT_SIZE = (640, 480)         # when the config has no Window Geometry
DEFAULT_FPS = 10
MAX_FPS = 30                      # RViz itself draws at 30 frames a second
MIN_SIZE, MAX_SIZE = (160, 120), (3840, 2160)
STARTUP_TIMEOUT = 60.0            # s for RViz to draw its first frame
SCENE_TIMEOUT = 30.0              # s for a new configuration to be drawn
STEADY = 0.4                      # s a picture must stay the same to count as drawn
POLL = 0.1                        # s between screenshots while waiting
HOLD_SECONDS = 0.5                # still frames kept at each end of the motion
RVIZ_ATTEMPTS = 2                 # RViz is started this often before giving up
RVIZ_TRAIL_LENGTH = 2.0           # m of a link trail that RViz keeps (its RibbonTrail)

# What the render needs, with the Debian package that brings it.
PROGRAMS = (("Xvfb", "xvfb"), ("rviz", "rviz"), ("roslaunch", "python3-roslaunch"),
            ("rosmaster", "python3-rosmaster"), ("rosrun", "rosbash"),
            ("rospack", "rospack-tools"))
ROS_PACKAGES = (("lirl15", None), ("rviz", "rviz"),
                ("joint_state_publisher", "joint-state-publisher"))

# Display names in rviz/render.rviz that options switch on and off.
TF_DISPLAY = "TF"
MARKER_DISPLAY = "EndEffectorMarker"
ROBOT_DISPLAY = "RobotModel"
TRAIL_LINK = "tool0"

class RenderError(Exception):
    """The render could not go on; the message says why, in one line."""


class Stopped(RenderError):
    """A signal (Ctrl-C, SIGTERM, SIGHUP) stopped the render."""

    def __init__(self, signum):
        self.signum = signum
        super().__init__(f"stopped by {signal.Signals(signum).name}")


# ---------------------------------------------------------------- the camera

@dataclass(frozen=True)
class OrbitView:
    """RViz's Orbit view: the camera at ``focal + distance * (cos(yaw)
    cos(pitch), sin(yaw) cos(pitch), sin(pitch))`` in the fixed frame,
    looking at ``focal`` with z up; ``fov`` is the vertical field of view."""

    distance: float = 3.6
    yaw: float = 0.75
    pitch: float = 0.45
    focal: tuple = (0.35, 0.0, 0.6)
    fov: float = 0.785398
    near_clip: float = 0.01

    @classmethod
    def from_config(cls, config):
        """The current view of a parsed ``.rviz`` file (it must be Orbit)."""
        view = (config.get("Visualization Manager") or {}).get("Views", {}).get("Current")
        if not isinstance(view, dict) or view.get("Class") != "rviz/Orbit":
            raise InputError("rviz config: Views.Current must be an rviz/Orbit view")
        focal = view.get("Focal Point") or {}
        try:
            return cls(distance=float(view["Distance"]), yaw=float(view["Yaw"]),
                       pitch=float(view["Pitch"]),
                       focal=(float(focal["X"]), float(focal["Y"]), float(focal["Z"])),
                       fov=float(view.get("Field of View", cls.fov)),
                       near_clip=float(view.get("Near Clip Distance", cls.near_clip)))
        except (KeyError, TypeError, ValueError) as error:
            raise InputError(f"rviz config: Views.Current: {error!r}") from None

    def check(self):
        if not (self.distance > 0 and np.isfinite(self.distance)):
            raise InputError(f"--distance: must be above 0, got {self.distance}")
        if not 0.01 <= self.fov <= 3.0:
            raise InputError(f"--fov: expected 0.01 to 3.0 rad, got {self.fov}")
        if not abs(self.pitch) < 0.5 * np.pi:
            raise InputError(f"--pitch: expected within +-pi/2 rad, got {self.pitch}")
        if not all(np.isfinite(v) for v in (self.yaw, *self.focal)):
            raise InputError("--yaw, --focal: must be finite")
        return self

    def write_into(self, config):
        view = config["Visualization Manager"]["Views"]["Current"]
        view["Distance"] = float(self.distance)
        view["Yaw"] = float(self.yaw)
        view["Pitch"] = float(self.pitch)
        view["Focal Point"] = {"X": float(self.focal[0]), "Y": float(self.focal[1]),
                               "Z": float(self.focal[2])}
        view["Field of View"] = float(self.fov)
        view["Near Clip Distance"] = float(self.near_clip)
        view["Target Frame"] = "<Fixed Frame>"


def replace_view(view, **changes):
    """``view`` with some of its fields changed (``focal`` a 3-tuple)."""
    return replace(view, **changes)


# ---------------------------------------------------------------- rviz configs

def load_rviz_config(path):
    try:
        with open(path, encoding="utf-8") as stream:
            config = yaml.safe_load(stream)
    except OSError as error:
        raise InputError(f"{path}: cannot read: {error.strerror}") from None
    except yaml.YAMLError as error:
        raise InputError(f"{path}: not an RViz config: {' '.join(str(error).split())}") from None
    if not isinstance(config, dict) or "Visualization Manager" not in config:
        raise InputError(f"{path}: not an RViz config (no 'Visualization Manager')")
    OrbitView.from_config(config)
    return config


def configure(config, view, size, displays=None, trail=None):
    """A copy of ``config`` with the camera, the window size, displays
    switched on or off by name (``{name: bool}``), and the tool trail."""
    config = yaml.safe_load(yaml.safe_dump(config))
    view.write_into(config)
    width, height = size
    geometry = config.setdefault("Window Geometry", {})
    geometry.update({"Width": int(width), "Height": int(height), "X": 0, "Y": 0,
                     "Hide Left Dock": True, "Hide Right Dock": True})
    manager = config["Visualization Manager"]
    for display in manager.get("Displays", []):
        name = display.get("Name")
        if displays and name in displays:
            display["Enabled"] = display["Value"] = bool(displays[name])
        if trail is not None and name == ROBOT_DISPLAY:
            links = display.setdefault("Links", {})
            links.setdefault(TRAIL_LINK, {"Alpha": 1, "Show Axes": False})
            links[TRAIL_LINK]["Show Trail"] = bool(trail)
    return config


def window_size(config):
    """(width, height) of a parsed ``.rviz`` file's Window Geometry."""
    geometry = config.get("Window Geometry") or {}
    try:
        return int(geometry["Width"]), int(geometry["Height"])
    except (KeyError, TypeError, ValueError):
        return DEFAULT_SIZE


def background_colour(config):
    text = config["Visualization Manager"].get("Global Options", {}).get(
        "Background Color", "48; 48; 48")
    return tuple(int(v) for v in str(text).split(";"))


def write_rviz_config(config, path):
    with open(path, "w", encoding="utf-8") as stream:
        yaml.safe_dump(config, stream, sort_keys=False, default_flow_style=False)


# ---------------------------------------------------------------- what is installed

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
    if shutil.which("rospack", path=path) is not None:
        for package, debian in ROS_PACKAGES:
            try:
                found = subprocess.run(["rospack", "find", package], env=environ,
                                       stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                       stderr=subprocess.DEVNULL, timeout=60).returncode == 0
            except (OSError, subprocess.TimeoutExpired):
                found = False
            if not found:
                missing.append((f"ROS package {package}", debian))
    return missing


def missing_message(missing):
    what = ", ".join(f"{name} (Debian package {package})" if package else
                     (f"{name} (source .ws/catkin/devel/setup.bash after ./run setup)"
                      if "lirl15" in name else name)
                     for name, package in missing)
    packages = sorted({package for _, package in missing if package})
    hint = (f"; install with: apt-get install {' '.join(packages)} "
            f"(./run setup installs them)" if packages else "")
    return f"cannot render, not installed: {what}{hint}"


def call_path_service(master_uri, service, path, timeout=20.0):
    """Call an ``rviz/SendFilePath`` service (``std_msgs/String path`` ->
    ``bool success``) over TCPROS, without rospy; returns ``success``.

    ROS's service protocol: look the service up at the master, connect,
    exchange connection headers (md5sum ``*`` accepts the server's type),
    send the request (uint32 length, then the serialized string), read the
    ok byte and the response (uint32 length, then one byte).
    """
    try:
        code, message, uri = xmlrpc.client.ServerProxy(master_uri).lookupService(
            "/dq_fk_render", service)
    except (OSError, xmlrpc.client.Error) as error:
        raise RenderError(f"the ROS master stopped answering: {error}") from None
    if code != 1:
        raise RenderError(f"{service}: {message}")
    host, _, port = uri[len("rosrpc://"):].rstrip("/").rpartition(":")

    def field(key, value):
        data = f"{key}={value}".encode()
        return struct.pack("<I", len(data)) + data

    header = (field("callerid", "/dq_fk_render") + field("service", service)
              + field("md5sum", "*"))
    data = os.fsencode(path)
    request = struct.pack("<I", len(data)) + data
    try:
        with socket.create_connection((host, int(port)), timeout=timeout) as link:
            link.sendall(struct.pack("<I", len(header)) + header)
            stream = link.makefile("rb")
            length, = struct.unpack("<I", _read_exactly(stream, 4))
            _read_exactly(stream, length)
            link.sendall(struct.pack("<I", len(request)) + request)
            ok = _read_exactly(stream, 1)
            length, = struct.unpack("<I", _read_exactly(stream, 4))
            response = _read_exactly(stream, length)
    except (OSError, ValueError, struct.error) as error:
        raise RenderError(f"{service}: call failed: {error}") from None
    if ok != b"\x01":
        raise RenderError(f"{service}: {response.decode('utf-8', 'replace')}")
    return response[:1] == b"\x01"


def _read_exactly(stream, count):
    data = stream.read(count)
    if len(data) != count:
        raise ValueError("connection closed")
    return data


def _free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


# ---------------------------------------------------------------- the scene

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
        self.master_uri = None
        self.launch = None
        self.driver = None
        self.background = background_colour(config)
        self.failed = False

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

    def _start(self, name, argv, env, pass_fds=()):
        try:
            return self.children.start(name, argv, env, pass_fds=pass_fds)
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
        if self.master_uri:
            env["ROS_MASTER_URI"] = self.master_uri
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
            read_end, write_end = os.pipe()
            try:
                process = self._start(
                    "xvfb", ["Xvfb", f":{number}", "-displayfd", str(write_end),
                             "-screen", "0", f"{width}x{height}x24", "-nolisten", "tcp",
                             "-noreset"], self.env(), pass_fds=(write_end,))
            finally:
                os.close(write_end)
            try:
                answer = self._read_line(read_end, process, 15.0)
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

    @staticmethod
    def _read_line(fd, process, timeout):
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

    def start_master(self, attempts=5):
        for _ in range(attempts):
            port = _free_port()
            uri = f"http://127.0.0.1:{port}/"
            process = self._start(
                "rosmaster", ["rosmaster", "--core", "-p", str(port), "-w", "3"],
                self.env())
            deadline = time.monotonic() + 20.0
            while time.monotonic() < deadline and process.poll() is None:
                try:
                    code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/dq_fk_render")
                    if code == 1 and pid == process.pid:
                        self.master_uri = uri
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
        if self.dh is not None:
            argv.append(f"dh:={os.path.abspath(self.dh) if self.dh else ''}")
        self.progress("starting RViz (roslaunch lirl15 render.launch)")
        self.launch = self._start("roslaunch", argv, self.env())
        self.wait_for(lambda image: self._share_of_background(image) > 0.2,
                      timeout, "RViz to draw its first frame", steady=0.0)

    def load_config(self, config):
        """Make RViz load another configuration (its displays are made anew)."""
        path = os.path.join(self.work_dir, "config", f"loaded_{time.monotonic_ns()}.rviz")
        write_rviz_config(config, path)
        if not call_path_service(self.master_uri, "/rviz/load_config_discarding_changes",
                                 path):
            raise RenderError(f"RViz did not load {path}")
        self.config = config

    # -- the joints
    def _set_param(self, name, value):
        try:
            code, message, _ = xmlrpc.client.ServerProxy(self.master_uri).setParam(
                "/dq_fk_render", name, value)
        except (OSError, xmlrpc.client.Error) as error:
            raise RenderError(f"the ROS master stopped answering: {error}") from None
        if code != 1:
            raise RenderError(f"cannot set {name}: {message}")

    def stop_driver(self):
        if self.driver is not None:
            self.children.stop(self.driver)
            self.driver = None

    def hold(self, joint_names, positions):
        """Publish one configuration (joint_state_publisher) until the next call."""
        self.stop_driver()
        self._set_param("/hold_configuration/zeros",
                        {n: float(v) for n, v in zip(joint_names, positions)})
        self._set_param("/hold_configuration/rate", 20)
        self.driver = self._start(
            "hold_configuration", ["rosrun", "joint_state_publisher",
                                   "joint_state_publisher", "__name:=hold_configuration"],
            self.env())
        self.children.remember()

    def play(self, trajectory_path, rate=100.0):
        """Start trajectory_player on a file, once; returns its process.

        The held configuration stays on until the player is registered (its
        first point is that configuration), so RViz never goes without joint
        states while the player starts; then the holder is killed at once.
        """
        self._set_param("/trajectory_player/trajectory", os.path.abspath(trajectory_path))
        self._set_param("/trajectory_player/loop", False)
        self._set_param("/trajectory_player/rate", float(rate))
        holder = self.driver
        self.driver = self._start(
            "trajectory_player", ["rosrun", "lirl15", "trajectory_player",
                                  "__name:=trajectory_player"], self.env())
        self.children.remember()
        if holder is not None:
            deadline = time.monotonic() + SCENE_TIMEOUT
            while not self._publishes("/joint_states", "/trajectory_player"):
                self.check_running()
                if self.driver.poll() is not None or time.monotonic() > deadline:
                    break
                time.sleep(0.05)
            self.children.kill(holder)
        return self.driver

    def _publishes(self, topic, node):
        try:
            code, _, (publishers, _, _) = xmlrpc.client.ServerProxy(
                self.master_uri).getSystemState("/dq_fk_render")
        except (OSError, xmlrpc.client.Error, ValueError) as error:
            raise RenderError(f"the ROS master stopped answering: {error}") from None
        return code == 1 and any(name == topic and node in nodes
                                 for name, nodes in publishers)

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
            raise RenderError(self._launch_failure())
        if self.driver is not None and self.driver.poll() not in (None, 0):
            raise RenderError(f"{self.driver.name} failed "
                              f"(exit {self.driver.returncode}): "
                              f"{log_tail(self.driver.log_path, 3)}")

    def _launch_failure(self):
        text = ""
        with contextlib.suppress(OSError):
            with open(self.launch.log_path, "rb") as stream:
                text = stream.read().decode("utf-8", "replace")
        text = re.sub(r"\x1b\[[0-9;]*[A-Za-z]|\x1b\][^\x07]*\x07", "", text)
        required = re.search(r"REQUIRED process \[([^\]]+)\] has died", text)
        died = re.search(r"process has died \[pid \d+, exit code (-?\d+), cmd (\S+)", text)
        if required or died:
            node = required.group(1).rsplit("-", 1)[0] if required else \
                os.path.basename(died.group(2))
            who = {"rviz": "RViz", "dq_transform_publisher":
                   "the transform publisher (dq_transform_publisher)"}.get(node, node)
            how = ""
            if died:
                code = int(died.group(1))
                how = f" (exit code {code})"
                if code < 0:
                    with contextlib.suppress(ValueError):
                        how = f" (killed by {signal.Signals(-code).name})"
            return f"{who} died{how}; roslaunch stopped"
        return (f"roslaunch stopped (exit {self.launch.returncode}): "
                f"{log_tail(self.launch.log_path)}")

    def _share_of_background(self, image):
        pixels = np.asarray(image)
        return float(np.mean(np.all(pixels == np.array(self.background, np.uint8),
                                    axis=-1)))

    def wait_for(self, accept, timeout, what, steady=STEADY):
        """The first screenshot that ``accept`` takes and that stays the same
        for ``steady`` seconds; RenderError naming ``what`` after ``timeout``."""
        deadline = time.monotonic() + timeout
        candidate, since = None, None
        while True:
            image = self.grab()
            now = time.monotonic()
            if accept(image):
                if candidate is not None and _same(candidate, image):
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


def _same(a, b):
    from PIL import ImageChops
    return ImageChops.difference(a, b).getbbox() is None


def robot_visible(image, minimum_share=0.002):
    """True when enough strongly coloured pixels (the arm's links) show."""
    pixels = np.asarray(image).astype(np.int16)
    spread = pixels.max(axis=-1) - pixels.min(axis=-1)
    return float(np.mean(spread > 80)) >= minimum_share


# ---------------------------------------------------------------- video files

def save_image(image, path):
    folder = os.path.dirname(os.path.abspath(path))
    handle, temporary = tempfile.mkstemp(prefix=".dq-fk-", suffix=".tmp", dir=folder)
    os.close(handle)
    try:
        image.save(temporary, format="PNG", optimize=True)
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise


def trim_still(frames, keep):
    """Drop still frames at both ends beyond ``keep`` of them."""
    def moving_from(sequence):
        for index in range(1, len(sequence)):
            if not _same(sequence[index - 1], sequence[index]):
                return index - 1
        return len(sequence) - 1
    if len(frames) < 3:
        return list(frames)
    start = max(0, moving_from(frames) - keep)
    end = len(frames) - max(0, moving_from(frames[::-1]) - keep)
    return list(frames[start:end]) if end - start >= 2 else list(frames)


def write_gif(frames, path, fps):
    """An animated GIF, one palette for every frame, played in a loop."""
    from PIL import Image
    samples = frames[:: max(1, len(frames) // 6)][:6]
    width, height = frames[0].size
    sheet = Image.new("RGB", (width, height * len(samples)))
    for index, frame in enumerate(samples):
        sheet.paste(frame, (0, height * index))
    palette = sheet.quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    indexed = [frame.quantize(palette=palette, dither=Image.Dither.NONE)
               for frame in frames]
    folder = os.path.dirname(os.path.abspath(path))
    handle, temporary = tempfile.mkstemp(prefix=".dq-fk-", suffix=".tmp", dir=folder)
    os.close(handle)
    try:
        indexed[0].save(temporary, format="GIF", save_all=True,
                        append_images=indexed[1:], duration=round(1000.0 / fps),
                        loop=0, optimize=False, disposal=1)
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise


def write_mp4(frames, path, fps):
    """An H.264 MP4 (yuv420p, plays in browsers) made by ffmpeg."""
    width, height = frames[0].size
    folder = os.path.dirname(os.path.abspath(path))
    handle, temporary = tempfile.mkstemp(prefix=".dq-fk-", suffix=".mp4", dir=folder)
    os.close(handle)
    log_path = temporary + ".log"
    argv = ["ffmpeg", "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo",
            "-pix_fmt", "rgb24", "-s", f"{width}x{height}", "-r", f"{fps:g}", "-i", "-",
            "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-movflags", "+faststart",
            temporary]
    try:
        with open(log_path, "ab") as log:
            encoder = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=log,
                                       stderr=subprocess.STDOUT, start_new_session=True,
                                       preexec_fn=die_with_parent)
            try:
                for frame in frames:
                    encoder.stdin.write(frame.tobytes())
                encoder.stdin.close()
                status = encoder.wait(timeout=300)
            except BaseException:
                encoder.kill()
                encoder.wait()
                raise
        if status != 0:
            raise RenderError(f"ffmpeg failed (exit {status}): {log_tail(log_path, 3)}")
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BrokenPipeError:
        raise RenderError(f"ffmpeg stopped early: {log_tail(log_path, 3)}") from None
    finally:
        for leftover in (temporary, log_path):
            with contextlib.suppress(OSError):
                os.unlink(leftover)


# ---------------------------------------------------------------- the command

@dataclass
class RenderJob:
    """What ``dq-fk render`` was asked for (paths already checked)."""

    trajectory: str
    output: str
    name: str
    model: str
    dh: str
    rvizconfig: str
    size: tuple = DEFAULT_SIZE
    fps: float = DEFAULT_FPS
    video: str = "gif"
    view: OrbitView = None
    timeout: float = STARTUP_TIMEOUT
    tf: bool = False
    anti_aliasing: bool = True


def check_output_folder(folder):
    """Make the folder if need be and prove it takes files; InputError if not."""
    try:
        os.makedirs(folder, exist_ok=True)
        handle, probe = tempfile.mkstemp(prefix=".dq-fk-probe-", dir=folder)
        os.close(handle)
        os.unlink(probe)
    except OSError as error:
        raise InputError(f"{folder}: cannot write to the output folder: "
                         f"{error.strerror}") from None


class _SignalsRaise:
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
        now = time.monotonic()
        if self.tty:
            self.stream.write("\r\033[K" + self.prefix + text)
            self.stream.flush()
            self._open_line = True
        elif force or now - self._last >= 2.0:
            print(self.prefix + text, file=self.stream, flush=True)
            self._last = now

    def end_line(self):
        if self._open_line:
            self.stream.write("\n")
            self.stream.flush()
            self._open_line = False


def render(job, progress=None):
    """Run the render; returns ``{kind: path}`` of the files written."""
    from ..kinematics.kinematic_tree import KinematicTree
    from ..kinematics.trajectory import JointTrajectory

    progress = progress or Progress()
    tree = KinematicTree.from_file(job.model, check_meshes=True)
    joints = [tree.joints_by_name[n] for n in tree.joint_names]
    trajectory = JointTrajectory.from_file(job.trajectory, joints)
    if job.dh:
        from ..description.dh_yaml import load_dh_table
        load_dh_table(job.dh)
    base = load_rviz_config(job.rvizconfig)
    view = (job.view or OrbitView.from_config(base)).check()
    # RViz starts without the trail: a link trail made before the first TF
    # would begin at the origin. The trail comes with a reload once the arm
    # is drawn at the first configuration.
    still = configure(base, view, job.size, {TF_DISPLAY: job.tf}, trail=False)
    trailing = configure(base, view, job.size, {TF_DISPLAY: job.tf}, trail=True)
    check_output_folder(job.output)
    missing = missing_programs(job.video)
    if missing:
        raise RenderError(missing_message(missing))

    names = list(tree.joint_names)
    first = tool_path(tree, trajectory, [0.0])[0][0]
    _, path = tool_path(tree, trajectory, np.linspace(0.0, trajectory.duration, 400))
    length = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
    if length > RVIZ_TRAIL_LENGTH:
        progress(f"note: the tool path is {length:.2f} m long and RViz keeps the last "
                 f"{RVIZ_TRAIL_LENGTH:g} m of a trail, so the trail picture shows its "
                 f"end (dq-fk plot draws all of it)")
    paths = {"initial": os.path.join(job.output, f"{job.name}_initial.png"),
             "trail": os.path.join(job.output, f"{job.name}_trail.png")}
    if job.video != "none":
        paths["video"] = os.path.join(job.output, f"{job.name}_motion.{job.video}")

    with _SignalsRaise():
        with Scene(still, job.size, model=job.model, dh=job.dh,
                   anti_aliasing=job.anti_aliasing, progress=progress) as scene:
            try:
                scene.start(job.timeout)
                scene.hold(names, first)
                scene.wait_for(robot_visible, SCENE_TIMEOUT + job.timeout,
                               "RViz to draw the arm (is the camera pointing "
                               "at it? see --focal, --distance)")
                scene.load_config(trailing)
                initial = scene.wait_for(robot_visible, SCENE_TIMEOUT,
                                         "RViz to draw the arm again")
                save_image(initial, paths["initial"])
                progress(f"wrote {paths['initial']} (the first configuration)")
                frames = record(scene, job.trajectory, trajectory.duration, job.fps,
                                progress, keep_frames=job.video != "none")
                final = scene.wait_for(robot_visible, SCENE_TIMEOUT, "the last frame")
                save_image(final, paths["trail"])
                progress(f"wrote {paths['trail']} (the end-effector trail)")
            except RenderError as error:
                if not isinstance(error, Stopped):
                    error.args = (f"{error.args[0]} (logs kept in {scene.log_dir})",)
                raise
            progress("stopping RViz and the virtual display")
        if job.video != "none":
            hold = max(1, int(round(HOLD_SECONDS * job.fps)))
            frames = trim_still([initial] * hold + frames, hold)
            progress(f"encoding {len(frames)} frames ...")
            if job.video == "gif":
                write_gif(frames, paths["video"], job.fps)
            else:
                write_mp4(frames, paths["video"], job.fps)
            progress(f"wrote {paths['video']} ({len(frames)} frames, "
                     f"{job.fps:g} fps, {job.size[0]}x{job.size[1]})")
    return paths


def tool_path(tree, trajectory, times):
    """Joint values ``(T, n)`` of the tree's joints along the trajectory (the
    joints it leaves out held at zero or the nearest limit, as the player
    holds them) and the tool's positions ``(T, 3)`` in the root link."""
    from ..algebra.dual_quaternion import position
    values, _ = trajectory.sample(np.asarray(times, dtype=float))
    columns = {name: i for i, name in enumerate(trajectory.joint_names)}
    q = np.empty((len(values), len(tree.joint_names)))
    for index, name in enumerate(tree.joint_names):
        joint = tree.joints_by_name[name]
        q[:, index] = (values[:, columns[name]] if name in columns
                       else min(max(0.0, joint.lower), joint.upper))
    tool = "tool0" if "tool0" in tree.link_names else tree.link_names[-1]
    return q, position(tree.fk(q)[:, tree.link_index(tool)])


def record(scene, trajectory_path, duration, fps, progress, keep_frames=True):
    """Play the trajectory once and take a screenshot every ``1/fps`` s, from
    the player's start until ``HOLD_SECONDS`` after it has finished."""
    player = scene.play(trajectory_path)
    frames, period = [], 1.0 / fps
    start = time.monotonic()
    deadline = start + duration + SCENE_TIMEOUT
    first = moving_since = finished_at = None
    next_shot = start
    shots = 0
    while True:
        now = time.monotonic()
        if now >= next_shot:
            frame = scene.grab()
            shots += 1
            if keep_frames:
                frames.append(frame)
            if first is None:
                first = frame
            elif moving_since is None and not _same(first, frame):
                moving_since = now
            next_shot += period
            if next_shot < now:                 # fell behind: skip, keep the clock
                next_shot = now + period
            if moving_since is None:
                progress.update(f"recording: waiting for the arm to move, {shots} frames")
            else:
                progress.update(f"recording {min(now - moving_since, duration):5.1f} / "
                                f"{duration:.1f} s of the trajectory, {shots} frames")
        status = player.poll()
        if status is not None and finished_at is None:
            if status != 0:
                scene.check_running()
            finished_at = now
        if finished_at is not None and now - finished_at >= HOLD_SECONDS:
            break
        if now > deadline:
            raise RenderError(f"the trajectory ({duration:g} s) had not finished "
                              f"playing after {duration + SCENE_TIMEOUT:g} s")
        time.sleep(max(0.0, min(next_shot - time.monotonic(), 0.05)))
    progress.update(f"recorded {shots} frames in {time.monotonic() - start:.1f} s",
                    force=True)
    progress.end_line()
    scene.driver = None
    return frames


def exit_status(error):
    if isinstance(error, Stopped):
        return EXIT_SIGNAL_BASE + error.signum
    return EXIT_FAILED

