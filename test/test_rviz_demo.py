"""The demo's RViz (``rviz/lirl15.rviz``) on a virtual display, as a user sees it.

Issue 21, point 17: with ``teleop:=true`` the TF axes and names covered the
teleop's marker at the tool, so a first drag there turned the camera
instead. Here the mouse (XTest, through libXtst) presses at the tool's
origin where RViz's camera puts it (test/render_oracle.py's projection of
the config's Orbit view into the render panel, found on the screenshot as
the largest rectangle of RViz's background colour) and drags: the arm must
move (its joint states change).

Point 24: RViz's trail of tool0 began with a segment from the base's
origin; the transform publisher's trail (a cyan line) starts at the tool:
no cyan pixel near the base (the flange, cyan too, is at the tool).
"""

import ctypes
import os
import subprocess
import time

import numpy as np
import pytest
import yaml

from oracle import LIRL15_ROWS, chain_matrices
from render_oracle import project
from ros_graph import DEADLINE, ros_master, wait_until
from test_sliders import start_display

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIG = os.path.join(ROOT, "rviz", "lirl15.rviz")
START = [0, 0, 0, 0, 1.5707963, 0]     # display.launch's teleop_start
BACKGROUND = (48, 48, 48)


def orbit_camera():
    with open(CONFIG, encoding="utf-8") as stream:
        view = yaml.safe_load(stream)["Visualization Manager"]["Views"]["Current"]
    focal = view["Focal Point"]
    return dict(distance=view["Distance"], yaw=view["Yaw"], pitch=view["Pitch"],
                focal=(focal["X"], focal["Y"], focal["Z"]), fov=view["Field of View"])


def render_panel(pixels):
    """(x0, y0, width, height) of RViz's render panel: the columns, then
    the rows within them, that are mostly RViz's background colour (the
    grid and the arm cover less). The scene's floor, drawn see-through
    over the background, lights it by a level or two: (49, 49, 49)."""
    background = np.all(np.abs(pixels.astype(int) - BACKGROUND) <= 4, axis=-1)
    columns = np.flatnonzero(background.mean(axis=0) > 0.3)
    if not columns.size:
        return 0, 0, 0, 0
    x0, x1 = columns.min(), columns.max() + 1
    rows = np.flatnonzero(background[:, x0:x1].mean(axis=1) > 0.3)
    y0, y1 = rows.min(), rows.max() + 1
    return int(x0), int(y0), int(x1 - x0), int(y1 - y0)


def trail_pixels(pixels):
    """Cyan: RViz's trail (0, 127, 127) and the node's (0, 204, 204) as lit."""
    r, g, b = (pixels[..., k].astype(int) for k in range(3))
    return (r < 60) & (g > 90) & (b > 90) & (np.abs(g - b) < 30)


def screenshot(display):
    from PIL import ImageGrab
    return np.asarray(ImageGrab.grab(xdisplay=display).convert("RGB"))


def joint_positions(env):
    result = subprocess.run(["rostopic", "echo", "-n", "1", "/joint_states/position"],
                            env=env, capture_output=True, text=True, timeout=DEADLINE)
    return result.stdout.strip().splitlines()[0] if result.returncode == 0 else None


class Mouse:
    """The X server's pointer, through the XTest extension."""

    def __init__(self, display):
        self.x11 = ctypes.CDLL("libX11.so.6")
        self.xtst = ctypes.CDLL("libXtst.so.6")
        self.x11.XOpenDisplay.restype = ctypes.c_void_p
        self.display = ctypes.c_void_p(self.x11.XOpenDisplay(display.encode()))
        assert self.display.value, f"cannot open {display}"

    def move(self, x, y):
        self.xtst.XTestFakeMotionEvent(self.display, -1, int(x), int(y), 0)
        self.x11.XFlush(self.display)
        time.sleep(0.05)

    def button(self, down):
        self.xtst.XTestFakeButtonEvent(self.display, 1, down, 0)
        self.x11.XFlush(self.display)
        time.sleep(0.3)


@pytest.fixture
def demo(tmp_path):
    """(env, display) of display.launch with RViz, and the arm in place."""
    with ros_master(tmp_path, QT_QPA_PLATFORM="xcb", XDG_RUNTIME_DIR=str(tmp_path),
                    LIBGL_ALWAYS_SOFTWARE="1") as (env, children):
        # (a screen larger than the config's 1200 x 800 window)
        env = dict(env, DISPLAY=start_display(children, tmp_path, "1280x900"))

        def start(*args):
            children.start("demo", ["roslaunch", "lirl15", "display.launch",
                                    "print_rate:=0", *args], env=env)
            return env, env["DISPLAY"]
        yield start


def test_a_drag_at_the_tool_moves_the_teleop_s_marker_not_the_camera(demo):
    env, display = demo("teleop:=true")
    tool = chain_matrices(LIRL15_ROWS, START)[-1][:3, 3]

    def ready():   # RViz up, the arm drawn, the marker's yellow at the tool
        pixels = screenshot(display)
        x0, y0, width, height = render_panel(pixels)
        if width < 200 or height < 200:
            return None
        x, y = project(np.array([tool]), orbit_camera(), (width, height))[0] + [x0, y0]
        near = pixels[int(y) - 15:int(y) + 16, int(x) - 15:int(x) + 16].reshape(-1, 3)
        yellow = (near[:, 0] > 150) & (near[:, 1] > 110) & (near[:, 2] < 90)
        return (x, y) if yellow.any() else None
    x, y = wait_until(ready, "RViz with the marker at the tool", 2 * DEADLINE)
    before = wait_until(lambda: joint_positions(env), "joint states")
    mouse = Mouse(display)
    mouse.move(x, y)
    mouse.button(True)
    for k in range(1, 21):
        mouse.move(x, y - 2 * k)
    mouse.button(False)
    wait_until(lambda: joint_positions(env) not in (None, before),
               "the arm to follow the drag (not the camera)", 10.0)


def test_the_tool_trail_starts_at_the_tool_not_at_the_base(demo):
    _, display = demo()
    base = np.zeros((1, 3))

    def trail_drawn():
        return trail_pixels(screenshot(display)).sum() > 200
    wait_until(trail_drawn, "the trail", 2 * DEADLINE)
    time.sleep(5.0)   # (a few seconds of the circle more)
    pixels = screenshot(display)
    x0, y0, width, height = render_panel(pixels)
    bx, by = project(base, orbit_camera(), (width, height))[0] + [x0, y0]
    ys, xs = np.nonzero(trail_pixels(pixels))
    # the circle is 0.85 m out; RViz's stray segment began at the base
    distances = np.hypot(xs - bx, ys - by)
    assert distances.min() > 60, f"a trail pixel {distances.min():.0f} px from the base"
