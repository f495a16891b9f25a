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
"""

import signal
import sys
import threading

import joint_state_publisher
import joint_state_publisher_gui
import rospy
from python_qt_binding.QtWidgets import QApplication, QSlider


class IntegerSlider(QSlider):
    """A ``QSlider`` whose ``setValue`` takes a float too (rounded)."""

    def setValue(self, value):  # noqa: N802  (Qt's name)
        super().setValue(int(round(value)))


def main():
    # The GUI module looks QSlider up in its own namespace when it builds
    # the sliders: the replacement has to be there before it does.
    joint_state_publisher_gui.QSlider = IntegerSlider
    rospy.init_node("joint_state_publisher_gui")
    application = QApplication(rospy.myargv(sys.argv))
    application.setApplicationDisplayName("Joint State Publisher")
    window = joint_state_publisher_gui.JointStatePublisherGui(
        f"Node: {rospy.get_name()}", joint_state_publisher.JointStatePublisher(),
        joint_state_publisher.get_param("num_rows", 0))
    window.show()
    window.sliderUpdateTrigger.emit()
    # The publishing loop runs beside Qt's event loop; Ctrl-C (and
    # roslaunch's SIGINT) ends the process at once, as the original does.
    threading.Thread(target=window.jsp.loop, daemon=True).start()
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    return application.exec_()
