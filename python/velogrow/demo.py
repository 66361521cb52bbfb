"""The main job: grow a gallery model (a chapter 7 recipe), check it after
every step, bake it to a mesh and save both.

    python -m velogrow.demo [--recipe cactus] [--seed 0] [--set k=v ...] [--out out/cactus.obj]
    python -m velogrow.demo --sphere [--points 100000] [--out out/sphere.vgs]

``--sphere`` is the scale demo: an inflating sphere grown to ~100k points.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import time

import numpy as np

import velogrow as vg


def grow_recipe(args) -> int:
    from .__main__ import _parse_sets

    params = _parse_sets(args.set)
    vg.recipes.validate(args.recipe, **params)
    d = vg.recipes.describe(args.recipe)
    print(f"recipe: {args.recipe} (thesis {d['section']}): {d['summary']}, seed {args.seed}")
    t0 = time.perf_counter()
    state = {"steps": 0, "ms": 0.0, "worst": None}

    def progress(s):
        state["steps"] += 1
        rep = s.check()  # raises InvariantError, aborting the build, if an invariant fails
        if state["worst"] is None or rep.min_edge < state["worst"]:
            state["worst"] = rep.min_edge
        if state["steps"] % 20 == 0:
            print(f"step {state['steps']:4d}  t={s.time:5.1f}s  points={s.num_points:6d}  "
                  f"edge=[{rep.min_edge:.3f}, {rep.max_edge:.3f}] short={rep.short_edges}  "
                  f"valence max={rep.max_valence}", flush=True)

    s = vg.recipes.build(args.recipe, seed=args.seed, progress=progress, **params)
    wall = time.perf_counter() - t0
    rep = s.check()
    print(f"grown: {s.num_points} points after {state['steps']} steps in {wall:.1f} s; "
          f"check() held after every step (shortest edge seen {state['worst']:.3f})")
    print(f"invariants: {rep}")
    t1 = time.perf_counter()
    mesh = s.to_mesh()
    out = pathlib.Path(args.out or f"out/{args.recipe}.obj")
    out.parent.mkdir(parents=True, exist_ok=True)
    mesh.save(str(out))
    state_file = out.with_suffix(".vgs")
    s.save(str(state_file))
    st = mesh.stats
    print(f"baked: {len(mesh.vertices)} vertices, {len(mesh.faces)} faces in "
          f"{time.perf_counter() - t1:.2f} s (components {st['components']}, Euler "
          f"characteristic {st['euler_characteristic']}, repairs {st['repairs']})")
    print(f"saved {out} ({out.stat().st_size / 1e6:.1f} MB) and {state_file}")
    return 0


def grow_sphere(args) -> int:
    if args.points < 100:
        raise SystemExit("--points must be at least 100")
    s = vg.Surface.sphere(radius=6.0)
    print(f"seed: {s.num_points} points, {s.num_edges} edges")
    t0 = time.perf_counter()
    step = 0
    while s.num_points < args.points:
        s.velocities = s.normals * np.float32(args.speed)
        st = s.step()
        step += 1
        if step % 20 == 0 or s.num_points >= args.points:
            rep = s.check()
            print(
                f"step {step:4d}  t={s.time:6.1f}s  points={s.num_points:7d}  "
                f"spawned={st.spawned:5d} fused={st.fused:4d} held={st.held:3d}  "
                f"edge=[{rep.min_edge:.3f}, {rep.max_edge:.3f}] short={rep.short_edges}  "
                f"valence max={rep.max_valence} mean={rep.mean_valence:.2f}  "
                f"{st.ms_total:6.1f} ms/step",
                flush=True,
            )
    rep = s.check()
    wall = time.perf_counter() - t0
    radius = np.linalg.norm(s.positions, axis=1)
    print(f"done: {s.num_points} points after {step} steps in {wall:.1f} s")
    print(f"invariants: {rep}")
    print(f"radius: min {radius.min():.3f} max {radius.max():.3f} (round to {radius.max() / radius.min() - 1:.2%})")
    out = pathlib.Path(args.out or "out/sphere.vgs")
    out.parent.mkdir(parents=True, exist_ok=True)
    s.save(out)
    back = vg.Surface.load(out)
    assert back.num_points == s.num_points
    print(f"saved {out} ({out.stat().st_size / 1e6:.1f} MB)")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--recipe", default="cactus",
                    help="the gallery model (python -m velogrow list)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--set", action="append", metavar="KEY=VALUE", help="recipe parameter")
    ap.add_argument("--sphere", action="store_true", help="the scale demo instead")
    ap.add_argument("--points", type=int, default=100_000,
                    help="--sphere: stop at this many points")
    ap.add_argument("--speed", type=float, default=2.0, help="--sphere: inflation speed")
    ap.add_argument("--out", default=None,
                    help="mesh file (.obj/.ply/.off/.stl; the state is saved beside it as .vgs), "
                         "or the --sphere state file")
    args = ap.parse_args(argv)
    try:
        return grow_sphere(args) if args.sphere else grow_recipe(args)
    except vg.VelogrowError as exc:
        print(f"velogrow.demo: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
