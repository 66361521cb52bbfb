"""Renders mesh files to PNGs beside them with Blender's Workbench (run inside
Blender): blender -b -P docs/scripts/blender_render.py -- a.ply b.obj ...

Vertex colours are shown when the file has them (PLY). Used by the other
scripts in this folder; `render(paths)` calls Blender from plain Python.
"""

import pathlib
import subprocess
import sys


def render(paths):
    """Runs headless Blender on this script for the given mesh files."""
    subprocess.run(["blender", "-b", "--python-exit-code", "1", "-P", __file__, "--",
                    *map(str, paths)], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)


def _render_in_blender(paths):
    import bpy  # only inside Blender

    for path in map(pathlib.Path, paths):
        bpy.ops.wm.read_factory_settings(use_empty=True)
        if path.suffix == ".ply":
            bpy.ops.import_mesh.ply(filepath=str(path))
        else:
            bpy.ops.import_scene.obj(filepath=str(path))
        ob = bpy.context.selected_objects[0]
        bpy.context.view_layer.objects.active = ob
        bpy.ops.object.shade_smooth()
        scene = bpy.context.scene
        scene.render.engine = "BLENDER_WORKBENCH"
        scene.display.shading.light = "STUDIO"
        scene.display.shading.color_type = "VERTEX" if path.suffix == ".ply" else "OBJECT"
        scene.render.resolution_x = 640
        scene.render.resolution_y = 480
        scene.world = bpy.data.worlds.new("w")
        cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
        scene.collection.objects.link(cam)
        scene.camera = cam
        verts = [ob.matrix_world @ v.co for v in ob.data.vertices]
        centre = sum(verts, verts[0] * 0) / len(verts)
        size = max(ob.dimensions)
        cam.location = centre + type(centre)((1.2 * size, -1.8 * size, 1.2 * size))
        cam.rotation_euler = (centre - cam.location).to_track_quat("-Z", "Y").to_euler()
        scene.render.filepath = str(path.with_suffix(".png"))
        bpy.ops.render.render(write_still=True)


if __name__ == "__main__" and "--" in sys.argv:
    _render_in_blender(sys.argv[sys.argv.index("--") + 1:])
