"""The collision monitor node: will the arm, as the joint states put it, hit anything?

A node of its own (``scripts/collision_monitor``, started by
``display.launch``), so that its checks never slow the transform
publisher: it keeps the newest ``joint_states`` message and checks it at
``~rate`` (``collision_monitor.CollisionMonitor``). It publishes

* ``~scene_markers`` (``visualization_msgs/MarkerArray``, latched): the
  obstacles of ``~scene``, in the root link;
* ``~clearance`` (``std_msgs/Float64``, m; negative: the deepest
  penetration) and ``~in_collision`` (``std_msgs/Bool``) after each check;
* ``~closest_pair`` (``visualization_msgs/Marker``, latched): a line
  between the nearest points of the closest pair, green, orange within
  ``~warning_distance``, red in collision;
* ``~link_markers`` (``MarkerArray``, latched): the collision geometry of
  each link that collides (red), in the link's own frame, so that it moves
  with /tf; the others are deleted. Links that are only near are not drawn:
  LIRL15's wrist links are 2 to 3 cm apart at home, and their geometry,
  drawn around the tool, took the clicks meant for the teleop's marker
  (RViz picks the nearest thing drawn); the line turns orange instead.

Parameters: ``~scene`` (a scene file; '' for none), ``~spheres`` (the
sphere file; default ``config/<robot>_spheres.yaml`` of the package), the
SRDF from ``robot_description_semantic`` as MoveIt loads it, else ``~srdf``
(a file), ``~rate`` (30 Hz), ``~warning_distance`` (0.05 m). The sphere
and scene files are read again when they change on disk.
"""


import rospy
from std_msgs.msg import Bool, Float64
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

from ..algebra.backend import numba_available
from ..algebra.errors import InputError
from ..collision.model import file_stamp
from ..collision.scene import Scene
from ..description.collision_files import collision_model_from_text
from ..description.scene_files import read_scene
from ..description.sphere_files import read_spheres
from ..description.urdf_reader import read_urdf
from ..kinematics.trajectory import held_value
from .collision_monitor import DEFAULT_WARNING, CollisionMonitor
from .messages import deleted_marker, line_marker, shape_marker
from .nodes import RateLimitedWarnings, fail_configuration
from .parameters import file_parameter, read_parameter

SCENE_RGBA = (0.55, 0.6, 0.65, 0.6)
# The sphere checks run compiled when numba is there, whatever the node's
# kinematics use: on numpy one check of LIRL15 in its cell costs ~10 ms.
COLLISION_BACKEND = "numba" if numba_available() else "numpy"
FLOOR_RGBA = (0.45, 0.45, 0.45, 0.25)
COLLIDING_RGBA = (1.0, 0.0, 0.0, 0.8)
WARNED_RGBA = (1.0, 0.55, 0.0, 0.7)
CLEAR_RGBA = (0.1, 0.8, 0.2, 0.9)
LINE_WIDTH = 0.005
RELOAD_EVERY = 1.0    # s between looks at the sphere and scene files


def collision_from_parameters(node):
    """``(CollisionModel, Scene, scene file or None, shared parameter names)``
    from the node's parameters (see the module's docstring); ``InputError``
    on any problem."""
    key = rospy.search_param("robot_description") or "robot_description"
    if not rospy.has_param(key):
        raise InputError(f"no URDF: parameter {rospy.resolve_name(key)} is not set")
    xml = read_parameter(key, "", str)
    robot = read_urdf(xml, rospy.resolve_name(key)).tree.name
    spheres = read_parameter("~spheres", "", str)
    if spheres:
        spheres = file_parameter("~spheres", spheres)
    else:
        try:
            spheres = file_parameter("~spheres", f"config/{robot}_spheres.yaml")
        except InputError:
            rospy.logwarn(f"{node}: no sphere file config/{robot}_spheres.yaml: fitting "
                          f"spheres to the meshes (write the file with dq-fk spheres)")
            spheres = None
    semantic = rospy.search_param("robot_description_semantic")
    srdf_text = read_parameter(semantic, "", str) if semantic else ""
    srdf = read_parameter("~srdf", "", str)
    srdf = file_parameter("~srdf", srdf) if srdf and not srdf_text else None
    if not (srdf or srdf_text):
        rospy.logwarn(f"{node}: no SRDF (robot_description_semantic, ~srdf): "
                      f"self-collision skips the adjacent links only")
    model = collision_model_from_text(xml, rospy.resolve_name(key), spheres=spheres,
                                      srdf=srdf, srdf_text=srdf_text or None,
                                      srdf_source=rospy.resolve_name(semantic or "~srdf"))
    path = read_parameter("~scene", "", str)
    scene_file = file_parameter("~scene", path) if path else None
    scene = read_scene(scene_file) if scene_file else Scene(source="no scene")
    model.pair_names(scene)       # a scene that names what the robot lacks: refused now
    model.clearance(model.tree.check_configuration(
        [held_value(j) for j in model.tree.commanded_joints]), scene,
        backend=COLLISION_BACKEND)    # the meshes, FCL and the kernels made now
    return model, scene, scene_file, [k for k in (key, semantic) if k]


class CollisionMonitorNode:
    """The node of ``scripts/collision_monitor`` (see the module's docstring)."""

    def __init__(self):
        try:
            rate = read_parameter("~rate", 30.0, float, above=0)
            warning = read_parameter("~warning_distance", DEFAULT_WARNING, float, minimum=0)
            self.model, scene, self.scene_file, shared = \
                collision_from_parameters("collision_monitor")
            self.core = CollisionMonitor(self.model, scene, warning, COLLISION_BACKEND)
        except InputError as error:
            fail_configuration(f"collision_monitor: {error}")
        self.root = self.model.tree.root
        self.shared_params = shared     # for the master watchdog
        self.warn = RateLimitedWarnings()
        self._scene_stamp = file_stamp(self.scene_file)
        self._shown = {}             # link -> colour shown
        self.scene_publisher = rospy.Publisher("~scene_markers", MarkerArray, queue_size=1,
                                               latch=True)
        self.link_publisher = rospy.Publisher("~link_markers", MarkerArray, queue_size=1,
                                              latch=True)
        self.line_publisher = rospy.Publisher("~closest_pair", Marker, queue_size=1, latch=True)
        self.clearance_publisher = rospy.Publisher("~clearance", Float64, queue_size=1)
        self.collision_publisher = rospy.Publisher("~in_collision", Bool, queue_size=1)
        self._publish_scene()
        rospy.Subscriber("joint_states", JointState, self._on_joint_state, queue_size=1,
                         tcp_nodelay=True)
        self._timer = rospy.Timer(rospy.Duration(1.0 / rate), self._tick, reset=True)
        self._reload_timer = rospy.Timer(rospy.Duration(RELOAD_EVERY), self._reload, reset=True)
        rospy.loginfo(f"collision_monitor: {len(self.model.links)} links, "
                      f"{len(self.core.scene)} objects ({self.scene_file or 'no scene'}), "
                      f"{len(self.model.pair_names(self.core.scene))} pairs, {rate:g} Hz")

    def _on_joint_state(self, message):
        self.core.take(message.name, message.position)

    def _tick(self, _event):
        try:
            report = self.core.check()
        except Exception as error:   # never stop checking for one bad state
            self.warn.exception(("check", type(error).__name__),
                                f"collision_monitor: check failed: {error!r}")
            return
        if report is None:
            return
        clearance = report.clearance
        self.clearance_publisher.publish(Float64(data=float(clearance.distance)))
        self.collision_publisher.publish(Bool(data=report.in_collision))
        now = rospy.Time.now()
        if clearance.pair is not None:
            rgba = COLLIDING_RGBA if report.in_collision else (
                WARNED_RGBA if clearance.distance < self.core.warning else CLEAR_RGBA)
            self.line_publisher.publish(line_marker(self.root, "closest_pair",
                                                    clearance.points, LINE_WIDTH, rgba, now))
        self._publish_links(report, now)

    def _publish_links(self, report, now):
        wanted = {link: COLLIDING_RGBA for link in report.colliding}
        if wanted == self._shown:
            return
        markers = MarkerArray()
        geometry = self.model.geometry()
        for link in self.model.links:
            for k, part in enumerate(geometry.get(link, [])):
                if link in wanted:
                    markers.markers.append(shape_marker(link, f"link {link}", k, part.shape,
                                                        part.pose, wanted[link], now))
                elif link in self._shown:
                    markers.markers.append(deleted_marker(link, f"link {link}", k, now))
        self._shown = wanted
        self.link_publisher.publish(markers)

    def _publish_scene(self):
        markers = MarkerArray()
        now = rospy.Time.now()
        markers.markers.append(Marker(action=Marker.DELETEALL))
        for k, obstacle in enumerate(self.core.scene):
            frame = obstacle.frame or self.root
            rgba = FLOOR_RGBA if type(obstacle.shape).__name__ == "HalfSpace" else SCENE_RGBA
            markers.markers.append(shape_marker(frame, obstacle.name, k, obstacle.shape,
                                                obstacle.part.pose, rgba, now))
        self.scene_publisher.publish(markers)

    def _reload(self, _event):
        try:
            if self.model.reload_if_changed(read_spheres):
                rospy.loginfo(f"collision_monitor: read {self.model.spheres_file} again")
            stamp = file_stamp(self.scene_file)
            if stamp != self._scene_stamp:
                self._scene_stamp = stamp
                scene = read_scene(self.scene_file)
                self.model.pair_names(scene)
                self.core.scene = scene
                self._publish_scene()
                rospy.loginfo(f"collision_monitor: read {self.scene_file} again")
        except InputError as error:   # keep the last good files
            self.warn(("reload", str(error)), f"collision_monitor: {error}; keeping the "
                                              f"files read before")

    @staticmethod
    def spin():
        rospy.spin()

