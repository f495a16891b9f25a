"""RViz draws what the dual-quaternion FK computes: screenshots checked pixel by pixel.

One RViz, full screen on a virtual display of its own (Xvfb, software
OpenGL), started through launch/render.launch by ``dq_fk.render.scene.Scene``
with a ROS master of its own; joint_state_publisher holds one known
configuration after another. At each:

* the magenta arrow that the transform publisher draws from the tool pose
  computed by its dual-quaternion FK along the tool's z axis, published in
  base_link as two points (so no TF of the tool reaches it), shows on
  screen: its pixels lie inside the pinhole projection (RViz's Orbit
  camera) of the arrow at the oracle's tool pose, its far end within
  ``TIP_TOLERANCE`` pixels of the projection's, and where it points
  towards the camera it covers most of its projection. One configuration
  has the flange turned away from the camera, where a marker at the tool
  origin is hidden by the flange; the arrow must show there too. The pose
  comes from an oracle that shares no code with dq_fk: the DH table read
  here and multiplied out as 4x4 matrices (test/oracle.py);
* the cyan flange disc of link_6, which RViz places through TF (every
  joint's rotation, sent to RViz in ROS's (x, y, z, w) order), is drawn
  inside the projection of the flange's triangles and, where it faces the
  camera, covers most of it, so the flange sits at the marker;
* the colours of the links (orange link_1, amber link_3, green link_5, blue
  link_6) show, each inside the projection of its own mesh.

The next configuration moves all of these, and the same checks hold there.
A swapped quaternion order at the ROS boundary, TF frames that disagree with
the drawn arm, or an RViz that draws nothing fail it. The camera model
itself is checked first, with RViz drawing the grid alone: where the grid's
border lines are drawn against where the projection puts them.

Nothing here uses dq_fk's algebra: mesh triangles come from the COLLADA
files (xml.etree), poses from the oracle, the projection is written out
below. ``DQ_FK_RENDER_TEST_IMAGES=<folder>`` keeps every screenshot.
"""

import math
import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import yaml

from oracle import dh_matrix

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DH_TABLE = os.path.join(ROOT, "config", "lirl15_dh.yaml")
RVIZ_CONFIG = os.path.join(ROOT, "rviz", "render.rviz")
MESHES = os.path.join(ROOT, "meshes", "visual")
NS = {"c": "http://www.collada.org/2005/11/COLLADASchema"}

SIZE = (640, 480)
# The camera: an Orbit view, as project() below models it.
CAMERA = dict(distance=1.9, yaw=0.45, pitch=0.35, focal=(0.45, 0.1, 0.8),
              fov=0.785398)
# Joint values (rad), each joint away from zero: A, B, C with the flange
# facing the camera (B straight at it), D with the tool pointing down and
# away from it, so the flange hides its face.
CONFIGURATIONS = {
    "A": [0.3, 0.2, -0.4, 0.5, -0.9, 0.7],
    "B": [math.pi / 4, math.pi / 6, -math.pi / 6, math.pi / 3, -math.pi / 4, math.pi / 2],
    "C": [-0.4, -0.3, 0.2, -0.6, -0.8, -1.1],
    "D": [-0.3, 0.3, 0.4, 0.1, 1.3, 0.2],
}
JOINTS = [f"joint_{i}" for i in range(1, 7)]

# Colours of the meshes and the marker (tests/test_meshes.py checks the meshes).
FLANGE_CYAN = (0.0, 0.85, 0.85)
MARKER_MAGENTA = (1.0, 0.0, 1.0)
LINK_COLOURS = {"link_1": (0.95, 0.45, 0.05), "link_3": (0.95, 0.65, 0.10),
                "link_5": (0.20, 0.55, 0.30), "link_6": (0.10, 0.35, 0.80)}
CHROMA_TOLERANCE = math.radians(4.0)   # angle between a pixel's RGB and the colour's
MIN_BRIGHTNESS = 40                    # shadows darker than this are not classified
BACKGROUND = (48, 48, 48)              # rviz/render.rviz's Background Color

# The node's marker (ros/nodes.py, ros/messages.arrow_marker): an arrow from
# the tool origin along the tool's z axis, its head 2.5 shafts wide, 3 long.
ARROW_LENGTH = 0.25         # m
ARROW_SHAFT = 0.02          # m, diameter
ARROW_HEAD = 0.05           # m, diameter of the head's base
ARROW_HEAD_LENGTH = 0.06    # m
TIP_TOLERANCE = 2.5         # px, far end of the magenta against the projected arrow's
MIN_AXIS = 15               # px: an arrow seen more end-on than this has no far end
FLANGE_TOLERANCE = 4.0      # px, cyan centre against the projected flange disc
INSIDE = 0.95               # share of a colour's pixels inside its own mesh's projection
COVERED = 0.6               # share of the flange's projection drawn cyan (or marker)
MIN_PIXELS = 15             # a colour counts as shown with this many pixels
MARGIN = 2                  # px grown round each projected silhouette
GRID_TOLERANCE = 2.0        # px, grid corner against its projection

STARTUP_DEADLINE = 60.0     # s for RViz to come up (two tries inside Scene.start)
CONFIGURATION_DEADLINE = 30.0


# ------------------------------------------------------------ the oracle side

_PI = re.compile(r"([+-]?)(\d+(?:\.\d*)?)?\*?pi(?:/(\d+(?:\.\d*)?))?")


def _number(value):
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    match = _PI.fullmatch(str(value).replace(" ", ""))
    if not match:
        return float(value)
    sign, factor, divisor = match.groups()
    result = float(factor or 1.0) * math.pi / float(divisor or 1.0)
    return -result if sign == "-" else result


def link_poses(q):
    """4x4 pose of base_link, link_1 .. link_6 (the DH frames) in base_link."""
    with open(DH_TABLE, encoding="utf-8") as stream:
        table = yaml.safe_load(stream)
    assert table["convention"] == "standard"
    assert table["units"] == {"length": "m", "angle": "rad"}
    poses = {"base_link": np.eye(4)}
    pose = np.eye(4)
    for i, (row, value) in enumerate(zip(table["joints"], q), start=1):
        assert row["type"] == "revolute"
        pose = pose @ dh_matrix(_number(row["theta_offset"]) + value, _number(row["d"]),
                                _number(row["a"]), _number(row["alpha"]))
        poses[f"link_{i}"] = pose
    poses["tool0"] = pose          # the URDF fixes tool0 to link_6 at identity
    return poses


def mesh_triangles(body, colour=None):
    """(t, 3, 3) triangle corners of a visual mesh in its link frame."""
    root = ET.parse(os.path.join(MESHES, f"{body}.dae")).getroot()
    ids = {e.get("id"): e for e in root.iter() if e.get("id")}
    for matrix in root.iter(f"{{{NS['c']}}}matrix"):
        assert np.allclose(np.array(matrix.text.split(), float), np.eye(4).ravel())
    colours = {}
    for material in root.iterfind("c:library_materials/c:material", NS):
        effect = ids[material.find("c:instance_effect", NS).get("url")[1:]]
        rgb = effect.find(".//c:diffuse/c:color", NS).text.split()[:3]
        colours[material.get("id")] = tuple(float(v) for v in rgb)
    bindings = {b.get("symbol"): b.get("target")[1:]
                for b in root.iter(f"{{{NS['c']}}}instance_material")}
    chunks = []
    for mesh in root.iter(f"{{{NS['c']}}}mesh"):
        source = mesh.find("c:vertices/c:input[@semantic='POSITION']", NS).get("source")
        points = np.array(ids[source[1:]].find("c:float_array", NS).text.split(),
                          float).reshape(-1, 3)
        for triangles in mesh.iterfind("c:triangles", NS):
            material = bindings.get(triangles.get("material"), triangles.get("material"))
            if colour is not None and not np.allclose(colours[material], colour, atol=1e-3):
                continue
            inputs = triangles.findall("c:input", NS)
            stride = max(int(i.get("offset")) for i in inputs) + 1
            offset = next(int(i.get("offset")) for i in inputs if i.get("semantic") == "VERTEX")
            index = np.array(triangles.find("c:p", NS).text.split(), int).reshape(-1, stride)
            chunks.append(points[index[:, offset]].reshape(-1, 3, 3))
    assert chunks, f"{body}: no triangles of colour {colour}"
    return np.concatenate(chunks)


def camera_eye(camera=CAMERA):
    """Where RViz's Orbit camera is: focal + distance * (cos yaw cos pitch,
    sin yaw cos pitch, sin pitch), in base_link."""
    yaw, pitch = camera["yaw"], camera["pitch"]
    return np.array(camera["focal"], float) + camera["distance"] * np.array(
        [math.cos(yaw) * math.cos(pitch), math.sin(yaw) * math.cos(pitch), math.sin(pitch)])


def project(points, camera=CAMERA, size=SIZE):
    """Pixel coordinates (x right, y down; pixel centres at +0.5) of points
    in base_link through RViz's Orbit camera (``camera_eye``), looking at the
    focal point with z up, vertical field of view ``fov`` over the panel
    height."""
    focal = np.array(camera["focal"], float)
    eye = camera_eye(camera)
    forward = (focal - eye) / np.linalg.norm(focal - eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    width, height = size
    scale = 0.5 * height / math.tan(0.5 * camera["fov"])
    v = np.asarray(points, float) - eye
    depth = v @ forward
    assert np.all(depth > 0.05), "a point behind the camera"
    return np.stack([0.5 * width + scale * (v @ right) / depth,
                     0.5 * height - scale * (v @ up) / depth], axis=-1)


def silhouette(triangles_in_base, size=SIZE, margin=MARGIN):
    """Boolean (h, w) mask of the projected triangles, grown by ``margin`` px."""
    from PIL import Image, ImageDraw, ImageFilter
    corners = project(triangles_in_base.reshape(-1, 3)).reshape(-1, 3, 2)
    image = Image.new("L", size, 0)
    draw = ImageDraw.Draw(image)
    for triangle in corners:
        draw.polygon([tuple(p) for p in triangle], fill=255)
    if margin:
        image = image.filter(ImageFilter.MaxFilter(2 * margin + 1))
    return np.asarray(image) > 0


def arrow_triangles(pose_tool, sides=32):
    """(t, 3, 3) triangles of the marker arrow in base_link: a cylinder from
    the tool origin along the tool's z axis, then a cone to the tip."""
    start, axis = pose_tool[:3, 3], pose_tool[:3, 2]
    across = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
    across /= np.linalg.norm(across)
    other = np.cross(axis, across)
    angles = np.linspace(0.0, 2 * math.pi, sides + 1)
    ring = np.cos(angles)[:, None] * across + np.sin(angles)[:, None] * other
    neck = start + (ARROW_LENGTH - ARROW_HEAD_LENGTH) * axis
    tip = start + ARROW_LENGTH * axis
    low, high = start + 0.5 * ARROW_SHAFT * ring, neck + 0.5 * ARROW_SHAFT * ring
    head = neck + 0.5 * ARROW_HEAD * ring
    triangles = []
    for i in range(sides):
        triangles += [(low[i], low[i + 1], high[i]), (high[i], low[i + 1], high[i + 1]),
                      (start, low[i], low[i + 1]), (neck, head[i], head[i + 1]),
                      (head[i], head[i + 1], tip)]
    return np.array(triangles)


def far_end(mask, origin, direction):
    """How far (px) a mask reaches from ``origin`` along ``direction``."""
    ys, xs = np.nonzero(mask)
    return float(np.max((np.stack([xs, ys], axis=-1) + 0.5 - origin) @ direction))


def in_base(pose, triangles):
    return triangles @ pose[:3, :3].T + pose[:3, 3]


def colour_mask(pixels, rgb):
    """Pixels whose colour points the way of ``rgb`` (any brightness)."""
    colour = np.array(rgb, float) / np.linalg.norm(rgb)
    values = pixels.astype(float)
    norm = np.linalg.norm(values, axis=-1)
    cosine = (values @ colour) / np.maximum(norm, 1e-9)
    return (norm >= MIN_BRIGHTNESS) & (cosine >= math.cos(CHROMA_TOLERANCE))


def centre(mask):
    ys, xs = np.nonzero(mask)
    return np.array([xs.mean() + 0.5, ys.mean() + 0.5])


# ------------------------------------------------------------ RViz

@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    if shutil.which("rospack") is None or subprocess.run(
            ["rospack", "find", "lirl15"], capture_output=True, timeout=60).returncode:
        pytest.skip("needs the catkin workspace: run through ./run test")
    from dq_fk.render.camera import OrbitView
    from dq_fk.render.dependencies import missing_message, missing_programs
    from dq_fk.render.errors import RenderError
    from dq_fk.render.rviz_config import configure, load_rviz_config
    from dq_fk.render.scene import Scene
    missing = missing_programs()
    assert not missing, missing_message(missing)
    base = load_rviz_config(RVIZ_CONFIG)
    view = OrbitView(distance=CAMERA["distance"], yaw=CAMERA["yaw"],
                     pitch=CAMERA["pitch"], focal=CAMERA["focal"], fov=CAMERA["fov"])
    config = configure(base, view, SIZE, {"TF": False, "Grid": True}, trail=False)
    grid_only = configure(base, view, SIZE, {
        "TF": False, "Grid": True, "RobotModel": False, "EndEffectorMarker": False},
        trail=False)
    work = str(tmp_path_factory.mktemp("rviz"))
    with Scene(config, SIZE, anti_aliasing=False, work_dir=work) as running:
        try:
            running.start(timeout=STARTUP_DEADLINE)
        except RenderError as error:
            pytest.fail(f"RViz did not start: {error} (logs: {running.log_dir})")
        running.shown = None
        running.arm_config, running.grid_config = config, grid_only
        yield running


def keep(image, name):
    folder = os.environ.get("DQ_FK_RENDER_TEST_IMAGES")
    if folder:
        os.makedirs(folder, exist_ok=True)
        image.save(os.path.join(folder, f"{name}.png"))


def show(scene, name, q):
    """Hold ``q`` and return the first steady screenshot that shows the
    marker and differs from the previous configuration's."""
    from dq_fk.render.errors import RenderError
    previous = None
    if scene.shown is None or list(q) != scene.shown[0]:
        scene.hold(JOINTS, q)
        previous = scene.shown and scene.shown[1]

    def drawn(image):
        marker = colour_mask(np.asarray(image), MARKER_MAGENTA).sum() >= MIN_PIXELS
        return marker and (previous is None or
                           np.any(np.asarray(image) != np.asarray(previous)))
    try:
        image = scene.wait_for(drawn, CONFIGURATION_DEADLINE, f"configuration {name}")
    except RenderError as error:
        last = scene.grab()
        keep(last, f"configuration_{name}_timeout")
        pytest.fail(f"configuration {name}: {error}; RViz drew nothing like it "
                    f"(magenta pixels: {colour_mask(np.asarray(last), MARKER_MAGENTA).sum()})")
    scene.shown = (list(q), image)
    keep(image, f"configuration_{name}")
    return np.asarray(image)


def grid_pixels(pixels):
    """Pixels of the grid's lines: all that is not background when RViz draws
    the grid alone."""
    return np.any(pixels != np.array(BACKGROUND, np.uint8), axis=-1)


def test_the_camera_model_puts_the_grid_where_rviz_draws_it(scene):
    """The projection used below, checked on something that needs no FK: the
    grid alone (RViz reloaded without the arm and the marker; 12 cells of
    0.25 m in base_link's xy plane) has its outer lines at x, y = +-1.5 m.
    Each point where a grid line meets the border, if on screen, has a line
    pixel within GRID_TOLERANCE px of its projection, and a point 0.2 m
    further out has none within 3 px."""
    from dq_fk.render.errors import RenderError
    scene.load_config(scene.grid_config)
    try:
        image = scene.wait_for(
            lambda image: grid_pixels(np.asarray(image)).sum() > 2000 and not colour_mask(
                np.asarray(image), LINK_COLOURS["link_1"]).any(),
            CONFIGURATION_DEADLINE, "the grid alone")
    except RenderError as error:
        pytest.fail(f"RViz did not draw the grid alone: {error}")
    finally:
        scene.load_config(scene.arm_config)
        scene.shown = None
    keep(image, "grid")
    lines = grid_pixels(np.asarray(image))
    ys, xs = np.nonzero(lines)
    ticks = np.arange(-1.5, 1.51, 0.25)
    border = [(x, y) for x in (-1.5, 1.5) for y in ticks] + \
             [(x, y) for y in (-1.5, 1.5) for x in ticks[1:-1]]
    checked, worst = 0, 0.0
    for x, y in border:
        outward = np.array([x, y]) / np.abs([x, y]).max() * 0.2 * (np.abs([x, y]) == 1.5)
        (u, v), (uo, vo) = project([(x, y, 0.0), (x + outward[0], y + outward[1], 0.0)])
        if not (4 <= u < SIZE[0] - 4 and 4 <= v < SIZE[1] - 4 and
                4 <= uo < SIZE[0] - 4 and 4 <= vo < SIZE[1] - 4):
            continue
        near = np.hypot(xs + 0.5 - u, ys + 0.5 - v).min()
        beyond = np.hypot(xs + 0.5 - uo, ys + 0.5 - vo).min()
        assert near <= GRID_TOLERANCE, (
            f"grid border point ({x}, {y}): nearest line pixel {near:.1f} px from its "
            f"projection ({u:.1f}, {v:.1f})")
        assert beyond > 3.0, (
            f"a grid line drawn 0.2 m outside the grid at ({x}, {y}): the camera "
            f"model is off")
        checked, worst = checked + 1, max(worst, near)
    assert checked >= 5, f"only {checked} grid border points on screen: the camera moved?"
    print(f"grid: {checked} border points, worst {worst:.2f} px")


@pytest.mark.parametrize("name", list(CONFIGURATIONS))
def test_rviz_draws_the_arm_where_the_fk_puts_it(scene, name):
    q = CONFIGURATIONS[name]
    pixels = show(scene, name, q)
    poses = link_poses(q)
    failures, report = [], []

    # The marker: the arrow at the FK tool pose, projected.
    marker = colour_mask(pixels, MARKER_MAGENTA)
    # Does the tool's z axis (the flange's face, the arrow) point to the camera?
    facing = (camera_eye() - poses["tool0"][:3, 3]) @ poses["tool0"][:3, 2] > 0
    arrow = arrow_triangles(poses["tool0"])
    if marker.sum() < MIN_PIXELS:
        failures.append("no magenta marker on screen")
    else:
        inside = float((marker & silhouette(arrow)).sum() / marker.sum())
        start, end = project([poses["tool0"][:3, 3],
                              poses["tool0"][:3, 3] + ARROW_LENGTH * poses["tool0"][:3, 2]])
        report.append(f"marker: {marker.sum()} px, {inside:.0%} inside the arrow's projection")
        if inside < INSIDE:
            failures.append(f"{inside:.0%} of the magenta pixels lie in the projection of "
                            f"the arrow at the FK tool pose (want {INSIDE:.0%})")
        on_screen = np.all((end >= 3) & (end <= np.array(SIZE) - 3))
        if np.linalg.norm(end - start) >= MIN_AXIS and on_screen:
            direction = (end - start) / np.linalg.norm(end - start)
            tight = silhouette(arrow, margin=0)
            tip_error = far_end(marker, start, direction) - far_end(tight, start, direction)
            report.append(f"its far end {tip_error:+.2f} px")
            if abs(tip_error) > TIP_TOLERANCE:
                failures.append(f"the magenta arrow ends {tip_error:+.1f} px from where the "
                                f"arrow at the FK tool pose ends, along its projection")
        elif not on_screen:
            report.append("its far end off screen")
        if facing:   # pointing at the camera: nothing hides it
            tight = silhouette(arrow, margin=0)
            covered = float((marker & tight).sum() / tight.sum())
            report.append(f"covering {covered:.0%} of it")
            if covered < COVERED:
                failures.append(f"the magenta covers {covered:.0%} of the projected arrow "
                                f"(want {COVERED:.0%})")

    # The flange: drawn through TF, inside its projection, covering it.
    flange = colour_mask(pixels, FLANGE_CYAN)
    disc = in_base(poses["link_6"], mesh_triangles("link_6", FLANGE_CYAN))
    region, tight = silhouette(disc), silhouette(disc, margin=0)
    if flange.sum() < MIN_PIXELS:
        failures.append("no cyan flange on screen")
    else:
        inside = float((flange & region).sum() / flange.sum())
        covered = float(((flange | marker) & tight).sum() / tight.sum())
        flange_error = float(np.linalg.norm(centre(flange) - centre(tight)))
        report.append(f"flange centre {flange_error:.2f} px, {inside:.0%} of it inside "
                      f"the projection, covering {covered:.0%}")
        if not facing:   # the flange turned away: the wrist may hide it
            report[-1] = f"flange turned away, {inside:.0%} of it inside the projection"
            covered, flange_error = COVERED, 0.0
        if inside < INSIDE or covered < COVERED or flange_error > FLANGE_TOLERANCE:
            failures.append(
                f"{inside:.0%} of the cyan pixels lie in the flange's projection (want "
                f"{INSIDE:.0%}), {covered:.0%} of it is drawn (want {COVERED:.0%}); cyan "
                f"centre {centre(flange).round(1)}, projected {centre(tight).round(1)}, "
                f"{flange_error:.1f} px apart (want {FLANGE_TOLERANCE:g})")

    # The links' colours, each inside its own mesh's projection. A link may
    # hide behind others; all but one must show.
    shares = {}
    for body, rgb in LINK_COLOURS.items():
        mask = colour_mask(pixels, rgb)
        if mask.sum() >= MIN_PIXELS:
            shape = in_base(poses[body], mesh_triangles(body, rgb))
            shares[body] = float((mask & silhouette(shape)).sum() / mask.sum())
    report.append("links inside their projection: "
                  + ", ".join(f"{b} {s:.0%}" for b, s in shares.items()))
    if len(shares) < len(LINK_COLOURS) - 1:
        failures.append(f"only {', '.join(shares) or 'no'} link colours show")
    bad = {body: share for body, share in shares.items() if share < INSIDE}
    if bad:
        failures.append("colour drawn outside its link's projection: "
                        + ", ".join(f"{b} {s:.0%} inside" for b, s in bad.items()))
    print(f"{name}: " + "; ".join(report))
    assert not failures, f"configuration {name} {q}: " + "; ".join(failures)


def test_the_configurations_are_far_apart():
    """Each configuration moves the tool by many pixels from the others, so
    passing at one cannot be passing at another by accident."""
    points = {name: project(link_poses(q)["tool0"][:3, 3])
              for name, q in CONFIGURATIONS.items()}
    names = list(points)
    for i, first in enumerate(names):
        for second in names[i + 1:]:
            assert np.linalg.norm(points[first] - points[second]) > 40
