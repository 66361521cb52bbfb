"""Render grown surfaces to docs/growth/*.png with Blender (Workbench), so the
engine's results can be looked at. Two halves:

  python docs/scripts/render_growth.py          # grows surfaces, writes .obj
  (then it calls blender -b -P this file -- render)   # renders them

Run: PYTHONPATH=python .venv/bin/python docs/scripts/render_growth.py
"""

import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "growth"


def write_obj(path, s):
    import numpy as np

    v = np.asarray(s.positions)
    c = np.asarray(s.colors)
    f = np.asarray(s.triangles) + 1
    with open(path, "w") as fh:
        for p, col in zip(v, c):
            fh.write(f"v {p[0]:.5f} {p[1]:.5f} {p[2]:.5f} {col[0]:.4f} {col[1]:.4f} {col[2]:.4f}\n")
        for t in f:
            fh.write(f"f {t[0]} {t[1]} {t[2]}\n")


def grow():
    import numpy as np

    import velogrow as vg

    OUT.mkdir(parents=True, exist_ok=True)
    cases = {}

    s = vg.Surface.sphere(6.0)
    for _ in range(60):
        u = s.positions / np.linalg.norm(s.positions, axis=1)[:, None]
        speed = 2 + np.sin(3 * u[:, 0]) * np.cos(2 * u[:, 1])
        s.velocities = s.normals * speed[:, None].astype(np.float32)
        s.step()
    cases["sphere_speed_field"] = s

    s = vg.Surface.sphere(5.0)
    for _ in range(80):
        z = s.positions[:, 2]
        v = np.zeros((s.num_points, 3), np.float32)
        v[:, 2] = np.where(z > 0, -1.5, 1.5)
        s.velocities = v
        s.step()
    cases["sphere_pinched"] = s

    s = vg.Surface.plane(24.0, 24.0)
    for _ in range(40):
        p = s.positions
        r2 = p[:, 0] ** 2 + p[:, 1] ** 2
        v = np.zeros((s.num_points, 3), np.float32)
        v[:, 2] = 3.0 * np.exp(-r2 / (2 * 2.5**2))
        s.velocities = v
        s.step()
    cases["plane_bump"] = s

    for name, surf in cases.items():
        sp = np.linalg.norm(np.asarray(surf.velocities), axis=1)
        col = np.stack([0.35 + 0.65 * sp / max(sp.max(), 1e-6), 0.55 * np.ones_like(sp), 0.85 - 0.5 * sp / max(sp.max(), 1e-6)], 1)
        surf.colors = np.clip(col, 0, 1).astype(np.float32)
        write_obj(OUT / f"{name}.obj", surf)
        print(name, surf.check())


def render():
    import bpy  # noqa: only inside Blender

    for obj_path in sorted(OUT.glob("*.obj")):
        bpy.ops.wm.read_factory_settings(use_empty=True)
        bpy.ops.import_scene.obj(filepath=str(obj_path))
        ob = bpy.context.selected_objects[0]
        bpy.context.view_layer.objects.active = ob
        bpy.ops.object.shade_smooth()
        scene = bpy.context.scene
        scene.render.engine = "BLENDER_WORKBENCH"
        scene.display.shading.light = "STUDIO"
        scene.display.shading.color_type = "OBJECT"
        scene.render.resolution_x = 800
        scene.render.resolution_y = 600
        cam_data = bpy.data.cameras.new("cam")
        cam = bpy.data.objects.new("cam", cam_data)
        scene.collection.objects.link(cam)
        scene.camera = cam
        size = max(ob.dimensions)
        cam.location = (size * 1.3, -size * 1.6, size * 1.0)
        direction = -cam.location
        cam.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
        scene.render.filepath = str(obj_path.with_suffix(".png"))
        bpy.ops.render.render(write_still=True)


if __name__ == "__main__":
    if "--" in sys.argv and sys.argv[sys.argv.index("--") + 1 :] == ["render"]:
        render()
    else:
        grow()
        subprocess.run(["blender", "-b", "--python-exit-code", "1", "-P", __file__, "--", "render"],
                       check=True, stdout=subprocess.DEVNULL)
        os.sys.exit(0)
