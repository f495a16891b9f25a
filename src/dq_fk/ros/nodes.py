"""The transform publisher's node, and what every node here shares.

``TransformPublisherNode`` is the dual quaternion transform publisher, a
drop-in for robot_state_publisher with the same topics and private
parameters (``publish_frequency``, ``ignore_timestamp``, ``use_tf_static``,
``tf_prefix``) plus ``~mode`` and ``~dh_file`` (DH or URDF mode),
``~print_rate`` and ``~print_frame`` (the pose printed live), and
``~marker_rate`` (an arrow from that pose along its z axis on
``~end_effector_marker``; with ``~label_frames``, a list of links, their
labels, and with ``~trail_length`` (m) the tool's trail, on
``~frame_markers``: ``rviz_aids``). The nodes of ``player`` (the trajectory player)
and ``teleop`` (the tool teleop) share its ``robot_model``,
``fail_configuration``, ``RateLimitedWarnings`` and ``run``.

The nodes read their parameters through ``parameters`` (typed, files found
relative to the package too), and stop on a configuration error with one
line and exit status ``respawn.CONFIGURATION_ERROR``. Their timers and
rates go on when the ROS clock jumps backwards (a bag played with
``--loop --clock``, a simulation reset).
"""

import os
import sys
import threading
import time
import traceback

import rospy
import tf2_ros
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

from ..algebra.backend import BACKEND_ENV, choose
from ..algebra.dual_quaternion import position
from ..algebra.errors import InputError
from ..algebra.quaternion import SignMemory
from ..description.dh_yaml import load_dh_table
from ..kinematics.kinematic_tree import KinematicTree
from .master_watchdog import watch_master
from .messages import arrow_marker, frame_markers, transform_stamped
from .parameters import file_parameter, read_parameter
from .rviz_aids import Trail, frame_labels
from .respawn import CONFIGURATION_ERROR
from .stopping import handle_stop_signals
from .transform_publisher import TransformPublisher, pose_header, pose_line, stale_note

# A warning with the same key is logged at most once in this many seconds.
WARNING_PERIOD = 10.0
# The printed pose repeats its column titles every this many lines.
HEADER_EVERY = 20
# The printed pose is marked stale when the last joint state that moved
# the frames is older than this (s, wall clock).
STALE_AFTER = 1.0
# The end-effector marker: magenta, a colour no mesh uses.
MARKER_RGBA = (1.0, 0.0, 1.0, 1.0)
# An arrow along the tool's z axis from its origin: longer than the flange
# is wide (0.126 m) and than the TF display's axes (0.1 m), so it shows
# whichever way the flange faces.
MARKER_LENGTH = 0.25
MARKER_SHAFT_DIAMETER = 0.02


class RateLimitedWarnings:
    """Log each kind of warning (its key) at most once per ``period``.

    On the wall clock, so that a simulated clock that stops or jumps does
    not silence it or let it flood.
    """

    def __init__(self, period=WARNING_PERIOD, clock=time.monotonic):
        self.period = period
        self.clock = clock
        self._last = {}
        self._suppressed = {}
        self._traced = set()

    def __call__(self, key, message):
        now = self.clock()
        last = self._last.get(key)
        if last is not None and now - last < self.period:
            self._suppressed[key] = self._suppressed.get(key, 0) + 1
            return
        more = self._suppressed.pop(key, 0)
        self._last[key] = now
        rospy.logwarn(message + (f" ({more} more like it since)" if more else ""))

    def exception(self, key, message):
        """In an ``except`` block: an error nobody expected (a bug). Its full
        traceback the first time for ``key``, then rate-limited one-liners."""
        if key in self._traced:
            self(key, message)
            return
        self._traced.add(key)
        self._last[key] = self.clock()
        rospy.logerr(f"{message}\n{traceback.format_exc().rstrip()}")


def fail_configuration(message):
    """Log ``message`` (one line) and exit with ``CONFIGURATION_ERROR``: the
    launch ends instead of starting the node again (``respawn``)."""
    rospy.logfatal(message)
    sys.exit(CONFIGURATION_ERROR)


def robot_model(node):
    """``(parameter name, KinematicTree)`` of ``robot_description``; ``InputError``."""
    key = rospy.search_param("robot_description") or "robot_description"
    if not rospy.has_param(key):
        raise InputError(f"no URDF: parameter {rospy.resolve_name(key)} is not set")
    tree = KinematicTree.from_urdf_string(read_parameter(key, "", str),
                                          source=rospy.resolve_name(key))
    for note in tree.urdf_warnings:
        rospy.logwarn(f"{node}: {note}")
    return key, tree


class TransformPublisherNode:

    def __init__(self):
        try:
            settings = self._configure()
        except InputError as error:
            fail_configuration(f"dq_transform_publisher: {error}")
        self.warn = RateLimitedWarnings()
        self.broadcaster = tf2_ros.TransformBroadcaster()
        self._publish_fixed(settings["publish_frequency"])
        self._fresh_at = time.monotonic()   # the last joint state that moved frames
        # The trailing edge of the throttle (TransformPublisher.flush): the
        # core is updated by the subscriber's thread and flushed by this one,
        # under one lock; a held-back state sets the time to flush
        # (monotonic), and wakes the thread only when it was idle.
        self._core_lock = threading.Lock()
        self._flush_at, self._flush_armed = 0.0, False
        self._held_stamp = (None, None)   # (float, rospy.Time) of the newest held back
        self._flush_wake = threading.Event()
        threading.Thread(target=self._trailing_edge, name="trailing edge",
                         daemon=True).start()
        self.subscriber = rospy.Subscriber("joint_states", JointState,
                                           self.on_joint_state, queue_size=100,
                                           tcp_nodelay=True)
        tree = self.core.tree
        rospy.loginfo(f"dq_transform_publisher: {tree.name}, {settings['mode']}, "
                      f"{len(tree.movable_joints)} moving and "
                      f"{len(tree.joints) - len(tree.movable_joints)} fixed joints")
        self._printed = 0
        self._signs = SignMemory()   # the printed quaternion's sign, line to line
        self._started = None   # ROS time of the first line printed
        if settings["print_rate"] > 0:
            self._every_wall(settings["print_rate"], self._print_pose, "printing the pose")
        self.frame_marker_publisher = None
        if settings["marker_rate"] > 0:
            self.marker_publisher = rospy.Publisher(
                "~end_effector_marker", Marker, queue_size=1, latch=True)
            if self.label_frames or self.trail:
                self.frame_marker_publisher = rospy.Publisher(
                    "~frame_markers", MarkerArray, queue_size=1, latch=True)
            self._marker_timer = self._every(settings["marker_rate"], self._publish_marker,
                                             "the end-effector marker")

    def _configure(self):
        """Read every parameter and the model; ``InputError`` on any problem."""
        settings = {
            "publish_frequency": read_parameter("~publish_frequency", 50.0, float),
            "print_rate": read_parameter("~print_rate", 2.0, float, minimum=0),
            "marker_rate": read_parameter("~marker_rate", 0.0, float, minimum=0)}
        ignore_timestamp = read_parameter("~ignore_timestamp", False, bool)
        self.use_tf_static = read_parameter("~use_tf_static", True, bool)
        prefix_key = rospy.search_param("tf_prefix")
        tf_prefix = read_parameter(prefix_key, "", str) if prefix_key else ""
        mode = read_parameter("~mode", "", str, choices=("dh", "urdf", ""))
        dh_file = read_parameter("~dh_file", "", str)
        print_frame = read_parameter("~print_frame", "", str)
        self.label_frames = read_parameter("~label_frames", [], list)
        trail_length = read_parameter("~trail_length", 0.0, float, minimum=0)
        self.trail = Trail(trail_length) if trail_length else None
        if mode == "dh" and not dh_file:
            raise InputError(f"parameter {rospy.resolve_name('~mode')} is dh, but "
                             f"{rospy.resolve_name('~dh_file')} (the DH table) is not set")
        description_key, tree = robot_model("dq_transform_publisher")
        chain = None
        if mode == "dh" or (not mode and dh_file):
            chain = load_dh_table(file_parameter("~dh_file", dh_file))
            settings["mode"] = f"DH mode ({dh_file})"
        else:
            settings["mode"] = "URDF mode" + (" (~dh_file ignored)" if dh_file else "")
        self.core = TransformPublisher(tree, chain, settings["publish_frequency"],
                                       ignore_timestamp, tf_prefix)
        self.print_frame = print_frame or self.core.default_print_frame()
        for key, links in (("~print_frame", [self.print_frame]),
                           ("~label_frames", self.label_frames)):
            for link in links:
                try:
                    tree.link_index(link)
                except (InputError, TypeError) as error:
                    raise InputError(f"parameter {rospy.resolve_name(key)}: "
                                     f"{error}") from None
        self.shared_params = [description_key, prefix_key]   # for the master watchdog
        return settings

    @staticmethod
    def spin():
        rospy.spin()

    def _every(self, rate, callback, what):
        """Call ``callback()`` ``rate`` times a second (ROS time), for good.

        ``reset=True``: a timer without it raises, and stops for ever, when
        the clock jumps backwards.
        """
        return rospy.Timer(rospy.Duration(1.0 / rate), self._guarded(callback, what),
                           reset=True)

    def _every_wall(self, rate, callback, what):
        """Call ``callback()`` ``rate`` times a second of wall time, in a
        thread of its own: the printed pose goes on, stale, when a simulated
        clock stops (a bag ended), where a ROS timer stopped with it (and,
        started before the first /clock, fired twice when it came)."""
        tick = self._guarded(callback, what)

        def run():
            due = time.monotonic()
            while not rospy.is_shutdown():
                due += 1.0 / rate
                delay = due - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                else:   # behind (a stalled machine): go on from now, no burst
                    due = time.monotonic()
                tick(None)
        threading.Thread(target=run, name=what, daemon=True).start()

    def _guarded(self, callback, what):
        """A timer callback that logs an exception of ``callback`` (its
        traceback the first time) instead of ending the timer's thread."""
        def tick(_event):
            try:
                callback()
            except Exception as error:  # a bug: never stop the timer for it
                self.warn.exception(("exception", what, type(error).__name__),
                                    f"dq_transform_publisher: {what}: {error!r}")
        return tick

    def _publish_fixed(self, frequency):
        fixed = self.core.fixed_transforms()
        if self.use_tf_static:
            self.static_broadcaster = tf2_ros.StaticTransformBroadcaster()
            stamp = rospy.Time.now()
            self.static_broadcaster.sendTransform(
                [transform_stamped(p, c, dq, stamp) for p, c, dq in fixed])
        elif fixed and frequency > 0:
            # robot_state_publisher's way: on /tf, half a second ahead.
            def send():
                stamp = rospy.Time.now() + rospy.Duration(0.5)
                self.broadcaster.sendTransform(
                    [transform_stamped(p, c, dq, stamp) for p, c, dq in fixed])
            self._fixed_timer = self._every(frequency, send, "the fixed frames")

    def on_joint_state(self, message):
        try:
            now = rospy.Time.now()
            stamp = message.header.stamp
            with self._core_lock:
                update = self.core.update(message.name, message.position,
                                          stamp.to_sec(), now.to_sec())
                if update.trailing_in is not None:
                    # the message's own stamp, which float seconds only approximate
                    self._held_stamp = (update.stamp, stamp)
                    self._flush_at = time.monotonic() + update.trailing_in
                    if not self._flush_armed:
                        self._flush_armed = True
                        self._flush_wake.set()
            for key, text in update.warnings:
                self.warn(key, f"dq_transform_publisher: {text}")
            if update.stamp != stamp.to_sec():   # a zero stamp: now
                stamp = now
            self._send(update, stamp)
        except Exception as error:  # a bad message must never stop the node
            self.warn.exception(("exception", type(error).__name__),
                                f"dq_transform_publisher: dropped a JointState: {error!r}")

    def _send(self, update, stamp):
        if update.transforms:
            self.broadcaster.sendTransform(
                [transform_stamped(p, c, dq, stamp) for p, c, dq in update.transforms])
            self._fresh_at = time.monotonic()

    def _trailing_edge(self):
        """Publish the joint states the throttle held back when they fall
        due and no later one has come (the thread of ``__init__``)."""
        while not rospy.is_shutdown():
            if not self._flush_wake.wait(1.0):
                continue
            self._flush_wake.clear()
            try:
                while True:
                    with self._core_lock:
                        wait = self._flush_at - time.monotonic()
                        if wait <= 0:   # (a newer state may have moved it on)
                            self._flush_armed = False
                            updates, newest = self.core.flush(), self._held_stamp
                            break
                    time.sleep(wait)
                for update in updates:
                    for key, text in update.warnings:
                        self.warn(key, f"dq_transform_publisher: {text}")
                    self._send(update, newest[1] if update.stamp == newest[0]
                               else rospy.Time.from_sec(update.stamp))
            except Exception as error:  # a bug: never stop the thread for it
                self.warn.exception(("exception", "trailing edge", type(error).__name__),
                                    f"dq_transform_publisher: trailing edge: {error!r}")

    def _publish_marker(self):
        """An arrow from where the dual-quaternion FK puts the printed frame,
        along its z axis, expressed in the root link, so it does not depend
        on that frame's TF."""
        positions = self.core.latest_positions   # one snapshot, read once
        if not positions:
            return
        root = self.core.frame(self.core.tree.root)
        tool = self.core.pose_of(self.print_frame, positions)
        self.marker_publisher.publish(arrow_marker(
            root, tool, rospy.Time(0), MARKER_LENGTH, MARKER_SHAFT_DIAMETER, MARKER_RGBA))
        if self.frame_marker_publisher is not None:
            if self.trail is not None:
                self.trail.add(position(tool))
            labels = frame_labels([(link, position(self.core.pose_of(link, positions)))
                                   for link in self.label_frames])
            self.frame_marker_publisher.publish(frame_markers(
                root, labels, self.trail.points if self.trail else []))

    def _print_pose(self):
        fresh_at = self._fresh_at
        positions = self.core.latest_positions   # one snapshot, read once
        if not positions:
            return
        now = rospy.get_time()
        if now == 0.0:   # (use_sim_time, no /clock yet: no time to count t from)
            return
        if self._started is None or now < self._started:
            self._started = now   # (the clock jumped back: t counts from there)
        if self._printed % HEADER_EVERY == 0:
            print(pose_header(self.print_frame, self.core.frame(self.core.tree.root)),
                  flush=True)
        self._printed += 1
        line = pose_line(now - self._started,
                         self.core.pose_of(self.print_frame, positions), self._signs)
        age = time.monotonic() - fresh_at
        print(line + stale_note(age) if age > STALE_AFTER else line, flush=True)


def run(node_class, name):
    """``init_node``, build the node, run it; what every script in scripts/ does."""
    if not os.environ.get(BACKEND_ENV):
        # A node's work per message is a handful of transforms on floats:
        # the compiled backend saves about 2 us of the 11-18 us the core
        # spends on a LIRL15 joint state (of about 230 us a message takes
        # through rospy, p50), and costs numba's import, its kernels'
        # loading and about 100 MiB (measured: 43 MiB against 140 MiB of
        # resident memory). So numpy, unless DQ_FK_BACKEND says otherwise.
        choose("numpy")
    handle_stop_signals()
    rospy.init_node(name, disable_signals=True)
    try:
        node = node_class()
        watch_master(node.shared_params)   # a thread of its own
        node.spin()
    except rospy.ROSInterruptException:
        pass
    except rospy.ROSException:
        # (a publish between the shutdown closing the topics and saying so)
        if not rospy.core.is_shutdown_requested():
            raise
