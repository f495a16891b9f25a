"""Render a PNG of the exported LIRL15 meshes posed by the DH table (a check, not a product).

    blender -b --factory-startup --python tools/blender/preview.py -- \
        --geometry GEOMETRY.json --meshes meshes --png /tmp/lirl15.png \
        [--config zero] [--kind visual] [--frames]

or ``tools/blender/make_meshes.sh --preview /tmp/lirl15.png``. It imports
the DAE files (so it shows what was exported, colours included), puts each
body at its DH frame's pose in ``base_link`` for the chosen configuration
(``frames_in_base`` in the JSON from ``dh_geometry.py``) and renders with
Workbench, or Cycles if Workbench has no GPU context. ``--frames`` adds
small RGB (x, y, z) axis triads at the DH frames.
"""

import argparse
import json
import math
import os
import sys

import bpy
from mathutils import Matrix, Vector

BODIES = ["base_link"] + [f"link_{i}" for i in range(1, 7)]


def triad(pose, length=0.12, radius=0.006):
    for column, rgb in ((0, (1, 0, 0)), (1, (0, 1, 0)), (2, (0, 0, 1))):
        mat = bpy.data.materials.new(f"axis{column}")
        mat.diffuse_color = (*rgb, 1)
        bpy.ops.mesh.primitive_cylinder_add(vertices=12, radius=radius, depth=length)
        obj = bpy.context.active_object
        obj.data.materials.append(mat)
        align = {0: Matrix.Rotation(math.pi / 2, 4, "Y"),
                 1: Matrix.Rotation(-math.pi / 2, 4, "X"),
                 2: Matrix.Identity(4)}[column]
        obj.matrix_world = pose @ align @ Matrix.Translation((0, 0, length / 2))


def look_at(obj, target):
    direction = Vector(target) - obj.location
    obj.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()


def main(argv):
    parser = argparse.ArgumentParser(prog="preview.py")
    parser.add_argument("--geometry", required=True)
    parser.add_argument("--meshes", required=True)
    parser.add_argument("--png", required=True)
    parser.add_argument("--config", default="zero")
    parser.add_argument("--kind", default="visual", choices=("visual", "collision"))
    parser.add_argument("--frames", action="store_true")
    parser.add_argument("--view", default="iso", choices=("iso", "iso2", "front", "back", "side", "top"))
    parser.add_argument("--target", type=float, nargs=3, default=(0.4, 0.0, 0.6))
    parser.add_argument("--lens", type=float, default=50.0)
    parser.add_argument("--size", type=int, default=900)
    args = parser.parse_args(argv)
    with open(args.geometry, encoding="utf-8") as stream:
        frames = json.load(stream)["frames_in_base"][args.config]

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    for index, body in enumerate(BODIES):
        before = set(bpy.data.objects)
        bpy.ops.wm.collada_import(filepath=os.path.join(args.meshes, args.kind, f"{body}.dae"))
        pose = Matrix(frames[index])
        for obj in set(bpy.data.objects) - before:
            if obj.parent is None:
                obj.matrix_world = pose @ obj.matrix_world
        if args.frames:
            triad(pose)

    # floor
    bpy.ops.mesh.primitive_plane_add(size=3.0)
    floor = bpy.context.active_object
    floor_mat = bpy.data.materials.new("floor")
    floor_mat.diffuse_color = (0.9, 0.9, 0.9, 1)
    floor.data.materials.append(floor_mat)

    target = Vector(args.target)
    where = target + Vector({"iso": (1.6, -1.9, 0.9), "iso2": (-1.3, 1.9, 0.8),
                             "front": (0.0, -2.6, 0.0), "back": (0.0, 2.6, 0.0),
                             "side": (2.6, 0.0, 0.0), "top": (0.0, -0.01, 2.6)}[args.view])
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    scene.collection.objects.link(camera)
    camera.location = where
    look_at(camera, target)
    camera.data.lens = args.lens
    scene.camera = camera
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy = 3.0
    sun.rotation_euler = (math.radians(40), math.radians(10), math.radians(30))
    scene.collection.objects.link(sun)

    scene.render.resolution_x = scene.render.resolution_y = args.size
    scene.render.filepath = args.png
    scene.render.image_settings.file_format = "PNG"
    scene.world = bpy.data.worlds.new("world")
    scene.world.color = (0.55, 0.6, 0.65)
    scene.view_settings.view_transform = "Standard"
    scene.render.engine = "BLENDER_WORKBENCH"
    shading = scene.display.shading
    shading.light = "STUDIO"
    shading.color_type = "MATERIAL"
    shading.show_shadows = True
    try:
        bpy.ops.render.render(write_still=True)
    except RuntimeError as error:
        print(f"preview: Workbench failed ({error}); using Cycles")
        scene.render.engine = "CYCLES"
        scene.cycles.device = "CPU"
        scene.cycles.samples = 16
        bpy.ops.render.render(write_still=True)
    print(f"preview: wrote {args.png}")


if __name__ == "__main__":
    main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])
