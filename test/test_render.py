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
files (xml.etree), poses from the oracle, the projection is written out in
test/render_oracle.py. ``DQ_FK_RENDER_TEST_IMAGES=<folder>`` keeps every
screenshot.
"""

import math
import os
import shutil
import subprocess

import numpy as np
import pytest

from render_oracle import (ARROW_LENGTH, CAMERA, SIZE, arrow_triangles, camera_eye,
                           centre, colour_mask, far_end, in_base, link_poses,
                           mesh_triangles, project, silhouette)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RVIZ_CONFIG = os.path.join(ROOT, "rviz", "render.rviz")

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
BACKGROUND = (48, 48, 48)              # rviz/render.rviz's Background Color

TIP_TOLERANCE = 2.5         # px, far end of the magenta against the projected arrow's
MIN_AXIS = 15               # px: an arrow seen more end-on than this has no far end
FLANGE_TOLERANCE = 4.0      # px, cyan centre against the projected flange disc
INSIDE = 0.95               # share of a colour's pixels inside its own mesh's projection
COVERED = 0.6               # share of the flange's projection drawn cyan (or marker)
MIN_PIXELS = 15             # a colour counts as shown with this many pixels
GRID_TOLERANCE = 2.0        # px, grid corner against its projection

STARTUP_DEADLINE = 60.0     # s for RViz to come up (two tries inside Scene.start)
CONFIGURATION_DEADLINE = 30.0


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
