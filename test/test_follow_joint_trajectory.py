"""control_msgs/FollowJointTrajectory as declared for rospy
(dq_fk.ros.follow_joint_trajectory): the MD5 sums a controller checks, and
the bytes a controller reads.

The sums below are published ones, from outside this repository: the
getMD5() of the rosserial ros_lib headers generated from a ROS install's
control_msgs (github.com/stanfordroboticsclub/StanfordQuadruped,
dingo_nano/libraries/Rosserial_Arduino_Library/src/control_msgs/*.h), and
the same values in PhaROS's type browser tests (testcontrol_msgs_* in its
PhaROSTypeBrowserTests). They are control_msgs 1.5's: the result has
error_string. The wire format is decoded here by hand (ROS's serialization:
little-endian, a uint32 length before every string and array), as a
controller's own generated classes would read it.
"""

import io
import struct
import sys
import types as module_types

import pytest

from dq_fk.ros import follow_joint_trajectory as fjt

PUBLISHED = {
    "control_msgs/FollowJointTrajectoryAction": "bc4f9b743838566551c0390c65f1a248",
    "control_msgs/FollowJointTrajectoryGoal": "69636787b6ecbde4d61d711979bc7ecb",
    "control_msgs/FollowJointTrajectoryResult": "493383b18409bfb604b4e26c676401d2",
    "control_msgs/FollowJointTrajectoryFeedback": "10817c60c2486ef6b33e97dcd87f4474",
    "control_msgs/FollowJointTrajectoryActionGoal": "cff5c1d533bf2f82dd0138d57f4304bb",
    "control_msgs/FollowJointTrajectoryActionResult": "c4fb3b000dc9da4fd99699380efcc5d9",
    "control_msgs/FollowJointTrajectoryActionFeedback": "d8920dc4eae9fc107e00999cce4be641",
    "control_msgs/JointTolerance": "f544fe9c16cf04547e135dd6063ff5be",
}
NAMES = ["joint_1", "joint_2"]


@pytest.mark.parametrize("which", ["declared_types", "types"])
def test_every_type_has_the_published_md5_sum(which):
    kinds = getattr(fjt, which)()
    classes = [getattr(kinds, field) for field in kinds._fields if field != "source"]
    assert {c._type: c._md5sum for c in classes} == PUBLISHED


def test_the_result_codes_are_control_msgs():
    result = fjt.declared_types().result
    codes = {name: getattr(result, name) for name in fjt.ERROR_NAMES.values()}
    assert codes == {"SUCCESSFUL": 0, "INVALID_GOAL": -1, "INVALID_JOINTS": -2,
                     "OLD_HEADER_TIMESTAMP": -3, "PATH_TOLERANCE_VIOLATED": -4,
                     "GOAL_TOLERANCE_VIOLATED": -5}
    assert {v: k for k, v in codes.items()} == fjt.ERROR_NAMES


class Reader:
    """ROS's wire format, read by hand."""

    def __init__(self, data):
        self.data, self.at = data, 0

    def take(self, form):
        values = struct.unpack_from("<" + form, self.data, self.at)
        self.at += struct.calcsize("<" + form)
        return values if len(values) > 1 else values[0]

    def string(self):
        length = self.take("I")
        text = self.data[self.at:self.at + length].decode()
        self.at += length
        return text

    def float_array(self):
        count = self.take("I")
        values = struct.unpack_from(f"<{count}d", self.data, self.at)
        self.at += 8 * count
        return list(values)

    def header(self):
        return self.take("I"), self.take("II"), self.string()

    def tolerances(self):
        return [(self.string(), self.take("d"), self.take("d"), self.take("d"))
                for _ in range(self.take("I"))]


def decode_goal(reader):
    header = reader.header()
    names = [reader.string() for _ in range(reader.take("I"))]
    points = []
    for _ in range(reader.take("I")):
        fields = [reader.float_array() for _ in range(4)]   # positions .. effort
        points.append((*fields, reader.take("ii")))
    return {"header": header, "names": names, "points": points,
            "path": reader.tolerances(), "goal": reader.tolerances(),
            "goal_time": reader.take("ii")}


def test_a_goal_reaches_the_controller_as_its_own_classes_read_it():
    import rospy
    kinds = fjt.declared_types()
    trajectory = fjt.joint_trajectory(NAMES, [0.0, 1.5], [[0.0, 0.5], [1.0, -0.25]],
                                      [[0.0, 0.0], [0.125, 0.0]], [[0.0, 0.0], [0.0, 2.0]],
                                      stamp=rospy.Time(7, 8))
    goal = fjt.goal_message(trajectory, {"joint_1": 0.01}, {"joint_2": 0.002}, 0.25)
    action_goal = kinds.action_goal()
    action_goal.header.seq = 3
    action_goal.goal_id.id = "/player-1-7.8"
    action_goal.goal_id.stamp = rospy.Time(5, 6)
    action_goal.goal = goal
    buffer = io.BytesIO()
    action_goal.serialize(buffer)
    reader = Reader(buffer.getvalue())
    assert reader.header() == (3, (0, 0), "")
    assert (reader.take("II"), reader.string()) == ((5, 6), "/player-1-7.8")
    decoded = decode_goal(reader)
    assert reader.at == len(reader.data)
    assert decoded == {
        "header": (0, (7, 8), ""), "names": NAMES,
        "points": [([0.0, 0.5], [0.0, 0.0], [0.0, 0.0], [], (0, 0)),
                   ([1.0, -0.25], [0.125, 0.0], [0.0, 2.0], [], (1, 500000000))],
        "path": [("joint_1", 0.01, 0.0, 0.0)], "goal": [("joint_2", 0.002, 0.0, 0.0)],
        "goal_time": (0, 250000000)}
    # and back: what the simulated controller reads of it
    received = kinds.action_goal()
    received.deserialize(buffer.getvalue())
    arrays, path, goal_entries, goal_time, stamp = fjt.goal_arrays(received.goal)
    names, times, positions, velocities, accelerations = arrays
    assert names == NAMES and times.tolist() == [0.0, 1.5]
    assert positions.tolist() == [[0.0, 0.5], [1.0, -0.25]]
    assert velocities.tolist() == [[0.0, 0.0], [0.125, 0.0]]
    assert accelerations.tolist() == [[0.0, 0.0], [0.0, 2.0]]
    assert path == [("joint_1", 0.01, 0.0, 0.0)] and goal_entries == [("joint_2", 0.002, 0.0, 0.0)]
    assert goal_time == 0.25 and (stamp.secs, stamp.nsecs) == (7, 8)


def test_a_result_from_a_controller_reads_back():
    data = struct.pack("<i", -4) + struct.pack("<I", 22) + b"joint_2 path error 0.5"
    result = fjt.declared_types().result()
    result.deserialize(data)
    assert (result.error_code, result.error_string) == (-4, "joint_2 path error 0.5")
    buffer = io.BytesIO()
    fjt.result_message(-4, "joint_2 path error 0.5").serialize(buffer)
    assert buffer.getvalue() == data


def test_points_without_velocities_leave_them_out():
    trajectory = fjt.joint_trajectory(NAMES, [0.0, 1.0], [[0, 0], [1, 1]])
    assert all(p.velocities == [] and p.accelerations == [] for p in trajectory.points)
    names, times, positions, velocities, accelerations = fjt.trajectory_arrays(trajectory)
    assert velocities is None and accelerations is None
    trajectory.points[1].velocities = [1.0]
    assert fjt.trajectory_arrays(trajectory)[3] == [[], [1.0]]   # ragged: kept as rows


def test_control_msgs_classes_are_used_where_they_are_installed(monkeypatch):
    declared = fjt.declared_types()
    package, msg = module_types.ModuleType("control_msgs"), module_types.ModuleType("msg")
    for field, name in zip(declared._fields, (
            "FollowJointTrajectoryAction", "FollowJointTrajectoryGoal",
            "FollowJointTrajectoryResult", "FollowJointTrajectoryFeedback",
            "FollowJointTrajectoryActionGoal", "FollowJointTrajectoryActionResult",
            "FollowJointTrajectoryActionFeedback", "JointTolerance")):
        setattr(msg, name, type(name, (getattr(declared, field),), {}))
    package.msg = msg
    monkeypatch.setitem(sys.modules, "control_msgs", package)
    monkeypatch.setitem(sys.modules, "control_msgs.msg", msg)
    fjt.types.cache_clear()
    try:
        kinds = fjt.types()
        assert kinds.source == "control_msgs"
        assert kinds.goal is msg.FollowJointTrajectoryGoal
        assert kinds.joint_tolerance is msg.JointTolerance
    finally:
        fjt.types.cache_clear()
