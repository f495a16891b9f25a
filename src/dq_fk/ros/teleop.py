"""The tool teleop node: drag the tool in RViz and the arm follows.

``ToolTeleop`` is the part without ROS: the joint values it holds,
inverse kinematics from them to a target pose of the tool link, the joint
velocities of the last moves
and the tool's twist ``J qdot``. When inverse kinematics fails, or its
solution collides (with ``collision``: the arm with itself or the scene,
``collision.model.CollisionModel.collisions``), it keeps the last good
solution.

On an arm with a closed form (``KinematicTree.closed_form_chain``) it keeps
the configuration the arm starts in (shoulder, elbow and wrist, as
``kinematics.arm_configurations`` defines them): each target goes to the
solution in that configuration nearest the current joint values (the turns
follow). A target that configuration does not reach within the limits, but
another does, holds the arm like an unreachable one, and the failure names
the arm's configuration and those that reach it. With
``keep_configuration`` false, or on a model without a closed form,
inverse kinematics searches numerically from the current values
(``KinematicTree.ik`` with ``seeds``), as before, and may change
configuration on the way through a singularity.

``ToolTeleopNode`` puts it on ROS. It publishes ``joint_states`` (the
robot's joints from ``robot_description``, at ``~rate`` Hz on a timer of
its own, while a loop solves the latest target) and an interactive marker
at the tool (server ``<node name>``, so
RViz's InteractiveMarkers display takes ``<node name>/update``): dragging
or turning it moves the target; the marker's sphere turns red while the
target cannot be reached (or collides) and the marker goes back to the tool
when it is let go. A ``geometry_msgs/PoseStamped`` on ``~target_pose`` (in the root link)
is a target too. ``~tool_twist`` (``geometry_msgs/TwistStamped``, root link,
stamped like the joint state) is the tool's twist from the Jacobian and the
published joint velocities; ``~status`` (``std_msgs/String``, latched)
says ``ok`` or why the last target failed. Near a singularity (the
Jacobian's smallest singular value under ``SINGULAR_BELOW``) it warns.

Private parameters: ``~tool_frame`` (the link dragged; default the tree's
one leaf), ``~initial_positions`` (joint values, rad or m, in the order of
the robot's joints; default zero or the nearest limit), ``~rate`` (30 Hz),
``~keep_configuration`` (true: keep the arm's configuration, above;
false: let it change), ``~seeds`` (1: the numerical search starts from the
current joint values only; at most ``inverse_kinematics.SEEDS``, 200;
unused while a closed form keeps the configuration), ``~marker_scale`` (0.4
m: its sphere, 0.12 m across, is in front of the TF axes at the tool, so a
drag there grabs it; at 0.25 m they covered it and the camera turned),
``~check_collisions`` (true: a target that collides is refused as an
unreachable one is; the scene, spheres and SRDF as the collision monitor
reads them: ``~scene``, ``~spheres``, ``robot_description_semantic``).
Initial positions outside the limits are refused (in degrees by mistake,
joint_5's 90 was clipped to its 2.182 rad without a word).
"""

import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped
from interactive_markers.interactive_marker_server import InteractiveMarkerServer
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from visualization_msgs.msg import InteractiveMarkerFeedback

from ..algebra.errors import InputError, shown
from ..description.trajectory_files import LIMIT_SLACK
from ..kinematics.arm_configurations import CHOICES
from ..kinematics.inverse_kinematics import SEEDS as MAX_SEEDS
from ..kinematics.task_space import SINGULAR_BELOW
from ..kinematics.tool_model import ToolModel
from ..kinematics.trajectory import held_value
from .collision_node import COLLISION_BACKEND, collision_from_parameters
from .messages import (joint_state, pose_message, pose_of_message,
                       tool_interactive_marker, twist_stamped)
from .nodes import RateLimitedWarnings, fail_configuration, robot_model
from .parameters import read_parameter
from .stopping import Publishing

# Joint velocities are the last move over the time since the one before;
# after this long without a move (s) the arm stands still.
VELOCITY_WINDOW = 0.25
MARKER_NAME = "tool"
REACHABLE_RGBA = (1.0, 0.8, 0.0, 0.9)      # yellow: no mesh and no other marker is
UNREACHABLE_RGBA = (1.0, 0.0, 0.0, 0.9)
# The closed form run as Python: 0.5 to 1 ms a target, against a first
# compile by numba that kept a cold node from subscribing for a minute on a
# loaded machine.
CLOSED_FORM_BACKEND = "numpy"


class ToolTeleop:
    """Joint values that follow target poses of ``link``, without ROS.

    ``move_to`` (the node's solving loop) and ``state`` (its publishing
    timer) may run in two threads: the joint values and the last move are
    replaced together, under a lock, so a reader sees one move or the next.
    """

    def __init__(self, tree, link=None, initial=None, seeds=1, collision=None,
                 keep_configuration=True):
        self.tree = tree
        self.collision = collision   # (CollisionModel, Scene[, backend]), or None
        self.tool = ToolModel(tree, link, backend=CLOSED_FORM_BACKEND)
        self.link = self.tool.link
        self.joints = tree.commanded_joints
        if initial is None:
            initial = [held_value(j) for j in self.joints]
        q = tree.check_configuration(initial)
        if q.shape != (len(self.joints),):
            raise InputError(f"initial positions: expected {len(self.joints)} values")
        for joint, value in zip(self.joints, q):
            if not joint.lower - LIMIT_SLACK <= value <= joint.upper + LIMIT_SLACK:
                unit = "m" if joint.type == "prismatic" else "rad"
                raise InputError(f"initial positions: {joint.name} at {value:.6g} {unit} "
                                 f"is outside its limits [{joint.lower:.6g}, "
                                 f"{joint.upper:.6g}] {unit} (degrees given for "
                                 f"radians?)")
        self.q = np.clip(q, tree.lower_limits, tree.upper_limits)
        self.seeds = seeds
        # the labels kept ({shoulder, elbow, wrist}), or None: searched numerically
        self.configuration = self._configuration() \
            if keep_configuration and self.tool.closed_form else None
        self.failure = None          # why the last target failed, or None
        self._step = np.zeros_like(self.q)
        self._moved_at = self._before = None
        self._lock = threading.Lock()

    def pose(self):
        """The tool link's pose in the root at the current joint values."""
        return self.tool.pose(self.q)

    def move_to(self, target, now, frame=None):
        """Solve for ``target`` (a dual quaternion, or position and quaternion,
        in ``frame``: the root when None) from the current joint values;
        True if the arm moved there, else ``failure`` says why."""
        if frame and frame.lstrip("/") != self.tree.root:
            self.failure = (f"target in frame {shown(frame)} ignored: give it in "
                            f"{self.tree.root}")
            return False
        how = {"seeds": self.seeds} if self.configuration is None else \
            {"configuration": self.configuration, "backend": CLOSED_FORM_BACKEND}
        try:
            result = self.tree.ik(target, q0=self.q, link=self.link, **how)
        except InputError as error:   # NaN, a quaternion that is not unit, ...
            self.failure = f"target refused: {error}"
            return False
        if not result.success:
            self.failure = self._other_configurations(target) or result.describe()
            return False
        if self.collision is not None:
            model, scene, *backend = self.collision
            contacts = model.collisions(result.q, scene, *backend)
            if contacts:
                deepest = max(contacts, key=lambda c: c.depth)
                self.failure = (f"in collision: {deepest.a} with {deepest.b} "
                                f"({1000 * deepest.depth:.1f} mm deep)")
                return False
        with self._lock:
            self._step = result.q - self.q
            self.q = result.q
            self._before, self._moved_at = self._moved_at, now
        if self.configuration is not None and len(self.configuration) < len(CHOICES):
            self.configuration = self._configuration()   # (left the singularity?)
        self.failure = None
        return True

    def _configuration(self):
        """The shoulder, elbow and wrist of the current joint values
        (``ToolModel.configuration_of``), a label at its singularity (the
        wrist straight, ...) left out until a move leaves it: either side is
        as near, and keeping the one the label names there would turn joints
        4 and 6 half a turn at the first move."""
        return self.tool.configuration_of(self.q, at_singularity=False)

    def _other_configurations(self, target):
        """What ``~status`` says of a target the kept configuration does not
        reach within the limits but others do; None if none does."""
        if self.configuration is None:
            return None
        found = self.tool.reaching(target, self.q)
        if not found:
            return None
        return (f"needs another configuration: the arm is "
                f"{' '.join(self.configuration.values())}; the target "
                f"is reached {' or '.join(sorted(found))} (~keep_configuration)")

    def state(self, now):
        """``(joint values, joint velocities)`` at ``now``: the velocities are
        the last move over the time since the one before it, while moves
        keep coming; else zero."""
        with self._lock:
            q, step, before, moved_at = self.q, self._step, self._before, self._moved_at
        if before is None or now - moved_at > VELOCITY_WINDOW:
            return q, np.zeros_like(q)
        return q, step / max(moved_at - before, 1e-3)

    def twist(self, q, velocity):
        """The tool's twist ``J qdot`` (linear, then angular) in the root at ``q``."""
        return self.tree.jacobian(q, link=self.link) @ velocity


class ToolTeleopNode:
    """The node of ``scripts/tool_teleop`` (see the module's docstring)."""

    def __init__(self):
        try:
            rate = read_parameter("~rate", 30.0, float, above=0)
            link = read_parameter("~tool_frame", "", str) or None
            seeds = read_parameter("~seeds", 1, int, minimum=1, maximum=MAX_SEEDS)
            keep = read_parameter("~keep_configuration", True, bool)
            self.scale = read_parameter("~marker_scale", 0.4, float, above=0)
            initial = rospy.get_param("~initial_positions", None)
            description_key, tree = robot_model("tool_teleop")
            collision = None
            if read_parameter("~check_collisions", True, bool):
                model, scene, _, _ = collision_from_parameters("tool_teleop")
                collision = (model, scene, COLLISION_BACKEND)
            try:
                self.core = ToolTeleop(tree, link, initial, seeds, collision, keep)
            except InputError as error:
                raise InputError(f"parameters {rospy.resolve_name('~tool_frame')}, "
                                 f"{rospy.resolve_name('~initial_positions')}: "
                                 f"{error}") from None
        except InputError as error:
            fail_configuration(f"tool_teleop: {error}")
        self.period = 1.0 / rate
        self.shared_params = [description_key]   # for the master watchdog
        self.root = tree.root
        self.names = [j.name for j in self.core.joints]
        self.warnings = RateLimitedWarnings()
        self.lock = threading.Lock()       # guards the requests of the callbacks
        self.pending, self.snap = None, False
        self.reachable = True
        self.joint_publisher = rospy.Publisher("joint_states", JointState, queue_size=10)
        self.twist_publisher = rospy.Publisher("~tool_twist", TwistStamped, queue_size=10)
        self.status_publisher = rospy.Publisher("~status", String, queue_size=1,
                                                latch=True)
        self.status_publisher.publish(String(data="ok"))
        self.server = InteractiveMarkerServer(rospy.get_name())
        self._show_marker()
        rospy.Subscriber("~target_pose", PoseStamped, self._on_target, queue_size=1)
        rospy.loginfo(f"tool_teleop: drag {self.core.link} (marker server "
                      f"{rospy.get_name()}), or send a PoseStamped to "
                      f"{rospy.resolve_name('~target_pose')}")

    def _show_marker(self):
        rgba = REACHABLE_RGBA if self.reachable else UNREACHABLE_RGBA
        self.server.insert(tool_interactive_marker(self.root, MARKER_NAME, self.core.pose(),
                                                   self.scale, rgba), self._on_feedback)
        self.server.applyChanges()

    # Callbacks only leave the latest request; the loop of ``spin`` solves it,
    # so a drag that outpaces inverse kinematics (a failed solve takes some
    # 0.1 s) never queues up poses that are already stale.

    def _on_feedback(self, feedback):
        if feedback.event_type == InteractiveMarkerFeedback.POSE_UPDATE:
            self._request(pose_of_message(feedback.pose), feedback.header.frame_id,
                          "marker")
        elif feedback.event_type == InteractiveMarkerFeedback.MOUSE_UP:
            self._request(None, None, "marker", snap=True)   # back to the tool

    def _on_target(self, message):
        self._request(pose_of_message(message.pose), message.header.frame_id,
                      rospy.resolve_name("~target_pose"), snap=True)

    def _request(self, target, frame, source, snap=False):
        with self.lock:
            if target is not None:
                self.pending = (target, frame, source)
            self.snap = self.snap or snap

    def _move(self, target, frame, source):
        """Solve for a target from ``source``, keep the marker's colour and
        the status up to date: ``ok``, or why the target failed (out of
        reach, a NaN, a quaternion that is not unit, another frame)."""
        moved = self.core.move_to(target, time.monotonic(), frame)
        if moved != self.reachable:
            self.reachable = moved
            self._show_marker()
        self.status_publisher.publish(String(data="ok" if moved else self.core.failure))
        if not moved:
            self.warnings(("failed", source), f"tool_teleop: {source}: "
                          f"{self.core.failure}; holding the arm")
            return
        sigma = float(self.core.tree.smallest_singular_value(self.core.q, self.core.link))
        if sigma < SINGULAR_BELOW:
            self.warnings(("singular", source), f"tool_teleop: near a singularity (the "
                          f"Jacobian's smallest singular value is {sigma:.2g}): small "
                          f"moves of the tool turn joints fast")

    def _publish(self, _event=None):
        """The joint state and the tool twist of now (the timer's callback)."""
        with self.publishing as open_:
            if not open_:
                return
            try:
                stamp = rospy.Time.now()
                q, velocity = self.core.state(time.monotonic())
                self.joint_publisher.publish(joint_state(self.names, q, velocity, stamp))
                self.twist_publisher.publish(twist_stamped(self.root, stamp,
                                                           self.core.twist(q, velocity)))
            except Exception as error:  # a bug: never stop the timer for it
                self.warnings.exception(("publish", type(error).__name__),
                                        f"tool_teleop: publishing: {error!r}")

    def spin(self):
        # Joint states go out on a timer of their own, so that a slow solve
        # (many ~seeds for an unreachable target) never stops them.
        self.publishing = Publishing()
        rospy.Timer(rospy.Duration(self.period), self._publish, reset=True)
        rate = rospy.Rate(1.0 / self.period, reset=True)
        while not rospy.is_shutdown():
            with self.lock:
                pending, snap = self.pending, self.snap
                self.pending, self.snap = None, False
            if pending is not None:
                self._move(*pending)
            if snap:
                with self.publishing as open_:
                    if not open_:
                        return
                    self.server.setPose(MARKER_NAME, pose_message(self.core.pose()))
                    self.server.applyChanges()
            rate.sleep()
