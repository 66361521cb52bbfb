"""velogrow command line: list, describe and grow recipes, or batch-grow variants.

    python3 -m velogrow list
    python3 -m velogrow describe tomato
    python3 -m velogrow grow tomato --seed 3 --set sigma=0.5 --out tomato.obj
    python3 -m velogrow batch tomato --seeds 0-9 --out-dir out/ --jobs 4
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import pathlib
import signal
import sys
import time

_MESH = {".obj", ".ply", ".off", ".stl"}
_STATE = {".vgs", ".vgt"}


def _parse_sets(items) -> dict:
    out = {}
    for it in items or []:
        if "=" not in it:
            raise SystemExit(f"--set expects key=value, got {it!r}")
        k, v = it.split("=", 1)
        try:
            out[k] = int(v)
        except ValueError:
            try:
                out[k] = float(v)
            except ValueError:
                raise SystemExit(f"--set {k}: {v!r} is not a number") from None
    return out


def _parse_seeds(text: str) -> list:
    seeds = []
    for part in text.split(","):
        if "-" in part:
            a, b = part.split("-", 1)
            seeds.extend(range(int(a), int(b) + 1))
        elif part:
            seeds.append(int(part))
    if not seeds:
        raise SystemExit(f"--seeds: no seeds in {text!r}")
    return seeds


def _save(s, out: pathlib.Path) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    suffix = out.suffix.lower()
    if suffix in _STATE:
        s.save(str(out))
    elif suffix in _MESH:
        s.to_mesh().save(str(out))
    else:
        raise SystemExit(f"unsupported output format {suffix!r} "
                         f"(use {', '.join(sorted(_STATE | _MESH))})")


def _grow(name: str, seed: int, params: dict, out: pathlib.Path, bar: bool) -> float:
    from . import recipes

    progress = None
    pbar = None
    if bar:
        from tqdm import tqdm

        pbar = tqdm(desc=f"{name} seed {seed}", unit="step", file=sys.stderr, leave=True)

        def progress(s):
            pbar.update(1)
            pbar.set_postfix(points=s.num_points, refresh=False)

    t0 = time.perf_counter()
    try:
        s = recipes.build(name, seed=seed, progress=progress, **params)
    finally:
        if pbar is not None:
            pbar.close()
    # Write to a temporary name first so an interrupted write never leaves a
    # truncated file that looks finished.
    tmp = out.with_name(out.stem + ".part" + out.suffix)
    _save(s, tmp)
    tmp.replace(out)
    return time.perf_counter() - t0


def _batch_job(args):
    name, seed, params, out = args
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C
    dt = _grow(name, seed, params, pathlib.Path(out), bar=False)
    return seed, out, dt


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="velogrow", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("list", help="list the recipes")
    d = sub.add_parser("describe", help="show a recipe's parameters")
    d.add_argument("name")
    g = sub.add_parser("grow", help="grow one recipe into a file")
    g.add_argument("name")
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("--set", action="append", metavar="KEY=VALUE", help="recipe parameter")
    g.add_argument("--out", required=True, help=".vgs/.vgt state or .obj/.ply/.off/.stl mesh")
    g.add_argument("--no-progress", action="store_true")
    b = sub.add_parser("batch", help="grow many seeds of a recipe")
    b.add_argument("name")
    b.add_argument("--seeds", default="0-9", help="e.g. 0-99 or 1,5,7-9")
    b.add_argument("--set", action="append", metavar="KEY=VALUE")
    b.add_argument("--out-dir", required=True)
    b.add_argument("--format", default=".vgs", help="output suffix (default .vgs)")
    b.add_argument("--jobs", type=int, default=0, help="processes (0: all cores)")
    a = ap.parse_args(argv)

    from . import _core, recipes

    try:
        if a.cmd == "list":
            for n in recipes.list():
                r = recipes.describe(n)
                print(f"{n:20s} {r['section']:20s} {r['summary']}")
            return 0
        if a.cmd == "describe":
            r = recipes.describe(a.name)
            print(f"{r['name']} ({r['section']}): {r['summary']}")
            for k, p in r["params"].items():
                lo, hi = p["range"]
                print(f"  {k:14s} {p['type']:5s} default {p['default']:<8g} range [{lo:g}, {hi:g}]"
                      f"  {p['doc']}")
            return 0
        params = _parse_sets(a.set)
        if a.cmd == "grow":
            out = pathlib.Path(a.out)
            if out.suffix.lower() not in _STATE | _MESH:
                raise SystemExit(f"unsupported output format {out.suffix!r}")
            dt = _grow(a.name, a.seed, params, out, bar=not a.no_progress)
            print(f"wrote {out} in {dt:.1f} s")
            return 0
        # batch
        recipes.describe(a.name)  # fail fast on an unknown recipe
        seeds = _parse_seeds(a.seeds)
        outdir = pathlib.Path(a.out_dir)
        outdir.mkdir(parents=True, exist_ok=True)
        suffix = a.format if a.format.startswith(".") else "." + a.format
        jobs = [(a.name, sd, params, str(outdir / f"{a.name}_{sd:04d}{suffix}")) for sd in seeds]
        nproc = a.jobs or mp.cpu_count()
        from tqdm import tqdm

        done = 0
        # Workers unpickle the job by module name; under `python -m` this file
        # is __main__, so take the function from its importable twin.
        from velogrow.__main__ import _batch_job as job

        ctx = mp.get_context("spawn")
        with ctx.Pool(min(nproc, len(jobs))) as pool:
            try:
                for seed, out, dt in tqdm(pool.imap_unordered(job, jobs), total=len(jobs),
                                          desc=a.name, unit="model", file=sys.stderr):
                    done += 1
            except KeyboardInterrupt:
                pool.terminate()
                print(f"interrupted: {done} of {len(jobs)} outputs finished in {outdir}",
                      file=sys.stderr)
                return 130
        print(f"wrote {done} models to {outdir}")
        return 0
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except (_core.VelogrowError, ValueError, TypeError) as exc:
        print(f"velogrow: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
