"""Step 2 of the mesh pipeline: model the LIRL15 bodies in Blender, export DAE.

Regenerate every mesh with one command from the repository root (needs the
project set-up for step 1, and Blender, e.g. Debian's ``apt-get install
blender``; neither the set-up nor the tests need Blender, the DAE files are
committed):

    tools/blender/make_meshes.sh

which runs ``dh_geometry.py`` (project python, ``dq_fk``: the joint axes of
each body in its own DH frame at q = 0, into a JSON file) and then this
script headless:

    blender -b --factory-startup --python tools/blender/make_meshes.py -- \
        --geometry GEOMETRY.json --out meshes

It writes ``meshes/visual/<body>.dae`` and ``meshes/collision/<body>.dae`` for
``base_link`` and ``link_1`` .. ``link_6``. Each body is modelled in its own
DH frame (frame 0 for ``base_link``, frame i for ``link_i``; standard DH, so
joint i's axis is frame i-1's z axis through its origin, joint i+1's axis is
frame i's z axis), the object sits at identity, so the vertices in the DAE
are coordinates in that DH frame (the node <matrix> is the identity) and a
URDF attaches each mesh to its link at identity origin. Every shape is placed
relative to the two joint axes read from the JSON, so a changed DH table of
the same kind (roll/pitch joint pattern of a 6R arm with a spherical wrist)
gives matching meshes; the sizes below are in metres.

Visual meshes are unions of convex pieces (cylinders along the joint axes,
convex hulls between them) with smooth shading and split sharp edges;
collision meshes are the same pieces, grouped and hulled with 12-sided
circles. The output is deterministic: the same table gives the same
files but for the <created>/<modified> dates (checked with Blender 3.4.1,
Debian 12; another Blender version may triangulate differently).
Colours: one diffuse colour per body, written by Blender's COLLADA exporter
as <lambert><diffuse> from the Principled BSDF's Base Color; link_6's flange
disc has its own cyan, used nowhere else; magenta is reserved (never used).
test/test_meshes.py checks the committed files without Blender.
"""

import argparse
import json
import math
import os
import sys

import bmesh
import bpy
from mathutils import Vector

VISUAL_SEGMENTS = 48
COLLISION_SEGMENTS = 12
SHARP_ANGLE = math.radians(30.0)

# Linear RGB diffuse colours, exported as-is into <diffuse><color>.
# Magenta (1, 0, 1) is reserved for a marker elsewhere: never use it here.
COLOURS = {
    "base_link": (0.25, 0.25, 0.28),
    "link_1": (0.95, 0.45, 0.05),
    "link_2": (0.85, 0.85, 0.82),
    "link_3": (0.95, 0.65, 0.10),
    "link_4": (0.55, 0.60, 0.65),
    "link_5": (0.20, 0.55, 0.30),
    "link_6": (0.10, 0.35, 0.80),
    "flange": (0.0, 0.85, 0.85),     # link_6's flange disc only
}
MATERIAL_NAMES = {
    "base_link": "lirl15_base_dark_grey", "link_1": "lirl15_link_1_orange",
    "link_2": "lirl15_link_2_light_grey", "link_3": "lirl15_link_3_amber",
    "link_4": "lirl15_link_4_steel", "link_5": "lirl15_link_5_green",
    "link_6": "lirl15_link_6_blue", "flange": "lirl15_flange_cyan",
}
BODIES = ["base_link"] + [f"link_{i}" for i in range(1, 7)]
assert all(max(abs(c - m) for c, m in zip(rgb, (1.0, 0.0, 1.0))) > 0.05
           for rgb in COLOURS.values()), "magenta is reserved"


# --------------------------------------------------------------- geometry

class Axis:
    """A line through ``point`` along unit ``direction``, with a fixed
    perpendicular basis so circles around it are reproducible."""

    def __init__(self, point, direction):
        self.point = Vector(point)
        self.u = Vector(direction).normalized()
        helper = min((Vector(e) for e in ((1, 0, 0), (0, 1, 0), (0, 0, 1))),
                     key=lambda e: abs(e.dot(self.u)))
        self.e1 = (helper - helper.dot(self.u) * self.u).normalized()
        self.e2 = self.u.cross(self.e1)

    def at(self, s):
        return self.point + s * self.u

    def circle(self, s, radius, n):
        centre = self.at(s)
        return [centre + radius * (math.cos(t) * self.e1 + math.sin(t) * self.e2)
                for t in (2 * math.pi * (k + 0.5) / n for k in range(n))]

    def cylinder(self, s0, s1, r0, r1=None, n=VISUAL_SEGMENTS):
        """Points of a (tapered) cylinder from s0 to s1 along the axis."""
        return self.circle(s0, r0, n) + self.circle(s1, r0 if r1 is None else r1, n)


def clip(points, normal, limit):
    """Push points back onto the half-space ``p . normal <= limit``."""
    normal = Vector(normal).normalized()
    return [p - max(0.0, p.dot(normal) - limit) * normal for p in points]


def box(centre, axes, half):
    """Corners of a box with edges along ``axes`` (3 unit vectors)."""
    centre = Vector(centre)
    return [centre + sx * half[0] * Vector(axes[0]) + sy * half[1] * Vector(axes[1])
            + sz * half[2] * Vector(axes[2])
            for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]


class Part:
    """One convex piece: the hull of ``points``; ``group`` names the
    collision piece it is merged into."""

    def __init__(self, points, group, material=None):
        self.points = list(points)
        self.group = group
        self.material = material


# --------------------------------------------------------------- the bodies
#
# Each recipe gets the body's record from the JSON and a circle resolution n
# and returns its Parts, all in the body's own DH frame. ``prev`` is joint
# i's axis (through frame i-1's origin, s = 0 there), ``nxt`` joint i+1's
# axis (through frame i's origin). Pitch joints (d = 0) carry the two bodies
# side by side along the axis, the parent on the -s side of joint 2's and
# joint 3's axes; roll joints (d != 0) carry them one after the other.

def recipe_base_link(g, n):
    j1 = Axis(g["prev_axis_point"], g["prev_axis_dir"])
    d1 = g["prev_d"]
    top = d1 - 0.20                                   # where link_1's turret sits
    x = j1.e1
    parts = [
        Part(j1.cylinder(0.0, 0.03, 0.185, n=n), "foot"),
        Part(j1.cylinder(0.025, top - 0.03, 0.15, 0.12, n=n), "column"),
        Part(j1.cylinder(top - 0.035, top, 0.135, n=n), "column"),
    ]
    for k in range(4):                                # bolt heads on the foot
        t = math.pi / 4 + k * math.pi / 2
        bolt = Axis(j1.point + 0.16 * (math.cos(t) * j1.e1 + math.sin(t) * j1.e2), j1.u)
        parts.append(Part(bolt.cylinder(0.027, 0.042, 0.014, n=max(8, n // 4)), "foot"))
    # cable connector box at the back (-x of frame 0)
    parts.append(Part(box(j1.at(0.09) - 0.15 * x, (x, j1.e2, j1.u),
                          (0.035, 0.045, 0.045)), "connector"))
    return parts


def recipe_link_1(g, n):
    j1 = Axis(g["prev_axis_point"], g["prev_axis_dir"])
    j2 = Axis(g["next_axis_point"], g["next_axis_dir"])
    d1 = g["prev_d"]
    top = d1 - 0.20 + 0.003                           # just above the base's ring
    turret_top = d1 - 0.115                           # below link_2's hub (r 0.10)
    housing = j2.cylinder(-0.15, -0.015, 0.11, n=n)
    # the bracket rises from a rounded foot on the turret (on the housing's
    # side of joint 2, toward joint 2 along the common normal) to the housing
    normal = j2.point - j1.at(d1)
    normal = normal.normalized() if normal.length > 1e-6 else j1.e1
    bracket = list(housing)
    for along in (-0.03, 0.06):
        foot = Axis(j1.at(0.0) + along * normal - 0.06 * j2.u, j1.u)
        bracket += foot.cylinder(turret_top - 0.03, turret_top, 0.06, n=n)
    return [
        Part(j1.cylinder(top, turret_top, 0.13, n=n), "turret"),
        Part(bracket, "shoulder"),                     # includes the J2 housing
        Part(j2.cylinder(-0.18, -0.145, 0.065, n=n), "shoulder"),     # J2 motor cap
    ]


def recipe_link_2(g, n):
    j2 = Axis(g["prev_axis_point"], g["prev_axis_dir"])
    j3 = Axis(g["next_axis_point"], g["next_axis_dir"])
    return [
        Part(j2.cylinder(0.015, 0.13, 0.10, n=n), "arm"),
        Part(j3.cylinder(0.015, 0.13, 0.085, n=n), "arm"),
        Part(j2.cylinder(0.03, 0.115, 0.085, n=n)
             + j3.cylinder(0.03, 0.115, 0.07, n=n), "arm"),
    ]


def recipe_link_3(g, n):
    j3 = Axis(g["prev_axis_point"], g["prev_axis_dir"])
    j4 = Axis(g["next_axis_point"], g["next_axis_dir"])
    hub = j3.cylinder(-0.13, -0.015, 0.10, n=n)
    front = j4.cylinder(0.095, 0.17, 0.085, n=n)      # J4 bearing, clear of link_2's J3 hub
    motor = j4.cylinder(-0.17, -0.10, 0.055, n=n)     # J4 motor behind the elbow
    # side plate from the J3 hub to the J4 bearing and motor, on the hub's
    # side of joint 3 (kept just inside their surfaces: no coincident faces)
    side = clip(j4.cylinder(0.095, 0.12, 0.08, n=n) + j4.cylinder(-0.165, -0.10, 0.05, n=n),
                -j3.u, 0.015)
    return [
        Part(hub + side, "elbow"),                     # includes the J3 hub
        Part(j3.cylinder(-0.17, -0.125, 0.06, n=n), "elbow"),         # J3 motor cap
        Part(front, "front"),
        Part(motor, "motor"),
    ]


def recipe_link_4(g, n):
    j4 = Axis(g["prev_axis_point"], g["prev_axis_dir"])
    j5 = Axis(g["next_axis_point"], g["next_axis_dir"])
    d4 = g["prev_d"]
    yoke = Axis(j4.at(d4 - 0.13), j5.u)               # cross bar behind the wrist
    tube_end = d4 - 0.19
    parts = [
        Part(j4.cylinder(0.175, 0.205, 0.082, n=n), "tube"),          # J4 collar
        Part(j4.cylinder(0.2, tube_end, 0.075, 0.062, n=n), "tube"),
        Part(yoke.cylinder(-0.075, 0.075, 0.05, n=n), "yoke"),
        Part(yoke.cylinder(-0.06, 0.06, 0.048, n=n)
             + j4.cylinder(tube_end - 0.03, tube_end, 0.058, n=n), "yoke"),
    ]
    for side in (1, -1):                              # the fork cheeks around J5
        s0, s1 = sorted((side * 0.075, side * 0.105))
        c0, c1 = sorted((side * 0.1, side * 0.115))
        parts += [
            Part(yoke.cylinder(s0, s1, 0.05, n=n) + j5.cylinder(s0, s1, 0.068, n=n),
                 f"cheek{side}"),
            Part(j5.cylinder(c0, c1, 0.045, n=n), f"cheek{side}"),     # bearing cap
        ]
    return parts


def recipe_link_5(g, n):
    j5 = Axis(g["prev_axis_point"], g["prev_axis_dir"])
    j6 = Axis(g["next_axis_point"], g["next_axis_dir"])
    return [
        Part(j5.cylinder(-0.07, 0.07, 0.055, n=n), "wrist"),
        Part(j6.cylinder(0.0, 0.062, 0.052, 0.048, n=n), "wrist"),      # J6 nose
    ]


def recipe_link_6(g, n):
    j6 = Axis(g["prev_axis_point"], g["prev_axis_dir"])   # s = 0 at frame 5
    flange = Axis(g["next_axis_point"], g["next_axis_dir"])  # frame 6's z
    d6 = g["prev_d"]
    pin = Axis(flange.point + 0.045 * Vector((1, 0, 0)), flange.u)   # at +x6
    return [
        Part(j6.cylinder(0.064, d6 - 0.012, 0.046, n=n), "flange"),
        Part(pin.cylinder(-0.003, 0.006, 0.006, n=max(8, n // 4)), "flange"),
        Part(flange.cylinder(-0.015, 0.0, 0.063, n=n), "flange", material="flange"),
    ]


RECIPES = {name: globals()[f"recipe_{name}"] for name in BODIES}


# --------------------------------------------------------------- Blender

def material(key):
    name = MATERIAL_NAMES[key]
    mat = bpy.data.materials.get(name)
    if mat is None:
        rgba = (*COLOURS[key], 1.0)
        mat = bpy.data.materials.new(name)
        mat.diffuse_color = rgba
        mat.use_nodes = True
        bsdf = mat.node_tree.nodes["Principled BSDF"]
        bsdf.inputs["Base Color"].default_value = rgba
        bsdf.inputs["Roughness"].default_value = 0.5
    return mat


def hull(bm, points, material_index):
    verts = [bm.verts.new(p) for p in points]
    result = bmesh.ops.convex_hull(bm, input=verts, use_existing_faces=False)
    loose = list(dict.fromkeys(
        v for v in result["geom_interior"] + result["geom_unused"]
        if isinstance(v, bmesh.types.BMVert)))
    bmesh.ops.delete(bm, geom=loose, context="VERTS")
    for face in result["geom"]:
        if isinstance(face, bmesh.types.BMFace) and face.is_valid:
            face.material_index = material_index


def build_object(name, pieces, materials, smooth):
    """A mesh object at identity from ``pieces`` = [(points, material index)]."""
    bm = bmesh.new()
    for points, index in pieces:
        hull(bm, points, index)
    bmesh.ops.remove_doubles(bm, verts=bm.verts, dist=1e-7)
    for face in bm.faces:
        face.smooth = smooth
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    for mat in materials:
        mesh.materials.append(mat)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    if smooth:
        # Hard-surface normals: edges sharper than SHARP_ANGLE stay sharp, and
        # each vertex normal is weighted by face area, so flat faces render
        # flat and cylinders round (exported as per-corner normals).
        mesh.use_auto_smooth = True
        mesh.auto_smooth_angle = SHARP_ANGLE
        weighted = obj.modifiers.new("weighted_normals", "WEIGHTED_NORMAL")
        weighted.mode = "FACE_AREA"
        weighted.keep_sharp = True
    return obj


def visual_object(body, record):
    keys = [body]
    pieces = []
    for part in RECIPES[body](record, VISUAL_SEGMENTS):
        key = part.material or body
        if key not in keys:
            keys.append(key)
        pieces.append((part.points, keys.index(key)))
    return build_object(body, pieces, [material(k) for k in keys], smooth=True)


def collision_object(body, record):
    groups = {}
    for part in RECIPES[body](record, COLLISION_SEGMENTS):
        groups.setdefault(part.group, []).extend(part.points)
    pieces = [(points, 0) for points in groups.values()]
    return build_object(f"{body}_collision", pieces, [material(body)], smooth=False)


def export(obj, path):
    bpy.ops.object.select_all(action="DESELECT")
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    os.makedirs(os.path.dirname(path), exist_ok=True)
    bpy.ops.wm.collada_export(
        filepath=path, check_existing=False, selected=True, include_children=False,
        include_armatures=False, include_shapekeys=False, include_animations=False,
        apply_modifiers=True, triangulate=True, use_object_instantiation=True,
        use_blender_profile=False, sort_by_name=True, limit_precision=True,
        export_object_transformation_type_selection="matrix",
        apply_global_orientation=False)


def triangles(obj):
    return sum(len(p.vertices) - 2 for p in obj.data.polygons)


def main(argv):
    parser = argparse.ArgumentParser(prog="make_meshes.py")
    parser.add_argument("--geometry", required=True, help="JSON from dh_geometry.py")
    parser.add_argument("--out", required=True, help="the meshes/ directory")
    args = parser.parse_args(argv)
    with open(args.geometry, encoding="utf-8") as stream:
        bodies = json.load(stream)["bodies"]

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.unit_settings.system = "METRIC"
    scene.unit_settings.scale_length = 1.0

    for body in BODIES:
        for kind, make in (("visual", visual_object), ("collision", collision_object)):
            obj = make(body, bodies[body])
            path = os.path.join(args.out, kind, f"{body}.dae")
            export(obj, path)
            print(f"make_meshes: {path}: {triangles(obj)} triangles, "
                  f"{len(obj.data.vertices)} vertices")


if __name__ == "__main__":
    main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])
