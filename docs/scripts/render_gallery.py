"""The model library's gallery: every recipe (seed 0, default parameters) grown,
baked and rendered to docs/gallery/<recipe>.png, a contact sheet
docs/gallery/gallery.png, and docs/gallery/figures.md (per recipe: final
points, build time, the thesis' counts where it gives them).

Colours: the recipe's own vertex colours (dark cracks, the Voronoi cap's white
borders, the pyramid's speed colours) times a tint per model (a red tomato, a
yellow banana, a beige mushroom). Each model is turned (for the picture only)
to show what makes it that model: dark painted regions (cracks) towards the
camera, else its widest horizontal spread (a banana's curve, a cactus' arms)
across the picture; the asteroid's long axis is laid across the picture, and
the concave-undercap mushroom is tipped to show its underside.
Rendered by blender_render.py (headless Blender, Workbench), 480x480, the
camera fitted to the model.

    PYTHONPATH=python .venv/bin/python docs/scripts/render_gallery.py [NAME ...]
    ./dev gallery [NAME ...]
"""

import pathlib
import shutil
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "gallery"
SIZE = (480, 480)
#: blender_render.py's camera sits at centre + (1.2, -1.8, 1.2) * size: the
#: horizontal direction towards it, and the picture's horizontal axis.
TOWARDS_CAMERA = (1.2, -1.8, 0.0)
ACROSS = (1.8, 1.2, 0.0)
#: Models whose feature is underneath, tipped away from the camera (degrees).
TILT = {"mushroom_undercap": 60.0}

RED, PEAR, BANANA, APPLE, BEIGE, CACTUS = ((0.85, 0.18, 0.12), (0.72, 0.78, 0.3),
                                           (0.95, 0.82, 0.3), (0.8, 0.25, 0.15),
                                           (0.88, 0.78, 0.62), (0.35, 0.6, 0.3))
TINT = {
    "tomato": RED, "thorned_tomato": RED, "deformed_tomato": RED, "roughened_tomato": RED,
    "cracked_tomato": RED, "strawberry": (0.9, 0.15, 0.2),
    "cracked_roughened_strawberry": (0.9, 0.15, 0.2),
    "pear": PEAR, "thorned_pear": PEAR, "roughened_pear": PEAR, "cracked_roughened_pear": PEAR,
    "banana": BANANA, "thorned_banana": BANANA, "apple": APPLE, "sick_apple": APPLE,
    "branching_disc": CACTUS, "branching_sphere": CACTUS, "cactus": CACTUS,
    "asteroid": (0.55, 0.52, 0.5), "pyramid": (1.0, 1.0, 1.0),
}

#: The thesis' point counts (initial -> final) where it gives them.
THESIS = {"tomato": "899 → 2338", "pear": "606 → 2685", "strawberry": "606 → 1342",
          "banana": "246 → 1698", "apple": "606 → 1026", "mushroom": "606 → 4023",
          "asteroid": "13314 → 31828", "pyramid": "10000 → 30162",
          "elaborated_mushroom": "37381"}


def _unit(v):
    import numpy as np

    v = np.asarray(v, np.float64)
    return v / np.linalg.norm(v)


def _turn(s, R):
    import numpy as np

    s.positions = (np.asarray(s.positions, np.float64) @ R.T).astype(np.float32)
    s.normals = (np.asarray(s.normals, np.float64) @ R.T).astype(np.float32)


def _rotation(a, b):
    """The rotation taking unit vector a to unit vector b (Rodrigues; a != -b)."""
    import numpy as np

    v, c = np.cross(a, b), float(np.dot(a, b))
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + k + k @ k / (1.0 + c)


def pose(name, s, painted):
    """Turns s so that its defining feature faces the camera (see the module doc)."""
    import numpy as np

    up = np.array([0.0, 0.0, 1.0])
    if name in TILT:
        a = np.radians(TILT[name])
        _turn(s, _rotation(up, np.cos(a) * up - np.sin(a) * _unit(TOWARDS_CAMERA)))
        return
    q = np.asarray(s.positions, np.float64)
    q = q - q.mean(0)
    if name == "asteroid":
        axis = np.linalg.eigh(q.T @ q)[1][:, 2]
        _turn(s, _rotation(np.sign(axis @ _unit(ACROSS)) * axis, _unit(ACROSS)))
        return
    dark = painted.sum(1) < 0.6
    if 0 < dark.sum() < 0.5 * len(q):  # cracks, not a whole dark cap
        d, want = q[dark, :2].mean(0), _unit(TOWARDS_CAMERA)[:2]
    else:
        w, vec = np.linalg.eigh(q[:, :2].T @ q[:, :2])
        if w[1] < 1.2 * w[0]:  # round: leave it
            return
        d, want = vec[:, 1], _unit(ACROSS)[:2]
    if np.linalg.norm(d) < 1e-6:
        return
    a = np.arctan2(want[1], want[0]) - np.arctan2(d[1], d[0])
    _turn(s, np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0],
                       [0.0, 0.0, 1.0]]))


def bake(names):
    """Grows every recipe, writes docs/gallery/<name>.ply; returns figure rows."""
    import numpy as np

    import velogrow as vg

    OUT.mkdir(parents=True, exist_ok=True)
    rows = []
    for name in names:
        t0 = time.perf_counter()
        s = vg.recipes.build(name, seed=0)
        dt = time.perf_counter() - t0
        rep = s.measure()
        painted = np.asarray(s.colors)
        pose(name, s, painted)
        tint = np.asarray(TINT.get(name, BEIGE), np.float32)
        s.colors = np.clip(painted * tint, 0.0, 1.0).astype(np.float32)
        s.to_mesh().save(str(OUT / f"{name}.ply"))
        rows.append((name, vg.recipes.describe(name)["section"], s.num_points, dt,
                     "ok" if rep.ok else rep.problem))
        print(f"{name:30s} {s.num_points:6d} points {dt:6.2f} s  {rows[-1][4]}", flush=True)
    return rows


def write_figures(rows):
    lines = ["# Gallery figures", "",
             "Seed 0, default parameters; build time of `velogrow.recipes.build` on the "
             "machine that ran `docs/scripts/render_gallery.py`.", "",
             "| recipe | thesis | final points | thesis points (initial → final) | build "
             "| check() |",
             "|---|---|---|---|---|---|"]
    for name, section, n, dt, ok in rows:
        lines.append(f"| `{name}` | {section} | {n} | {THESIS.get(name, '')} | {dt:.2f} s | {ok} |")
    (OUT / "figures.md").write_text("\n".join(lines) + "\n")


def contact_sheet(names, sheet=True):
    """Reduces the pictures to 256 colours (a quarter of the bytes, no visible
    change) and tiles them into gallery.png, with imagemagick."""
    if not shutil.which("montage"):
        print("imagemagick not found: pictures left as rendered, no contact sheet")
        return
    pngs = [str(OUT / f"{n}.png") for n in names]
    if sheet:
        subprocess.run(["montage", "-label", "%t", *pngs, "-tile", "6x", "-geometry",
                        "200x200+4+4", "-pointsize", "14", str(OUT / "gallery.png")], check=True)
        pngs.append(str(OUT / "gallery.png"))
    subprocess.run(["mogrify", "-strip", "-depth", "8", "-colors", "256", *pngs], check=True)


def main(argv):
    sys.path.insert(0, str(pathlib.Path(__file__).parent))
    from blender_render import render

    import velogrow as vg

    names = argv or vg.recipes.list()
    rows = bake(names)
    if not argv:
        write_figures(rows)
    t0 = time.perf_counter()
    render([OUT / f"{n}.ply" for n in names], size=SIZE, fit=True)
    print(f"rendered {len(names)} pictures in {time.perf_counter() - t0:.0f} s")
    contact_sheet(names, sheet=not argv)


if __name__ == "__main__":
    main(sys.argv[1:])
