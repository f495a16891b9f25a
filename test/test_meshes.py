"""The committed COLLADA meshes (meshes/visual, meshes/collision) against the DH table.

Nothing here needs Blender or dq_fk: the DAE files are read with xml.etree,
the DH table with yaml and a tiny "pi" parser below, and the transforms come
from test/oracle.py (``dh_matrix``, written out entry by entry).

Every body is modelled in its own DH frame (base_link: frame 0, link_i:
frame i), so a URDF attaches each mesh to its link at identity origin. Link i
is the body between joint i (frame i-1's z axis through frame i-1's origin)
and joint i+1 (frame i's z axis through frame i's origin); the test checks
that its mesh lies near the segment between those two points, expressed in
frame i (near the DH path from one to the other, for link_1), and that both
joint axes pass through it.
"""

import math
import os
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import yaml

from oracle import dh_matrix

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MESHES = os.path.join(ROOT, "meshes")
DH_TABLE = os.path.join(ROOT, "config", "lirl15_dh.yaml")
NS = {"c": "http://www.collada.org/2005/11/COLLADASchema"}

BODIES = ["base_link"] + [f"link_{i}" for i in range(1, 7)]
KINDS = ("visual", "collision")

# The contract with the URDF/RViz side: one diffuse colour per body, and the
# flange disc of link_6 in a cyan used nowhere else. Magenta is reserved.
BODY_COLOURS = {
    "base_link": (0.25, 0.25, 0.28),
    "link_1": (0.95, 0.45, 0.05),
    "link_2": (0.85, 0.85, 0.82),
    "link_3": (0.95, 0.65, 0.10),
    "link_4": (0.55, 0.60, 0.65),
    "link_5": (0.20, 0.55, 0.30),
    "link_6": (0.10, 0.35, 0.80),
}
FLANGE_CYAN = (0.0, 0.85, 0.85)
MAGENTA = (1.0, 0.0, 1.0)
COLOUR_TOL = 1e-3
NEAR_COLOUR = 0.05          # "uses magenta/cyan": any colour this close to it

NEAR_SEGMENT = 0.20         # m: every vertex of link i within this of its DH path
NEAR_CHORD = 0.25           # m: ... and within this of the straight segment A - B
FLANGE_REACH = 0.10         # m: the flange disc within this of frame 6's origin
MAX_VISUAL_TRIANGLES = 5000
MAX_COLLISION_TRIANGLES = 400
MAX_TOTAL_BYTES = 3 * 1024 * 1024


# ------------------------------------------------------------ the DH table

_PI = re.compile(r"([+-]?)(\d+(?:\.\d*)?|\.\d+)?\*?pi(?:/(\d+(?:\.\d*)?))?")


def number(value):
    """A YAML number, or a text like 'pi', '-pi/2', '2*pi/3', '0.5pi'."""
    if isinstance(value, bool):
        raise ValueError(f"not a number: {value!r}")
    if isinstance(value, (int, float)):
        return float(value)
    text = str(value).replace(" ", "")
    match = _PI.fullmatch(text)
    if match:
        sign, factor, divisor = match.groups()
        result = float(factor or 1.0) * math.pi / float(divisor or 1.0)
        return -result if sign == "-" else result
    return float(text)


def dh_rows():
    """(theta_offset, d, a, alpha) of each joint, metres and radians."""
    with open(DH_TABLE, encoding="utf-8") as stream:
        table = yaml.safe_load(stream)
    assert table["convention"] == "standard"
    metres = {"m": 1.0, "mm": 1e-3}[table["units"]["length"]]
    radians = {"rad": 1.0, "deg": math.pi / 180}[table["units"]["angle"]]
    return [(number(j["theta_offset"]) * radians, number(j["d"]) * metres,
             number(j["a"]) * metres, number(j["alpha"]) * radians)
            for j in table["joints"]]


def test_pi_parser():
    assert number("-pi/2") == -math.pi / 2
    assert number("pi") == math.pi
    assert number("2*pi/3") == pytest.approx(2 * math.pi / 3)
    assert number(0) == 0.0 and number("0.45") == 0.45


ROWS = dh_rows()


def joint_axes(body):
    """The body's joint axes in its own DH frame at q = 0.

    Returns (path, [(point, unit direction), ...]): ``path`` is the DH path
    of the link as 3 points, frame i-1's origin A (on joint i's axis), the
    foot of the common normal M = A + d_i z_{i-1} (still on joint i's axis)
    and frame i's origin B (on joint i+1's axis); the axes are joint i's
    and joint i+1's (link_6: the flange axis, frame 6's z). For base_link:
    frame 0's origin, twice, and (0, 0, d_1) on joint 1's axis.
    """
    if body == "base_link":
        d1 = ROWS[0][1]
        top = np.array([0.0, 0.0, d1])
        return [np.zeros(3), np.zeros(3), top], [(np.zeros(3), np.array([0, 0, 1.0]))]
    i = int(body.split("_")[1])
    theta, d, a, alpha = ROWS[i - 1]
    prev_in_i = np.linalg.inv(dh_matrix(theta, d, a, alpha))   # frame i-1 in frame i
    point, direction = prev_in_i[:3, 3], prev_in_i[:3, 2]
    joint_next = (np.zeros(3), np.array([0.0, 0.0, 1.0]))      # joint i+1 (link_6: flange axis)
    return [point, point + d * direction, np.zeros(3)], [(point, direction), joint_next]


def test_joint_axes_of_the_lirl15_table():
    """Spot check of the geometry the mesh tests rely on (q = 0)."""
    path, axes = joint_axes("link_1")
    assert np.allclose(path[1], [-ROWS[0][2], 0, 0])           # M: a1 back along x1
    path, axes = joint_axes("link_2")
    assert np.allclose(path[0], [-ROWS[1][2], 0, 0])           # a2 back along x2
    path, axes = joint_axes("link_4")
    assert np.linalg.norm(path[0] - path[2]) == pytest.approx(ROWS[3][1])   # d4
    assert np.allclose(path[1], path[2])                       # a4 = 0
    assert abs(np.dot(axes[0][1], axes[1][1])) < 1e-12          # roll axis _|_ pitch axis
    path, _ = joint_axes("link_6")
    assert np.allclose(path[0], [0, 0, -ROWS[5][1]])


# ------------------------------------------------------------ COLLADA reading

def _floats(text):
    return np.array([float(v) for v in text.split()]) if text and text.strip() else np.zeros(0)


def _node_matrix(node):
    """The local transform of a <node>, from its transform elements in order."""
    m = np.eye(4)
    for child in node:
        tag = child.tag.split("}")[1]
        values = _floats(child.text)
        if tag == "matrix":
            m = m @ values.reshape(4, 4)
        elif tag == "translate":
            t = np.eye(4)
            t[:3, 3] = values
            m = m @ t
        elif tag == "scale":
            m = m @ np.diag([*values, 1.0])
        elif tag == "rotate":
            axis, angle = values[:3] / np.linalg.norm(values[:3]), math.radians(values[3])
            k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
            r = np.eye(4)
            r[:3, :3] = np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k
            m = m @ r
        elif tag in ("lookat", "skew"):
            raise AssertionError(f"unsupported node transform <{tag}>")
    return m


class Dae:
    """The parts of a COLLADA file the tests look at."""

    def __init__(self, path):
        self.path = path
        self.root = ET.parse(path).getroot()
        assert self.root.tag == "{%s}COLLADA" % NS["c"], f"{path}: not COLLADA 1.4"
        self.ids = {e.get("id"): e for e in self.root.iter() if e.get("id")}
        self.asset = self.root.find("c:asset", NS)
        # material id -> diffuse RGB
        self.material_colour = {}
        for mat in self.root.iterfind("c:library_materials/c:material", NS):
            effect = self.ids[mat.find("c:instance_effect", NS).get("url")[1:]]
            colour = effect.find(".//c:diffuse/c:color", NS)
            self.material_colour[mat.get("id")] = (
                tuple(_floats(colour.text)[:3]) if colour is not None else None)
        self.all_colours = [tuple(_floats(c.text)[:3]) for c in self.root.iter("{%s}color" % NS["c"])]
        # triangles in the scene's coordinates, by material colour
        self.pieces = []          # (colour, (k, 3) vertex array, (t, 3) index array, normals)
        scene = self.root.find("c:scene/c:instance_visual_scene", NS)
        assert scene is not None, f"{path}: no <scene>"
        visual_scene = self.ids[scene.get("url")[1:]]
        self.node_matrices = []
        for node in visual_scene.findall("c:node", NS):
            self._walk(node, np.eye(4))

    def _walk(self, node, parent):
        m = parent @ _node_matrix(node)
        self.node_matrices.append(_node_matrix(node))
        for instance in node.findall("c:instance_geometry", NS):
            bindings = {b.get("symbol"): b.get("target")[1:]
                        for b in instance.iterfind(".//c:instance_material", NS)}
            self._geometry(self.ids[instance.get("url")[1:]], m, bindings)
        for child in node.findall("c:node", NS):
            self._walk(child, m)

    def _source(self, source_id):
        source = self.ids[source_id]
        accessor = source.find("c:technique_common/c:accessor", NS)
        stride = int(accessor.get("stride", 1))
        return _floats(source.find("c:float_array", NS).text).reshape(-1, stride)[:, :3]

    def _geometry(self, geometry, matrix, bindings):
        mesh = geometry.find("c:mesh", NS)
        assert mesh is not None, f"{self.path}: geometry without <mesh>"
        vertices_id = mesh.find("c:vertices", NS).get("id")
        position_id = mesh.find("c:vertices/c:input[@semantic='POSITION']", NS).get("source")[1:]
        positions = self._source(position_id)
        positions = positions @ matrix[:3, :3].T + matrix[:3, 3]
        normal_matrix = np.linalg.inv(matrix[:3, :3]).T
        for prims in list(mesh.iterfind("c:triangles", NS)) + list(mesh.iterfind("c:polylist", NS)):
            inputs = prims.findall("c:input", NS)
            stride = max(int(i.get("offset")) for i in inputs) + 1
            indices = _floats(prims.find("c:p", NS).text).astype(int).reshape(-1, stride)
            vertex_offset = next(int(i.get("offset")) for i in inputs
                                 if i.get("semantic") == "VERTEX"
                                 and i.get("source")[1:] == vertices_id)
            normal_input = [i for i in inputs if i.get("semantic") == "NORMAL"]
            if prims.tag.endswith("polylist"):      # fan-triangulate
                counts = _floats(prims.find("c:vcount", NS).text).astype(int)
                corners, start = [], 0
                for count in counts:
                    for k in range(1, count - 1):
                        corners += [start, start + k, start + k + 1]
                    start += count
                indices = indices[corners]
            tri = indices[:, vertex_offset].reshape(-1, 3)
            normals = None
            if normal_input:
                raw = self._source(normal_input[0].get("source")[1:]) @ normal_matrix.T
                normals = raw[indices[:, int(normal_input[0].get("offset"))]].reshape(-1, 3, 3)
            symbol = prims.get("material")
            colour = self.material_colour.get(bindings.get(symbol, symbol))
            self.pieces.append((colour, positions, tri, normals))

    def triangle_count(self):
        return sum(len(tri) for _, _, tri, _ in self.pieces)

    def triangles(self, colour=None):
        """(t, 3, 3) corner coordinates, of one material colour or all."""
        chunks = [pos[tri] for c, pos, tri, _ in self.pieces
                  if colour is None or (c is not None and np.allclose(c, colour, atol=COLOUR_TOL))]
        return np.concatenate(chunks) if chunks else np.zeros((0, 3, 3))

    def vertices(self, colour=None):
        return self.triangles(colour).reshape(-1, 3)


def mesh_path(kind, body):
    return os.path.join(MESHES, kind, f"{body}.dae")


_CACHE = {}


def dae(kind, body):
    path = mesh_path(kind, body)
    if path not in _CACHE:
        _CACHE[path] = Dae(path)
    return _CACHE[path]


ALL = [(kind, body) for kind in KINDS for body in BODIES]
IDS = [f"{kind}/{body}" for kind, body in ALL]


def distance_to_segment(points, start, end):
    direction = end - start
    length2 = float(direction @ direction)
    t = np.zeros(len(points)) if length2 == 0 else np.clip((points - start) @ direction / length2, 0, 1)
    return np.linalg.norm(points - (start + t[:, None] * direction), axis=1)


def line_crossings(triangles, point, direction):
    """How many triangles the infinite line crosses (Moller-Trumbore, edges count)."""
    v0, v1, v2 = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    e1, e2 = v1 - v0, v2 - v0
    h = np.cross(direction, e2)
    det = np.einsum("ij,ij->i", e1, h)
    ok = np.abs(det) > 1e-12
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = point - v0
    u = inv * np.einsum("ij,ij->i", s, h)
    qv = np.cross(s, e1)
    v = inv * (qv @ direction)
    eps = 1e-9
    return int(np.sum(ok & (u >= -eps) & (v >= -eps) & (u + v <= 1 + eps)))


# ------------------------------------------------------------ the tests

def test_the_expected_files_and_only_those():
    for kind in KINDS:
        names = sorted(os.listdir(os.path.join(MESHES, kind)))
        assert names == sorted(f"{b}.dae" for b in BODIES), kind


def test_meshes_are_small():
    total = sum(os.path.getsize(os.path.join(folder, name))
                for folder, _, names in os.walk(MESHES) for name in names)
    assert total < MAX_TOTAL_BYTES


@pytest.mark.parametrize("kind,body", ALL, ids=IDS)
def test_collada_asset(kind, body):
    mesh = dae(kind, body)
    assert "Blender" in mesh.asset.find("c:contributor/c:authoring_tool", NS).text
    assert float(mesh.asset.find("c:unit", NS).get("meter")) == 1.0
    assert mesh.asset.find("c:up_axis", NS).text.strip() == "Z_UP"
    assert mesh.triangle_count() > 0
    limit = MAX_VISUAL_TRIANGLES if kind == "visual" else MAX_COLLISION_TRIANGLES
    assert mesh.triangle_count() <= limit


@pytest.mark.parametrize("kind,body", ALL, ids=IDS)
def test_mesh_lies_near_the_segment_between_its_joint_axes(kind, body):
    """Every vertex within NEAR_SEGMENT of the link's DH path A - M - B
    (the straight segment A - B whenever d_i = 0 or a_i = 0: every body but
    link_1, whose A is on the floor under joint 1), and within NEAR_CHORD of
    the straight segment A - B itself."""
    (a, m, b), _ = joint_axes(body)
    points = dae(kind, body).vertices()
    path = np.minimum(distance_to_segment(points, a, m), distance_to_segment(points, m, b))
    worst = int(np.argmax(path))
    assert path[worst] <= NEAR_SEGMENT, (
        f"{kind}/{body}: vertex {points[worst]} is {path[worst]:.3f} m from the "
        f"DH path {a} - {m} - {b}")
    chord = distance_to_segment(points, a, b)
    worst = int(np.argmax(chord))
    assert chord[worst] <= NEAR_CHORD, (
        f"{kind}/{body}: vertex {points[worst]} is {chord[worst]:.3f} m from the "
        f"segment {a} - {b}")


@pytest.mark.parametrize("kind,body", ALL, ids=IDS)
def test_joint_axes_pass_through_the_mesh(kind, body):
    triangles = dae(kind, body).triangles()
    for point, direction in joint_axes(body)[1]:
        assert line_crossings(triangles, point, direction) >= 2, (
            f"{kind}/{body}: the joint axis through {point} along {direction} misses the mesh")


@pytest.mark.parametrize("kind,body", ALL, ids=IDS)
def test_triangles_face_outwards(kind, body):
    """Every closed shell encloses positive volume (RViz culls back faces)
    and the exported normals agree with the winding."""
    for _, positions, tri, normals in dae(kind, body).pieces:
        parent = list(range(len(positions)))

        def find(k):
            while parent[k] != k:
                parent[k] = parent[parent[k]]
                k = parent[k]
            return k
        for a, b, c in tri:
            parent[find(b)] = find(a)
            parent[find(c)] = find(a)
        corners = positions[tri]
        volume = np.einsum("ij,ij->i", corners[:, 0],
                           np.cross(corners[:, 1], corners[:, 2])) / 6.0
        shells = {}
        for k, a in enumerate(tri[:, 0]):
            shells[find(a)] = shells.get(find(a), 0.0) + volume[k]
        assert min(shells.values()) > 0, f"{kind}/{body}: a shell is inside out"
        if normals is not None:
            face = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
            dots = np.einsum("ij,ikj->ik", face, normals)
            big = np.linalg.norm(face, axis=1) > 1e-10
            assert np.all(dots[big] > 0), f"{kind}/{body}: normals against the winding"


@pytest.mark.parametrize("body", BODIES)
def test_collision_mesh_matches_visual_mesh(body):
    visual, collision = dae("visual", body).vertices(), dae("collision", body).vertices()
    assert np.allclose(visual.min(axis=0), collision.min(axis=0), atol=0.02)
    assert np.allclose(visual.max(axis=0), collision.max(axis=0), atol=0.02)


def test_visual_colours_one_per_body():
    main = {}
    for body in BODIES:
        colours = set(dae("visual", body).material_colour.values())
        assert None not in colours, f"{body}: a material without a diffuse colour"
        matches = [c for c in colours if np.allclose(c, BODY_COLOURS[body], atol=COLOUR_TOL)]
        assert matches, f"visual/{body}: no diffuse {BODY_COLOURS[body]} in {colours}"
        main[body] = matches[0]
        expected = 2 if body == "link_6" else 1          # link_6: body + flange
        assert len(colours) == expected, f"visual/{body}: colours {colours}"
    values = list(main.values())
    for i, a in enumerate(values):
        for b in values[i + 1:]:
            assert np.abs(np.subtract(a, b)).max() > 0.05, "two bodies share a colour"


def test_flange_colour_on_link_6_only():
    colours = dae("visual", "link_6").material_colour.values()
    assert any(c is not None and np.allclose(c, FLANGE_CYAN, atol=COLOUR_TOL) for c in colours)
    for kind, body in ALL:
        if (kind, body) == ("visual", "link_6"):
            continue
        for colour in dae(kind, body).all_colours:
            assert np.abs(np.subtract(colour, FLANGE_CYAN)).max() > NEAR_COLOUR, \
                f"{kind}/{body} uses the flange cyan"
    # and within link_6, only the flange disc is cyan
    assert len(dae("visual", "link_6").vertices(FLANGE_CYAN)) < \
        len(dae("visual", "link_6").vertices())


@pytest.mark.parametrize("kind,body", ALL, ids=IDS)
def test_no_magenta(kind, body):
    for colour in dae(kind, body).all_colours:
        assert np.abs(np.subtract(colour, MAGENTA)).max() > NEAR_COLOUR, \
            f"{kind}/{body} uses the reserved magenta {colour}"


def test_flange_disc_sits_at_frame_6():
    """The cyan disc is centred on frame 6's z axis, lies within FLANGE_REACH
    of its origin on the wrist side (z <= 0), and its face is at z = 0."""
    flange = dae("visual", "link_6").vertices(FLANGE_CYAN)
    assert len(flange) > 0
    assert np.linalg.norm(flange, axis=1).max() <= FLANGE_REACH
    assert flange[:, 2].max() == pytest.approx(0.0, abs=1e-3)
    assert flange[:, 2].min() < -1e-3
    centre = (flange.min(axis=0) + flange.max(axis=0)) / 2
    assert np.allclose(centre[:2], 0.0, atol=1e-3)
    radius = np.linalg.norm(flange[:, :2], axis=1).max()
    assert 0.03 <= radius <= FLANGE_REACH
