"""The one place that converts to and from ROS messages.

Dual quaternions become ``geometry_msgs/TransformStamped`` with the
translation of eq. 19 and the rotation of eq. 20 in ROS's ``(x, y, z, w)``
order; joint values become ``sensor_msgs/JointState``. The tool teleop's
interactive marker, its twist and the target poses it reads are here too,
and the collision monitor's markers (a shape, a deleted marker, a line), and
the player's planned path (a line strip coloured point by point).
"""

from geometry_msgs.msg import Point, Pose, TransformStamped, TwistStamped
from std_msgs.msg import ColorRGBA
from sensor_msgs.msg import JointState
from visualization_msgs.msg import (InteractiveMarker, InteractiveMarkerControl, Marker,
                                    MarkerArray)

from ..algebra.dual_quaternion import orientation, position
from ..algebra.quaternion import hamilton, rotate_vectors
from ..collision.geometry import Box, Cylinder, HalfSpace, Mesh, Sphere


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


def arrow_marker(frame, dq_frame_tool, stamp, length, shaft_diameter, rgba):
    """An arrow from the position of ``dq_frame_tool`` along its z axis,
    ``length`` long, expressed in ``frame``: where the tool is and where it
    points. It starts at the tool's origin (on the flange face) and reaches
    beyond the flange, so a flange turned away from the camera cannot hide it.
    The head is 2.5 shaft diameters across and 3 long."""
    start = position(dq_frame_tool)
    end = start + length * rotate_vectors(orientation(dq_frame_tool), [0.0, 0.0, 1.0])
    message = Marker()
    message.header.stamp = stamp
    message.header.frame_id = frame
    message.ns = "end_effector"
    message.type = Marker.ARROW
    message.action = Marker.ADD
    message.points = [Point(*start.tolist()), Point(*end.tolist())]
    message.pose.orientation.w = 1.0
    message.scale.x = shaft_diameter
    message.scale.y = 2.5 * shaft_diameter
    message.scale.z = 3.0 * shaft_diameter
    c = message.color
    c.r, c.g, c.b, c.a = rgba
    return message


def frame_markers(frame, labels, trail, text_height=0.045, trail_width=0.01):
    """A ``MarkerArray`` in ``frame``: a text facing the camera for each
    ``(text, (x, y, z))`` of ``labels``, white, and the line through the
    points of ``trail``, cyan (none with fewer than two)."""
    array = MarkerArray()
    for index, (text, point) in enumerate(labels):
        label = Marker()
        label.header.frame_id = frame
        label.ns, label.id = "frame_labels", index
        label.type, label.action = Marker.TEXT_VIEW_FACING, Marker.ADD
        label.text = text
        label.pose.position = Point(*point)
        label.pose.orientation.w = 1.0
        label.scale.z = text_height
        label.color.r = label.color.g = label.color.b = label.color.a = 1.0
        array.markers.append(label)
    if len(trail) >= 2:
        line = Marker()
        line.header.frame_id = frame
        line.ns, line.type, line.action = "tool_trail", Marker.LINE_STRIP, Marker.ADD
        line.points = [Point(*point) for point in trail]
        line.pose.orientation.w = 1.0
        line.scale.x = trail_width
        line.color.g, line.color.b, line.color.a = 0.8, 0.8, 1.0
        array.markers.append(line)
    return array


def pose_message(dq):
    """The ``geometry_msgs/Pose`` of a unit dual quaternion."""
    message = Pose()
    p = message.position
    p.x, p.y, p.z = position(dq).tolist()
    r = message.orientation
    r.w, r.x, r.y, r.z = orientation(dq).tolist()
    return message


def pose_of_message(pose):
    """``(position, quaternion (w, x, y, z))`` of a ``geometry_msgs/Pose``."""
    p, r = pose.position, pose.orientation
    return (p.x, p.y, p.z), (r.w, r.x, r.y, r.z)


def twist_stamped(frame, stamp, twist):
    """``twist`` (linear velocity, then angular: 6 floats) in ``frame``."""
    message = TwistStamped()
    message.header.stamp = stamp
    message.header.frame_id = frame
    v, w = message.twist.linear, message.twist.angular
    v.x, v.y, v.z, w.x, w.y, w.z = (float(value) for value in twist)
    return message


def tool_interactive_marker(frame, name, dq_frame_tool, scale, rgba):
    """A marker at the tool that RViz's Interact tool moves and turns about
    each axis of the tool frame, with a sphere at its origin coloured
    ``rgba``."""
    marker = InteractiveMarker()
    marker.header.frame_id = frame
    marker.name = name
    marker.description = name
    marker.scale = scale
    marker.pose = pose_message(dq_frame_tool)
    sphere = Marker()
    sphere.type = Marker.SPHERE
    sphere.scale.x = sphere.scale.y = sphere.scale.z = 0.3 * scale
    sphere.color.r, sphere.color.g, sphere.color.b, sphere.color.a = rgba
    sphere.pose.orientation.w = 1.0
    body = InteractiveMarkerControl()
    body.always_visible = True
    body.interaction_mode = InteractiveMarkerControl.MOVE_3D
    body.markers.append(sphere)
    marker.controls.append(body)
    for axis, (x, y, z) in (("x", (1, 0, 0)), ("y", (0, 1, 0)), ("z", (0, 0, 1))):
        for mode, verb in ((InteractiveMarkerControl.MOVE_AXIS, "move"),
                           (InteractiveMarkerControl.ROTATE_AXIS, "rotate")):
            control = InteractiveMarkerControl()
            control.name = f"{verb}_{axis}"
            control.interaction_mode = mode
            # a control moves along and turns about its orientation's x axis
            r = control.orientation
            r.w, r.x, r.y, r.z = _control_axis(x, y, z)
            marker.controls.append(control)
    return marker


def _control_axis(x, y, z):
    """The orientation (w, x, y, z) of a control whose x axis is (x, y, z),
    one of the unit axes."""
    half = 2 ** -0.5
    if y:
        return half, 0.0, 0.0, half          # x -> y: 90 deg about z
    if z:
        return half, 0.0, -half, 0.0         # x -> z: -90 deg about y
    return 1.0, 0.0, 0.0, 0.0


def shape_marker(frame, namespace, marker_id, shape, dq_frame_shape, rgba, stamp):
    """A marker drawing ``shape`` (``collision.geometry``) at ``dq_frame_shape``
    in ``frame``: a cube, cylinder, sphere or mesh as it is; a half-space as a
    4 x 4 m plate 2 mm thick whose top is its boundary."""
    message = _marker(frame, namespace, marker_id, Marker.ADD, stamp)
    message.pose = pose_message(dq_frame_shape)
    s = message.scale
    if isinstance(shape, Box):
        message.type = Marker.CUBE
        s.x, s.y, s.z = shape.size
    elif isinstance(shape, Cylinder):
        message.type = Marker.CYLINDER
        s.x = s.y = 2 * shape.radius
        s.z = shape.length
    elif isinstance(shape, Sphere):
        message.type = Marker.SPHERE
        s.x = s.y = s.z = 2 * shape.radius
    elif isinstance(shape, HalfSpace):
        message.type = Marker.CUBE
        s.x, s.y, s.z = HALF_SPACE_PLATE
        down = rotate_vectors(orientation(dq_frame_shape), [0.0, 0.0, -HALF_SPACE_PLATE[2] / 2])
        p = message.pose.position
        p.x, p.y, p.z = p.x + down[0], p.y + down[1], p.z + down[2]
    elif isinstance(shape, Mesh):
        message.type = Marker.MESH_RESOURCE
        message.mesh_resource = shape.uri
        s.x, s.y, s.z = shape.scale
    c = message.color
    c.r, c.g, c.b, c.a = rgba
    return message


HALF_SPACE_PLATE = (4.0, 4.0, 0.002)


def _marker(frame, namespace, marker_id, action, stamp):
    message = Marker()
    message.header.stamp = stamp
    message.header.frame_id = frame
    message.ns = namespace
    message.id = marker_id
    message.action = action
    return message


def deleted_marker(frame, namespace, marker_id, stamp):
    return _marker(frame, namespace, marker_id, Marker.DELETE, stamp)


def line_marker(frame, namespace, points, width, rgba, stamp):
    """A line through ``points`` (each 3 floats) in ``frame``."""
    message = _marker(frame, namespace, 0, Marker.ADD, stamp)
    message.type = Marker.LINE_LIST
    message.pose.orientation.w = 1.0
    message.scale.x = width
    message.points = [Point(*[float(v) for v in p]) for p in points]
    c = message.color
    c.r, c.g, c.b, c.a = rgba
    return message


def path_marker(frame, namespace, points, colours, width, stamp):
    """A line strip through ``points`` (each 3 floats) in ``frame``, each
    point its own colour (``colours``: one RGBA each)."""
    message = _marker(frame, namespace, 0, Marker.ADD, stamp)
    message.type = Marker.LINE_STRIP
    message.pose.orientation.w = 1.0
    message.scale.x = width
    message.points = [Point(*[float(v) for v in p]) for p in points]
    message.colors = [ColorRGBA(*[float(v) for v in rgba]) for rgba in colours]
    message.color.a = 1.0
    return message
