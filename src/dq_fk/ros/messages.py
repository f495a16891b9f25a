"""The one place that converts to and from ROS messages.

Dual quaternions become ``geometry_msgs/TransformStamped`` with the
translation of eq. 19 and the rotation of eq. 20 in ROS's ``(x, y, z, w)``
order; joint values become ``sensor_msgs/JointState``.
"""

from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker

from ..algebra.dual_quaternion import position
from ..algebra.quaternion import hamilton


def transform_stamped(parent, child, dq_parent_child, stamp):
    """The pose of ``child`` in ``parent`` at ``stamp`` (a ``rospy.Time``).

    ``dq_parent_child`` is 8 floats, an array or a sequence. On Python
    floats, since the node calls this for every joint of every message:
    the translation is ``position``'s ``2 d r*`` (eq. 19) with the same
    arithmetic (``hamilton``), and the rotation fields take ``r`` by name.
    """
    if hasattr(dq_parent_child, "tolist"):
        dq_parent_child = dq_parent_child.tolist()
    rw, rx, ry, rz, dw, dx, dy, dz = dq_parent_child
    message = TransformStamped()
    message.header.stamp = stamp
    message.header.frame_id = parent
    message.child_frame_id = child
    _, x, y, z = hamilton(dw, dx, dy, dz, rw, -rx, -ry, -rz)
    t = message.transform.translation
    t.x, t.y, t.z = 2.0 * x, 2.0 * y, 2.0 * z
    r = message.transform.rotation
    r.w, r.x, r.y, r.z = rw, rx, ry, rz
    return message


def joint_state(names, positions, velocities, stamp):
    message = JointState()
    message.header.stamp = stamp
    message.name = list(names)
    message.position = [float(v) for v in positions]
    message.velocity = [float(v) for v in velocities]
    return message


def sphere_marker(frame, dq_frame_point, stamp, diameter, rgba):
    """A sphere at the position of ``dq_frame_point``, expressed in ``frame``."""
    message = Marker()
    message.header.stamp = stamp
    message.header.frame_id = frame
    message.ns = "end_effector"
    message.type = Marker.SPHERE
    message.action = Marker.ADD
    p = message.pose.position
    p.x, p.y, p.z = position(dq_frame_point).tolist()
    message.pose.orientation.w = 1.0
    message.scale.x = message.scale.y = message.scale.z = diameter
    c = message.color
    c.r, c.g, c.b, c.a = rgba
    return message
