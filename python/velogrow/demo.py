"""The main job: grow an inflating sphere to ~100k points, print progress and
the invariants, and save the surface.

    python -m velogrow.demo [--points 100000] [--out out/sphere.vgs]
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import time

import numpy as np

import velogrow as vg


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=100_000, help="stop at this many points")
    ap.add_argument("--speed", type=float, default=2.0, help="inflation speed along the normal")
    ap.add_argument("--out", default="out/sphere.vgs", help="where to save the surface")
    args = ap.parse_args(argv)
    if args.points < 100:
        ap.error("--points must be at least 100")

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
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    s.save(out)
    back = vg.Surface.load(out)
    assert back.num_points == s.num_points
    print(f"saved {out} ({out.stat().st_size / 1e6:.1f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
