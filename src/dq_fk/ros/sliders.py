"""Joint sliders: joint_state_publisher_gui, with its one bad call fixed.

Debian 12's joint_state_publisher_gui (1.15.1) hands ``QSlider.setValue`` a
float (``RANGE/2``, and ``valueToSlider``'s result when it centres,
randomises or follows a source), and Debian 12's PyQt5 (5.15) takes only
an int there: the window dies at start with "setValue(self, a0: int):
argument 1 has unexpected type 'float'". ``main`` is that node (its own
parameters: ``zeros``, ``rate``, ``source_list``, ``num_rows``, ...) with
the module's ``QSlider`` replaced by one that rounds the value first, which
is what the C++ API it was written for did. Checked against
joint_state_publisher_gui 1.15.1; with a fixed one the rounding does
nothing.

Two more of its ways are mended here:

* a slider has 10,000 steps, and a joint's zero (its ``zeros`` value)
  falls between two: joint_2 started at -0.000155 rad and joint_3 at
  -0.000104 instead of 0, so the pose printed pitch -89.99. The step
  nearest a joint's zero is that zero exactly (``ZeroSnappingGui``);
* without a display Qt aborts while the launch goes on, silent; ``main``
  says so in one line and exits with the configuration error's status
  (display.launch starts the sliders ``required``, so the launch ends).
"""

import os
import signal
import sys
import threading

import joint_state_publisher
import joint_state_publisher_gui
import rospy
from python_qt_binding.QtWidgets import QApplication, QSlider

from .respawn import CONFIGURATION_ERROR


class IntegerSlider(QSlider):
    """A ``QSlider`` whose ``setValue`` takes a float too (rounded)."""

    def setValue(self, value):  # noqa: N802  (Qt's name)
        super().setValue(int(round(value)))


class ZeroSnappingGui(joint_state_publisher_gui.JointStatePublisherGui):
    """The sliders, the step nearest each joint's zero read as that zero."""

    def sliderToValue(self, slider, joint):  # noqa: N802  (its name)
        if slider == round(self.valueToSlider(joint["zero"], joint)):
            return joint["zero"]
        return super().sliderToValue(slider, joint)


def has_display(environ=os.environ):
    """Can Qt open a window: a display to draw on, or a platform needing none?"""
    platform = environ.get("QT_QPA_PLATFORM", "")
    return bool(environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY")) or \
        platform.split(":")[0] in ("offscreen", "minimal", "vnc", "eglfs", "linuxfb")


def main():
    if not has_display():
        print("joint_state_sliders: no display (DISPLAY is not set): the sliders are a "
              "window; without one, play a trajectory instead (display.launch "
              "gui:=false)", file=sys.stderr, flush=True)
        return CONFIGURATION_ERROR
    # The GUI module looks QSlider up in its own namespace when it builds
    # the sliders: the replacement has to be there before it does.
    joint_state_publisher_gui.QSlider = IntegerSlider
    rospy.init_node("joint_state_publisher_gui")
    application = QApplication(rospy.myargv(sys.argv))
    application.setApplicationDisplayName("Joint State Publisher")
    window = ZeroSnappingGui(
        f"Node: {rospy.get_name()}", joint_state_publisher.JointStatePublisher(),
        joint_state_publisher.get_param("num_rows", 0))
    window.show()
    window.sliderUpdateTrigger.emit()
    # The publishing loop runs beside Qt's event loop; Ctrl-C (and
    # roslaunch's SIGINT) ends the process at once, as the original does.
    threading.Thread(target=window.jsp.loop, daemon=True).start()
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    return application.exec_()
