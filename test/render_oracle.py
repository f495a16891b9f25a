"""What test_render.py checks RViz's screenshots against, written without dq_fk.

The LIRL15 link poses from the DH table read here and multiplied out as 4x4
matrices (test/oracle.py), the meshes' triangles from their COLLADA files
(xml.etree), the node's end-effector arrow as triangles, the pinhole
projection of RViz's Orbit camera, projected silhouettes, and pixels of a
colour.
"""

import math
import os
import re
import xml.etree.ElementTree as ET

import numpy as np
import yaml

from oracle import dh_matrix

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DH_TABLE = os.path.join(ROOT, "config", "lirl15_dh.yaml")
MESHES = os.path.join(ROOT, "meshes", "visual")
NS = {"c": "http://www.collada.org/2005/11/COLLADASchema"}

SIZE = (640, 480)
# The camera: an Orbit view, as project() below models it.
CAMERA = dict(distance=1.9, yaw=0.45, pitch=0.35, focal=(0.45, 0.1, 0.8),
              fov=0.785398)
CHROMA_TOLERANCE = math.radians(4.0)   # angle between a pixel's RGB and the colour's
MIN_BRIGHTNESS = 40                    # shadows darker than this are not classified
MARGIN = 2                             # px grown round each projected silhouette
# The node's marker (ros/nodes.py, ros/messages.arrow_marker): an arrow from
# the tool origin along the tool's z axis, its head 2.5 shafts wide, 3 long.
ARROW_LENGTH = 0.25         # m
ARROW_SHAFT = 0.02          # m, diameter
ARROW_HEAD = 0.05           # m, diameter of the head's base
ARROW_HEAD_LENGTH = 0.06    # m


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
