"""Quaternion order at the ROS boundary: a case a swapped order cannot pass.

45 degrees about z is ``(w, x, y, z) = (cos(pi/8), 0, 0, sin(pi/8))`` in the
library and ``rotation.x, y, z, w = 0, 0, sin(pi/8), cos(pi/8)`` in a
``geometry_msgs/Transform``: the two values differ (0.924 and 0.383), so a
message with w and z swapped, or with the library's order copied into ROS's
fields, fails. The messages are built the way the node builds them: a
joint state through ``TransformPublisher.update`` (URDF and DH mode) and the
fixed frames through ``fixed_transforms``, each transform through
``dq_fk.ros.messages.transform_stamped``, the only function that fills a
``TransformStamped``.
"""

import math

import numpy as np
import pytest

import dq_fk
from dq_fk import DHChain, DHJoint, KinematicTree
from dq_fk.description.urdf_from_dh import urdf_from_dh

# The message classes come from Debian's ROS packages (tools/apt-packages.txt).
rospy = pytest.importorskip("rospy")
messages = pytest.importorskip("dq_fk.ros.messages")
from dq_fk.ros.transform_publisher import TransformPublisher  # noqa: E402

# 45 degrees about z, written from the definition: w = cos(pi/8), z = sin(pi/8).
W, Z = math.cos(math.pi / 8), math.sin(math.pi / 8)
EXACT = 1e-15

# A joint about z at 45 degrees, and a fixed frame turned 45 degrees about z
# (rpy yaw) and moved by an asymmetric offset, so a swapped translation fails too.
URDF = """<robot name="turntable">
  <link name="base"/><link name="plate"/><link name="camera"/>
  <joint name="turn" type="revolute">
    <parent link="base"/><child link="plate"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="mount" type="fixed">
    <parent link="plate"/><child link="camera"/>
    <origin xyz="0.1 0.2 0.3" rpy="0 0 0.7853981633974483"/>
  </joint>
</robot>"""


def assert_45_degrees_about_z(message, translation=(0.0, 0.0, 0.0)):
    r, t = message.transform.rotation, message.transform.translation
    assert abs(r.z - Z) <= EXACT, (r.x, r.y, r.z, r.w)
    assert abs(r.w - W) <= EXACT, (r.x, r.y, r.z, r.w)
    assert abs(r.x) <= EXACT and abs(r.y) <= EXACT, (r.x, r.y, r.z, r.w)
    np.testing.assert_allclose([t.x, t.y, t.z], translation, rtol=0, atol=EXACT)


def test_a_joint_at_45_degrees_about_z_on_tf():
    publisher = TransformPublisher(KinematicTree.from_urdf_string(URDF))
    update = publisher.update(["turn"], [math.pi / 4], 1.0, 1.0)
    [(parent, child, dq)] = update.transforms
    message = messages.transform_stamped(parent, child, dq, rospy.Time(1))
    assert (message.header.frame_id, message.child_frame_id) == ("base", "plate")
    assert_45_degrees_about_z(message)


def test_a_fixed_frame_turned_45_degrees_about_z_on_tf_static():
    publisher = TransformPublisher(KinematicTree.from_urdf_string(URDF))
    [(parent, child, dq)] = publisher.fixed_transforms()
    message = messages.transform_stamped(parent, child, dq, rospy.Time(1))
    assert (message.header.frame_id, message.child_frame_id) == ("plate", "camera")
    assert_45_degrees_about_z(message, translation=(0.1, 0.2, 0.3))


def test_a_dh_joint_at_45_degrees_about_z_on_tf(tmp_path):
    """DH mode: the moving transform is h_z(theta, d) (eq. 10) of the table."""
    chain = DHChain([DHJoint("joint_1", "revolute", 0.0, 0.25, 0.0, 0.0,
                             lower=-3.0, upper=3.0)], name="one_row")
    urdf = tmp_path / "one.urdf"
    urdf.write_text(urdf_from_dh(chain, "one-row table"))
    publisher = TransformPublisher(KinematicTree.from_file(str(urdf)), chain)
    update = publisher.update(["joint_1"], [math.pi / 4], 1.0, 1.0)
    [(parent, child, dq)] = update.transforms
    message = messages.transform_stamped(parent, child, dq, rospy.Time(1))
    assert (message.header.frame_id, message.child_frame_id) == ("base_link", "link_1_hz")
    assert_45_degrees_about_z(message, translation=(0.0, 0.0, 0.25))


def test_45_degrees_about_z_in_both_orders():
    wxyz = dq_fk.quat_from_axis_angle([0, 0, 1], math.pi / 4)
    np.testing.assert_allclose(wxyz, [W, 0, 0, Z], atol=EXACT)
    np.testing.assert_allclose(dq_fk.xyzw_from_wxyz(wxyz), [0, 0, Z, W], atol=EXACT)
    np.testing.assert_allclose(dq_fk.wxyz_from_xyzw([0, 0, Z, W]), wxyz, atol=EXACT)


def test_45_degrees_about_z_rotates_x_axis_into_the_first_quadrant():
    dq = dq_fk.dq_from_rotation_translation([W, 0, 0, Z], [0, 0, 0])
    np.testing.assert_allclose(dq_fk.transform_points(dq, [1, 0, 0]),
                               [math.sqrt(0.5), math.sqrt(0.5), 0], atol=EXACT)
    np.testing.assert_allclose(dq_fk.rpy_from_quat([W, 0, 0, Z]),
                               [0, 0, math.pi / 4], atol=EXACT)


def test_rpy_round_trip_and_matrix():
    rpy = np.array([0.3, -0.7, 2.1])
    q = dq_fk.quat_from_rpy(rpy)
    np.testing.assert_allclose(dq_fk.rpy_from_quat(q), rpy, atol=1e-14)
    c, s = np.cos(rpy), np.sin(rpy)
    rx = np.array([[1, 0, 0], [0, c[0], -s[0]], [0, s[0], c[0]]])
    ry = np.array([[c[1], 0, s[1]], [0, 1, 0], [-s[1], 0, c[1]]])
    rz = np.array([[c[2], -s[2], 0], [s[2], c[2], 0], [0, 0, 1]])
    np.testing.assert_allclose(dq_fk.matrix_from_quat(q), rz @ ry @ rx, atol=1e-14)
