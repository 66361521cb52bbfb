"""Robustness sweep: random smooth velocity fields on spheres, discs and planes.

Each run picks a primitive, a scale (r_max 0.02, 1 or 50, every length scaled
with it), a travelling sine field of random direction whose strain per step is
at most --strain, and a normal bias (growth or shrinkage), then steps up to 40
times and calls check() after every step. Prints how many runs failed, by
primitive and by the first words of the error, and the share of short edges
after each step (up to a run's first failure). Not a test: it measures.

    .venv/bin/python bench/stress_fields.py [--seed 2] [--runs 300] [--strain 0.3] [--steps N]
                                            [--intersections]

--intersections also bakes the surface after every step that passes check()
and counts the runs and steps whose mesh crosses itself (local tangles under
strain; slower).
"""

import argparse
import collections

import numpy as np

import velogrow as vg


def run_one(seed, strain_max, lengths=None, waists=None, steps=0, tally=None, crossed=None):
    """(kind, failing step or None, points, error); appends each step's edge
    lengths / r_min to `lengths`, and the seed to `waists` if a step ended
    with an edge below 0.5 r_min on a waist (tolerated), when given. `steps`
    > 0 fixes the number of steps (else 5..39, drawn per run). `tally` (a
    Counter) gets the splits the valence cap deferred and the runs whose
    valence reached the cap. `crossed` (a list) gets, per step that passed
    check(), the number of self-intersecting face pairs of its bake."""
    rng = np.random.default_rng(seed)
    kind = str(rng.choice(["sphere", "disc", "plane"]))
    scale = float(rng.choice([0.02, 1.0, 50.0]))
    prm = vg.Params()
    prm.r_min, prm.r_max, prm.dt = 0.5 * scale, scale, 0.1
    if kind == "sphere":
        s = vg.Surface.sphere(radius=float(rng.uniform(2, 8)) * scale, params=prm)
    elif kind == "disc":
        s = vg.Surface.disc(radius=float(rng.uniform(2, 8)) * scale, params=prm)
    else:
        s = vg.Surface.plane(size_x=float(rng.uniform(3, 12)) * scale,
                             size_y=float(rng.uniform(3, 12)) * scale, params=prm)
    # Wavenumber k (wavelength >= ~6 r_max); amplitude so that k * amp * dt,
    # the strain per step, is at most strain_max.
    k = float(rng.uniform(0.05, 1.0)) / scale
    amp = float(rng.uniform(0, strain_max)) / (k * prm.dt)
    dirs = rng.normal(size=(3, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    bias = float(rng.uniform(-1, 3)) * scale
    n_steps = int(rng.integers(5, 40))
    top = 0
    for t in range(steps or n_steps):
        p = s.positions
        v = np.stack([np.sin(k * p @ dirs[c] + 0.3 * t) for c in range(3)], 1) * amp
        s.velocities = (v + s.normals * bias).astype(np.float32)
        st = s.step(1)
        if tally is not None:
            tally["deferred splits"] += st.deferred_splits
            now = int(s.valences.max())
            if top < 16 <= now:
                tally["runs at valence 16"] += 1
            top = max(top, now)
        if lengths is not None:
            e, q = s.edges, s.positions
            lengths.append(np.linalg.norm(q[e[:, 0]] - q[e[:, 1]], axis=1) / prm.r_min)
        try:
            rep = s.check()
        except vg.InvariantError as e:
            return kind, t, s.num_points, str(e)
        if crossed is not None:
            crossed.append(s.to_mesh(check_intersections=True).stats["self_intersections"])
        if waists is not None and rep.waist_edges and seed not in waists:
            waists.append(seed)
        if s.num_points > 60000:
            break
    return kind, None, s.num_points, None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--runs", type=int, default=300)
    ap.add_argument("--strain", type=float, default=0.3)
    ap.add_argument("--show", type=int, default=10, help="failing runs to list")
    ap.add_argument("--steps", type=int, default=0,
                    help="steps per run (default: 5..39, drawn per run)")
    ap.add_argument("--intersections", action="store_true",
                    help="count the runs and steps whose bake crosses itself")
    a = ap.parse_args()
    seeds = np.random.default_rng(a.seed).integers(0, 2**31, size=a.runs)
    kinds, failed, why, listed = collections.Counter(), collections.Counter(), collections.Counter(), []
    lengths, waists, tally = [], [], collections.Counter()
    crossed_runs, crossed_steps = [], 0
    for seed in seeds:
        crossed = [] if a.intersections else None
        kind, t, n, err = run_one(int(seed), a.strain, lengths, waists, a.steps, tally, crossed)
        if crossed and any(crossed):
            crossed_runs.append(int(seed))
            crossed_steps += sum(1 for c in crossed if c)
        kinds[kind] += 1
        if err:
            failed[kind] += 1
            words = [w for w in err.split()[3:12] if not any(c.isdigit() for c in w)]
            why[" ".join(words[:5])] += 1
            listed.append((int(seed), kind, t, n, err[:120]))
    print(f"{sum(failed.values())} of {a.runs} runs failed check(); by primitive: "
          + ", ".join(f"{k} {failed[k]}/{kinds[k]}" for k in sorted(kinds)))
    every = np.concatenate(lengths) if lengths else np.zeros(0)
    print(f"  edges after each step: {every.size}, shorter than r_min {np.mean(every < 1) * 100:.3f}%,"
          f" shorter than 0.5 r_min {int(np.sum(every < 0.5))}, longer than r_max"
          f" {int(np.sum(every > 2))}")
    print(f"  splits deferred by the valence cap: {tally['deferred splits']}; runs reaching"
          f" valence 16: {tally['runs at valence 16']}")
    print(f"  runs with a step ending with an edge below 0.5 r_min on a waist (tolerated): {len(waists)}"
          + (f" (seeds {', '.join(map(str, waists[:5]))})" if waists else ""))
    if a.intersections:
        print(f"  runs whose bake crosses itself at some step: {len(crossed_runs)} ({crossed_steps}"
              " steps)" + (f" (seeds {', '.join(map(str, crossed_runs[:5]))})" if crossed_runs
                           else ""))
    for w, c in why.most_common():
        print(f"  {c:4d}  {w} ...")
    for row in listed[:a.show]:
        print("  seed %d %s step %s, %d points: %s" % row)


if __name__ == "__main__":
    main()
