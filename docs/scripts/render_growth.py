"""Render grown surfaces to docs/growth/*.png with Blender (Workbench), so the
engine's results can be looked at. Two halves:

  python docs/scripts/render_growth.py          # grows surfaces, writes .obj
  (then blender_render.py renders them in headless Blender)

Run: PYTHONPATH=python .venv/bin/python docs/scripts/render_growth.py
"""

import pathlib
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


if __name__ == "__main__":
    sys.path.insert(0, str(pathlib.Path(__file__).parent))
    from blender_render import render

    grow()
    render(sorted(OUT.glob("*.obj")))
