"""velogrow command line: list, describe and grow recipes, or batch-grow variants.

    python3 -m velogrow list
    python3 -m velogrow describe tomato
    python3 -m velogrow grow tomato --seed 3 --set sigma=0.5 --out tomato.obj
    python3 -m velogrow batch tomato --seeds 0-9 --out-dir out/ --jobs 4
    python3 -m velogrow batch cactus --seeds 0-999 --out-dir out/ --scheduler tcp://host:8786

``batch`` runs in local processes (``--jobs``), or with ``--scheduler`` on Dask:
``local:N`` starts a LocalCluster of N worker processes for the batch,
``tcp://HOST:PORT`` connects to a running scheduler. One task per seed; each
task returns the surface's bytes and the client writes the file, so workers
need no shared filesystem. A failed task is retried ``--retries`` times, then
reported; the other seeds still finish. Same seed, same bytes, wherever it ran.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import pathlib
import signal
import sys
import time

_MESH = {".obj", ".ply", ".off", ".stl"}
_STATE = {".vgs", ".vgt", ".txt"}  # as Surface.save: .txt and .vgt are text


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


_MAX_SEEDS = 1_000_000  # jobs one batch lists up front


def _parse_seeds(text: str) -> list:
    """'0-99' or '1,5,7-9' -> seeds (non-negative, at most _MAX_SEEDS)."""
    def number(s: str) -> int:
        s = s.strip()
        if not s.isdigit():
            raise SystemExit(f"--seeds: {s!r} in {text!r} is not a non-negative integer "
                             "(use e.g. 0-99 or 1,5,7-9)")
        return int(s)

    seeds = []
    for part in text.split(","):
        if not part.strip():
            continue
        if "-" in part.strip()[1:]:
            a, b = part.split("-", 1)
            lo, hi = number(a), number(b)
            if hi < lo:
                raise SystemExit(f"--seeds: range {part!r} ends before it starts")
            if len(seeds) + hi - lo + 1 > _MAX_SEEDS:
                raise SystemExit(f"--seeds: {text!r} lists more than {_MAX_SEEDS} seeds; run "
                                 "several batches")
            seeds.extend(range(lo, hi + 1))
        else:
            seeds.append(number(part))
            if len(seeds) > _MAX_SEEDS:
                raise SystemExit(f"--seeds: {text!r} lists more than {_MAX_SEEDS} seeds")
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

    recipes.validate(name, **params)  # an unknown name or parameter before any progress bar
    if seed < 0:  # the bar showed "0step" before this was refused
        from . import _core
        raise _core.InvalidInputError(f"seed must be a non-negative integer, got {seed}")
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
    """One process-pool job: (seed, out, seconds, error text or "") — a seed
    that fails is reported with the others, as on Dask, not the end of the
    batch (its first failure ended it, naming no seed)."""
    name, seed, params, out = args
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C
    t0 = time.perf_counter()
    try:
        dt = _grow(name, seed, params, pathlib.Path(out), bar=False)
    except Exception as exc:  # noqa: BLE001 - reported by seed in the parent
        return seed, out, time.perf_counter() - t0, f"{type(exc).__name__}: {exc}"
    return seed, out, dt, ""


def dask_job(name: str, seed: int, params: dict) -> tuple:
    """One Dask task: grows a seed and returns (seed, surface bytes, seconds)."""
    from velogrow import recipes

    t0 = time.perf_counter()
    s = recipes.build(name, seed=seed, **params)
    return seed, s.to_bytes(), time.perf_counter() - t0


def _write_bytes(data: bytes, out: pathlib.Path) -> None:
    from . import _core

    s = _core.Surface.from_bytes(data)
    tmp = out.with_name(out.stem + ".part" + out.suffix)
    _save(s, tmp)
    tmp.replace(out)


def connect(scheduler: str):
    """A dask.distributed Client for ``local:N`` (a LocalCluster of N worker
    processes, closed with the client) or a scheduler address."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as exc:  # pragma: no cover - dask is in ./dev setup
        raise SystemExit(f"--scheduler needs dask.distributed ({exc}); "
                         "pip install 'dask[distributed]'") from None
    if scheduler.startswith("local:") or scheduler == "local":
        n = scheduler.partition(":")[2] or "0"
        try:
            workers = int(n)
        except ValueError:
            raise SystemExit(f"--scheduler local:N expects a worker count, got {n!r}") from None
        cluster = LocalCluster(n_workers=workers or None, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
        client._velogrow_cluster = cluster  # closed by close()
        return client
    if "://" not in scheduler:
        raise SystemExit(f"--scheduler expects local:N or tcp://HOST:PORT, got {scheduler!r}")
    try:
        return Client(scheduler, timeout="20s")
    except OSError as exc:
        raise SystemExit(f"cannot reach the Dask scheduler {scheduler}: {exc}") from None


def close(client) -> None:
    cluster = getattr(client, "_velogrow_cluster", None)
    client.close()
    if cluster is not None:
        cluster.close()


def run_dask(client, jobs, retries: int = 1, job=None, progress=None) -> tuple:
    """Submits one task per ``(name, seed, params, out)`` and writes each
    result as it arrives. Returns (finished outputs, {seed: error}). A task
    that still fails after ``retries`` retries is reported, not fatal."""
    from dask.distributed import as_completed

    job = job or dask_job
    futures = {}
    for name, seed, params, out in jobs:
        fut = client.submit(job, name, seed, params, key=f"velogrow-{name}-{seed}-{out}",
                            retries=retries, pure=False)
        futures[fut] = (seed, pathlib.Path(out))
    done, failed = [], {}
    try:
        for fut in as_completed(futures):
            seed, out = futures[fut]
            if fut.status != "finished":
                exc = fut.exception()
                failed[seed] = f"{type(exc).__name__}: {exc}"
            else:
                _, data, _ = fut.result()
                try:
                    _write_bytes(data, out)
                except OSError as exc:  # one seed's output, not the batch (as with --jobs)
                    failed[seed] = f"{type(exc).__name__}: {exc}"
                else:
                    done.append(out)
            if progress is not None:
                progress(seed)
    except BaseException:
        client.cancel(list(futures))
        raise
    return done, failed


def _batch_dask(a, jobs, outdir) -> int:
    from tqdm import tqdm

    client = connect(a.scheduler)
    bar = tqdm(total=len(jobs), desc=a.name, unit="model", file=sys.stderr)
    try:
        done, failed = run_dask(client, jobs, retries=max(0, a.retries),
                                progress=lambda seed: bar.update(1))
    except KeyboardInterrupt:
        n = sum(1 for _, _, _, out in jobs if pathlib.Path(out).exists())
        print(f"interrupted: {n} of {len(jobs)} outputs finished in {outdir}", file=sys.stderr)
        return 130
    finally:
        bar.close()
        close(client)
    for seed, err in sorted(failed.items()):
        print(f"velogrow: seed {seed} failed: {err}", file=sys.stderr)
    print(f"wrote {len(done)} models to {outdir}"
          + (f" ({len(failed)} failed)" if failed else ""))
    return 1 if failed else 0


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
    b.add_argument("--scheduler", default=None,
                   help="run on Dask: local:N (a local cluster of N workers) or tcp://HOST:PORT")
    b.add_argument("--retries", type=int, default=1, help="retries of a failed Dask task")
    a = ap.parse_args(argv)

    from . import _core, recipes

    try:
        if a.cmd == "list":
            for n in recipes.list():
                r = recipes.describe(n)
                print(f"{n:29s} {r['section']:40s} {r['summary']}")
            return 0
        if a.cmd == "describe":
            r = recipes.describe(a.name)
            print(f"{r['name']} ({r['section']}): {r['summary']}")
            for k, p in r["params"].items():
                lo, hi = p["range"]
                print(f"  {k:14s} {p['type']:5s} default {p['default']:<8g} range [{lo:g}, {hi:g}]"
                      f"  {p['doc']}")
            for k, v in r["variants"].items():
                sets = " ".join(f"--set {pk}={pv:g}" for pk, pv in v.items())
                print(f"  variant {k}: {sets}")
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
        recipes.validate(a.name, **params)  # fail fast on an unknown recipe or parameter
        seeds = _parse_seeds(a.seeds)
        outdir = pathlib.Path(a.out_dir)
        outdir.mkdir(parents=True, exist_ok=True)
        suffix = a.format if a.format.startswith(".") else "." + a.format
        jobs = [(a.name, sd, params, str(outdir / f"{a.name}_{sd:04d}{suffix}")) for sd in seeds]
        if suffix.lower() not in _STATE | _MESH:
            raise SystemExit(f"unsupported output format {suffix!r}")
        from tqdm import tqdm

        if a.scheduler:
            return _batch_dask(a, jobs, outdir)
        nproc = a.jobs or mp.cpu_count()

        done, failed = 0, {}
        # Workers unpickle the job by module name; under `python -m` this file
        # is __main__, so take the function from its importable twin.
        from velogrow.__main__ import _batch_job as job

        ctx = mp.get_context("spawn")
        with ctx.Pool(min(nproc, len(jobs))) as pool:
            try:
                for seed, out, dt, err in tqdm(pool.imap_unordered(job, jobs), total=len(jobs),
                                               desc=a.name, unit="model", file=sys.stderr):
                    if err:
                        failed[seed] = err
                    else:
                        done += 1
            except KeyboardInterrupt:
                pool.terminate()
                print(f"interrupted: {done} of {len(jobs)} outputs finished in {outdir}",
                      file=sys.stderr)
                return 130
        for seed, err in sorted(failed.items()):
            print(f"velogrow: seed {seed} failed: {err}", file=sys.stderr)
        print(f"wrote {done} models to {outdir}" + (f" ({len(failed)} failed)" if failed else ""))
        return 1 if failed else 0
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except (_core.VelogrowError, ValueError, TypeError, OSError) as exc:
        # OSError: an output location that cannot be created or written.
        print(f"velogrow: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
