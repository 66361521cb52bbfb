"""Tick cost of the add-on inside Blender: simulation and transfer apart.

    ./dev bench-blender            # Blender 3.4.1 (apt), 10k / 100k / 1M points
    ./dev bench-blender 10000      # chosen sizes

Each size: a seed sphere of about that many points inflating at speed 1
(points are spawned every step, so the vertex array is resized every tick),
3 ticks of one step through the add-on's tick function (the modal Grow
operator's), reporting the step (worker) and the stream into the mesh
(foreach_set of positions and colors, resize, mesh.update) separately; then
the stream alone when the point count did not change.
"""

import math
import os
import statistics
import sys
import time

import bpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests",
                                "blender"))
import conftest  # noqa: E402  (installs the zip into a temporary user folder)

addon = conftest._install(conftest.ZIP)
vg = addon.native.vg
args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
sizes = [int(a) for a in args] or [10_000, 100_000, 1_000_000]
print(f"Blender {bpy.app.version_string}, velogrow {vg.__version__}, threads: all cores")
print(f"{'points':>9} {'step ms':>9} {'transfer ms':>12} {'same-count ms':>14} {'ticks/s':>8}")
for n in sizes:
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    addon.bridge.close_all()
    radius = math.sqrt(n * 0.433 / (4 * math.pi))  # about n points at the default spacing
    s = vg.Surface.sphere(radius)
    vg.ops.inflate(s, 1.0)
    obj, sess = addon.bridge.create_growth_object(bpy.context, s, "bench", addon.bridge.Matrix())
    obj.velogrow.steps_per_tick = 1
    obj.velogrow.max_points = 100_000_000
    sim, transfer = [], []
    for _ in range(3):
        rep = addon.tick.tick(obj, wait=True)
        sim.append(rep.sim_s * 1e3)
        transfer.append(rep.transfer_s * 1e3)
    same = []
    for _ in range(3):
        t0 = time.perf_counter()
        addon.bridge.stream(obj, sess)
        same.append((time.perf_counter() - t0) * 1e3)
    m_sim, m_tr = statistics.median(sim), statistics.median(transfer)
    print(f"{sess.surface.num_points:>9,} {m_sim:>9.1f} {m_tr:>12.1f} {statistics.median(same):>14.1f}"
          f" {1e3 / (m_sim + m_tr):>8.1f}", flush=True)
