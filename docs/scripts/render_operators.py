"""One picture per operator, on a plane and on a sphere, to docs/operators/.

Grows each case with velogrow, bakes it (Surface.to_mesh) to PLY with the
velocity colours the thesis renders, then renders every PLY with headless
Blender (Workbench, vertex colours).

    PYTHONPATH=python .venv/bin/python docs/scripts/render_operators.py
"""

import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "operators"


def cases():
    import numpy as np

    import velogrow as vg

    ops = vg.ops

    def top(s):  # the point nearest the top of a sphere / the centre of a plane
        p = np.asarray(s.positions)
        return int(np.argmax(p[:, 2])) if np.ptp(p[:, 2]) > 1 else int(np.argmin((p**2).sum(1)))

    def grow(s, steps, each=None):
        for k in range(steps):
            if each:
                each(s, k)
            s.step()
        return s

    def seeds():
        return {"plane": vg.Surface.plane(30.0, 30.0), "sphere": vg.Surface.sphere(8.0)}

    out = {}
    for kind, s in seeds().items():
        ops.inflate(s, speed=1.0)
        out[f"inflate_{kind}"] = grow(s, 20)
    for kind, s in seeds().items():
        ops.pull(s, direction=(1.0, 0.0, 1.0), speed=2.0, falloff="gaussian",
                 origin=tuple(np.asarray(s.positions)[top(s)]), radius=4.0)
        out[f"pull_{kind}"] = grow(s, 20)
    for kind, s in seeds().items():
        ops.gaussian(s, center=top(s), sigma=2.25, distance=8.0, scale=3.0)
        out[f"gaussian_{kind}"] = grow(s, 25)
    for kind, s in seeds().items():
        ops.thorn(s, center=top(s), radius=6.0, thinness=2.0, scale=1.0, trend=(1.0, 0.0, 0.0))
        out[f"thorn_{kind}"] = grow(s, 45)
    for kind, s in seeds().items():
        ops.crater(s, center=top(s), radius=6.0, peaks=12, peak_height=1.5, seed=1)
        out[f"crater_{kind}"] = grow(s, 25)
    for kind, s in seeds().items():
        ops.roughen(s, regions=10, multiplier=2, height=1.5, seed=2)
        out[f"roughen_{kind}"] = grow(s, 20)
    for kind, s in seeds().items():
        ops.crack(s, center=top(s), threshold=0.55, radius=12.0, max_width=3, speed=1.5, seed=3)
        out[f"crack_{kind}"] = grow(s, 20)
    for kind, s in seeds().items():
        labels = ops.voronoi_regions(s, m=17, iterations=6, seed=0)
        rng = np.random.default_rng(0)
        palette = rng.uniform(0.2, 1.0, size=(int(labels.max()) + 1, 3)).astype(np.float32)
        s.colors = palette[labels]
        out[f"voronoi_{kind}"] = s
    for kind, s in seeds().items():
        if kind == "sphere":
            ops.inflate(s, speed=0.5)
        ops.gravity(s, strength=0.15, duration=3.0)
        out[f"gravity_{kind}"] = grow(s, 30)
    for kind, s in seeds().items():
        band = ops.select_half_space(s, origin=(0.0, 0.0, 0.0), normal=(1.0, 0.0, 0.0))
        ops.inflate(s, speed=1.0, mask=band)
        ops.twist(s, pivot=(0.0, 0.0, 0.0), axis=(1.0, 0.0, 0.0), angular_speed=0.15, angle=0.45,
                  mask=band)
        out[f"twist_{kind}"] = grow(s, 30)
    return out


def export():
    OUT.mkdir(parents=True, exist_ok=True)
    import velogrow as vg

    for name, s in cases().items():
        if not name.startswith("voronoi"):
            vg.ops.color_by_speed(s, low=(0.25, 0.35, 0.8), high=(1.0, 0.45, 0.2))
        rep = s.measure()
        if not rep.ok:  # shown anyway, and reported: the picture is the evidence
            print(f"{name}: INVARIANT FAILED: {rep.problem}")
        s.to_mesh().save(str(OUT / f"{name}.ply"))
        print(name, s.num_points)


if __name__ == "__main__":
    sys.path.insert(0, str(pathlib.Path(__file__).parent))
    from blender_render import render

    export()
    render(sorted(OUT.glob("*.ply")))
