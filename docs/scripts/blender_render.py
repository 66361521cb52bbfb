"""Renders mesh files to PNGs beside them with Blender's Workbench (run inside
Blender): blender -b -P docs/scripts/blender_render.py -- a.ply b.obj ...

Vertex colours are shown when the file has them (PLY). Used by the other
scripts in this folder; `render(paths, size=(640, 480), fit=False)` calls
Blender from plain Python. Options before the files: `--size WxH` sets the
resolution, `--fit` moves the camera (same direction) to fit the model.
"""

import pathlib
import subprocess
import sys


def render(paths, size=(640, 480), fit=False):
    """Runs headless Blender on this script for the given mesh files."""
    opts = ["--size", f"{size[0]}x{size[1]}"] + ["--fit"] * fit
    subprocess.run(["blender", "-b", "--factory-startup", "--python-exit-code", "1",
                    "-P", __file__, "--", *opts, *map(str, paths)],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _render_in_blender(paths):
    import bpy  # only inside Blender

    resolution, fit = (640, 480), False
    while paths and paths[0].startswith("--"):
        if paths[0] == "--size":
            resolution = tuple(int(v) for v in paths[1].split("x"))
            paths = paths[2:]
        elif paths[0] == "--fit":
            fit, paths = True, paths[1:]
        else:
            raise SystemExit(f"blender_render.py: unknown option {paths[0]}")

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
        scene.render.resolution_x, scene.render.resolution_y = resolution
        scene.world = bpy.data.worlds.new("w")
        cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
        scene.collection.objects.link(cam)
        scene.camera = cam
        verts = [ob.matrix_world @ v.co for v in ob.data.vertices]
        centre = sum(verts, verts[0] * 0) / len(verts)
        size = max(ob.dimensions)
        cam.location = centre + type(centre)((1.2 * size, -1.8 * size, 1.2 * size))
        cam.rotation_euler = (centre - cam.location).to_track_quat("-Z", "Y").to_euler()
        if fit:  # the closest camera (same rotation) that sees every vertex, 10% back
            coords = [c for v in verts for c in v]
            loc, _ = cam.camera_fit_coords(bpy.context.evaluated_depsgraph_get(), coords)
            cam.location = loc + (cam.location - centre).normalized() * 0.1 * (loc - centre).length
        scene.render.filepath = str(path.with_suffix(".png"))
        bpy.ops.render.render(write_still=True)


if __name__ == "__main__" and "--" in sys.argv:
    _render_in_blender(sys.argv[sys.argv.index("--") + 1:])
